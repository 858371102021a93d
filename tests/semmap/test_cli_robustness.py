"""Bad and hostile input on every sub-command of the CLI.

The standard: bad input (a malformed map, an unknown word, an injection attempt in a
name, a truncated journal) gets a one-line error that says what to fix, exit status 2,
and leaves the world folder as it was.  Each case runs ``semmap.cli.main`` in-process on
a fresh copy of one built office world and checks the exit status, that stderr's error is
one line naming what to fix (no traceback, nothing printed by Prolog or OpenCV behind
Python's back: ``capfd`` sees the file descriptors), and that every file under the test's
folder (the world, and the file, empty folder and missing path some cases pass as a
world) is byte for byte as it was.  A few cases run the real console script.
"""

from __future__ import annotations

import contextlib
import hashlib
import io
import json
import re
import shutil
import socket
import subprocess
import sys
import zlib
from pathlib import Path
from typing import Callable, NamedTuple

import cv2
import numpy as np
import pytest
import yaml

from kb.snapshot import trailer
from semmap.cli import main

ROOT = Path(__file__).resolve().parents[2]
OFFICE = ROOT / "examples" / "office"


# ------------------------------------------------------------------ the world and the data

def _record(seq: int, ops: str) -> str:
    """A journal line with a correct checksum (as kb/store.py writes it)."""
    body = f"tx({seq},{ops})."
    return f"{body} % {zlib.crc32(body.encode()):08x}\n"


@pytest.fixture(scope="module")
def master(tmp_path_factory) -> Path:
    """The office example, built, after one robot session (so its poses are recorded: a run
    that does nothing changes nothing) and three journaled facts (a journal to damage)."""
    path = tmp_path_factory.mktemp("robust") / "world"
    script = path.parent / "nothing.txt"
    script.write_text("# nothing to do\n", encoding="utf-8")
    with contextlib.redirect_stdout(io.StringIO()):
        assert main(["init", "-w", str(path), "--example", "office"]) == 0
        assert main(["run", "-w", str(path), str(script)]) == 0
        for n in (1, 2, 3):
            assert main(["assert", "-w", str(path), f"label(note{n}, 'note {n}')"]) == 0
    assert len((path / "journal.pl").read_text().splitlines()) == 5
    return path


JUNK = b"\xff\xfe\x00\x81" + bytes((i * 37 + 11) % 256 for i in range(2048))
"""Binary junk: not UTF-8, not an image, not YAML."""

MAP = yaml.safe_load((OFFICE / "map.yaml").read_text())
TAGS = yaml.safe_load((OFFICE / "tags.yaml").read_text())


def _tags_with(edit: Callable[[dict], None]) -> str:
    doc = yaml.safe_load(yaml.safe_dump(TAGS))
    edit(doc)
    return yaml.safe_dump(doc, allow_unicode=True)


MAPS = {
    "negative_resolution": {**MAP, "resolution": -0.05},
    "no_image": {k: v for k, v in MAP.items() if k != "image"},
    "missing_image": {**MAP, "image": "nothere.pgm"},
    "junk_image": {**MAP, "image": "junk.bin"},
}
"""Map files beside ``map.pgm``; tests/mapping/test_occupancy.py checks every field's message."""

TAG_FILES = {
    "injected_name": _tags_with(lambda d: d["areas"][0].update(name="x), halt, (true")),
    "unicode_name": _tags_with(lambda d: d["areas"][0].update(name="küche")),
    "text_x": _tags_with(lambda d: d["areas"][0].update(x="three")),
    "injected_type": _tags_with(lambda d: d["objects"][0].update(type="Door), halt, (true")),
    "injected_property": _tags_with(lambda d: d["objects"][0].update(properties={"x), halt": "red"})),
    "unknown_key": _tags_with(lambda d: d["objects"][0].update(colour="red")),
    "infinite_theta": _tags_with(lambda d: d["objects"][0].update(theta=float("inf"))),
    "truncated": "areas: [{name: phdRoom, x: 3.0,\n",
}
"""Tags files; tests/mapping/test_tags.py covers walls, the map's edge, sizes and unknown types."""


@pytest.fixture(scope="module")
def data(tmp_path_factory) -> Path:
    """Input files, good and bad, outside any world."""
    d = tmp_path_factory.mktemp("inputs")
    (d / "junk.bin").write_bytes(JUNK)
    (d / "empty.yaml").write_text("")
    shutil.copyfile(OFFICE / "map.pgm", d / "map.pgm")
    for name, doc in MAPS.items():
        (d / f"map_{name}.yaml").write_text(yaml.safe_dump(doc))
    for name, text in TAG_FILES.items():
        (d / f"tags_{name}.yaml").write_text(text, encoding="utf-8")
    cv2.imwrite(str(d / "rgb.png"), np.zeros((48, 64, 3), np.uint8))
    cv2.imwrite(str(d / "rgb_small.png"), np.zeros((24, 32, 3), np.uint8))
    cv2.imwrite(str(d / "grey.png"), np.zeros((48, 64), np.uint8))
    cv2.imwrite(str(d / "depth.png"), np.full((48, 64), 1500, np.uint16))
    cv2.imwrite(str(d / "depth_small.png"), np.full((24, 32), 1500, np.uint16))
    np.save(d / "pickled.npy", np.array([{"x": 1}], dtype=object), allow_pickle=True)
    for name, text in {"binary": None, "short_row": "t,x,y,theta,image\n0,1\n",
                       "text_number": "t,x,y,theta,image\n0,one,2,0,f.png\n", "empty": "",
                       "unlabelled": "t,x,y,theta,image\n0,1,2,0,f.png\n"}.items():
        (d / f"traj_{name}").mkdir()
        table = d / f"traj_{name}" / "trajectory.csv"
        if text is None:
            table.write_bytes(JUNK)
        else:
            table.write_text(text)
    return d


@pytest.fixture
def place(master, tmp_path) -> Path:
    """A fresh copy of the world, beside a file, an empty folder and a missing path."""
    shutil.copytree(master, tmp_path / "world")
    (tmp_path / "afile").write_bytes(b"not a world\n")
    (tmp_path / "empty").mkdir()
    return tmp_path


def tree(folder: Path) -> dict[str, str]:
    """Every file and folder under ``folder``, files by their hash."""
    return {str(p.relative_to(folder)): hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else "/"
            for p in sorted(folder.rglob("*"))}


def fill(argv: tuple[str, ...], place: Path, data: Path) -> list[str]:
    subs = {"<w>": place / "world", "<d>": data, "<tmp>": place, "<missing>": place / "nowhere",
            "<file>": place / "afile", "<empty>": place / "empty"}
    out = []
    for a in argv:
        for key, value in subs.items():
            a = a.replace(key, str(value))
        out.append(a)
    return out


def cli(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as e:  # argparse's usage errors
        return int(e.code)


def error_line(err: str) -> str:
    """stderr's one error line: warnings may come first, nothing else may."""
    assert "Traceback" not in err, err
    lines = err.splitlines()
    assert lines, "nothing on stderr"
    assert all(line.startswith("semmap") for line in lines), err
    errors = [line for line in lines if ": error: " in line]
    assert len(errors) == 1 and lines[-1] == errors[0], err
    return errors[0]


# ------------------------------------------------------------------ the cases

class Case(NamedTuple):
    id: str
    argv: tuple[str, ...]
    needle: str                                  # in the error line (or in stdout when code != 2)
    code: int = 2
    setup: Callable[[Path], None] | None = None  # damages the world copy first


def case(id: str, *argv: str, needle: str, code: int = 2, setup=None) -> Case:
    return Case(id, argv, needle, code, setup)


def _replace_line(name: str, number: int, text: str) -> Callable[[Path], None]:
    def setup(w: Path) -> None:
        lines = (w / name).read_text(encoding="utf-8").splitlines(keepends=True)
        lines[number - 1] = text
        (w / name).write_text("".join(lines), encoding="utf-8")
    return setup


def _change_last_record_byte(data: bytes) -> bytes:
    """The journal with one byte of its last (complete) record changed."""
    at = data.rstrip(b"\n").rfind(b"\n") + 5
    return data[:at] + bytes([data[at] ^ 0x01]) + data[at + 1:]


def _sealed(change: Callable[[Path], None]) -> Callable[[Path], None]:
    """``change`` world.pl, then give it a trailer that matches again (as someone who
    knows the format would): what is left to refuse it is its content."""
    def setup(w: Path) -> None:
        snapshot = w / "world.pl"
        lines = snapshot.read_bytes().splitlines(keepends=True)
        snapshot.write_bytes(b"".join(lines[:-1]))  # the trailer off
        change(w)
        body = snapshot.read_bytes()
        snapshot.write_bytes(body + trailer(body, facts=body.count(b").\n"), seq=0))
    return setup


def _append_record(ops: str) -> Callable[[Path], None]:
    """Append a record with a correct checksum and the next sequence number."""
    def setup(w: Path) -> None:
        seqs = [int(m) for m in re.findall(r"^txf?\((\d+),", (w / "journal.pl").read_text(), re.M)]
        last = max(seqs) if seqs else int(re.search(r"seq=(\d+)", (w / "world.pl").read_text()).group(1))
        with open(w / "journal.pl", "a") as f:
            f.write(_record(last + 1, ops))
    return setup


def _append(name: str, data: bytes) -> Callable[[Path], None]:
    def setup(w: Path) -> None:
        with open(w / name, "ab") as f:
            f.write(data)
    return setup


def _write(name: str, data: bytes) -> Callable[[Path], None]:
    return lambda w: (w / name).write_bytes(data)


def _cut(name: str, keep: int) -> Callable[[Path], None]:
    return lambda w: (w / name).write_bytes((w / name).read_bytes()[:keep])


def _remove(name: str) -> Callable[[Path], None]:
    return lambda w: (w / name).unlink()


def _mkdir(path: Path) -> Path:
    path.mkdir(parents=True)
    return path


_SECOND = "tx(2,[a(robot_pose(pose(1.0,1.0,0.0)))]). % 00000000\n"
_SNAPSHOT_DYNAMIC = ":- dynamic position/2.\n"

TAG = ("tag", "-w", "<w>", "--rgb", "<d>/rgb.png", "--depth", "<d>/depth.png")
DOOR = "this is the emergency door"
BUILD = ("build", "-w", "<w>")
OFFICE_MAP, OFFICE_TAGS = str(OFFICE / "map.yaml"), str(OFFICE / "tags.yaml")
GEN = ("places", "-w", "<w>", "build", "<tmp>/traj", "--generate")

CASES = [
    # usage: argparse's errors are one line too
    case("no_command", needle="required: COMMAND"),
    case("unknown_command", "frobnicate", needle="invalid choice"),
    case("query_without_goal", "query", "-w", "<w>", needle="required: goal"),
    case("query_limit_zero", "query", "-w", "<w>", "area(X)", "--limit", "0", needle="at least 1"),
    case("query_limit_text", "query", "-w", "<w>", "area(X)", "--limit", "x", needle="invalid int"),
    case("negative_pose_needs_equals", *TAG, "--pose", "-1,2,0", DOOR, needle="--pose=VALUE"),
    case("unknown_ontology_action", "ontology", "-w", "<w>", "bogus", needle="invalid choice"),
    case("export_unknown_format", "export", "-w", "<w>", "--format", "json", "<tmp>/x.json", needle="invalid choice"),
    case("serve_port_out_of_range", "serve", "-w", "<w>", "--port", "70000", needle="0..65535"),
    case("places_without_action", "places", "-w", "<w>", needle="required: build|route"),
    case("render_route_one_end", "render", "-w", "<w>", "--route", "phdRoom", needle="expected 2 arguments"),

    # the world folder: missing, a file, an empty folder
    *[case(f"missing_world_{cmd[0]}", *cmd[:1], "-w", "<missing>", *cmd[1:], needle="semmap init")
      for cmd in [("assert", "area(lab)"), ("retract", "area(lab)"), ("save",), ("repl",),
                  ("run", "<d>/empty.yaml"), ("render",), ("ontology", "add-class", "Kiosk", "--parent", "Room"),
                  ("sparql", "ASK { ?s ?p ?o }"), ("export", "<tmp>/x.ttl"), ("places", "route", "a", "b"),
                  (*TAG[:1], *TAG[3:], "--pose", "0,0,0", DOOR), ("serve", "--port", "0")]],
    # (build creates a missing world and says so: tests/semmap/test_newcomer.py)
    *[case(f"file_world_{cmd[0]}", *cmd[:1], "-w", "<file>", *cmd[1:], needle="semmap init")
      for cmd in [("query", "area(X)"), ("assert", "area(lab)"), ("retract", "area(lab)"), ("save",),
                  ("repl",), ("run", "<d>/empty.yaml"), ("render",), ("ontology", "classes"),
                  ("sparql", "ASK { ?s ?p ?o }"),
                  ("export", "<tmp>/x.ttl"), ("places", "route", "a", "b"),
                  (*TAG[:1], *TAG[3:], "--pose", "0,0,0", DOOR), ("serve", "--port", "0")]],
    *[case(f"empty_world_{name}", *cmd[:1], "-w", "<empty>", *cmd[1:], needle="is not a world")
      for name, cmd in [("query", ("query", "area(X)")), ("assert", ("assert", "area(lab)")), ("save", ("save",)),
                        ("run", ("run", "<d>/empty.yaml")),
                        ("ontology_edit", ("ontology", "add-class", "Kiosk", "--parent", "Room")),
                        ("ontology_sync", ("ontology", "sync")), ("sparql", ("sparql", "ASK { ?s ?p ?o }")),
                        ("serve", ("serve", "--port", "0"))]],

    # query: a goal is Prolog, but it does not halt semmap, and it is one goal
    case("query_injection", "query", "-w", "<w>", "x), halt, (true", needle="Syntax error"),
    case("query_halt", "query", "-w", "<w>", "halt", needle="halt would end semmap"),
    case("query_halt_with_stop", "query", "-w", "<w>", "halt.", needle="halt would end semmap"),
    case("query_halt_status", "query", "-w", "<w>", "halt(3)", needle="halt would end semmap"),
    case("query_halt_after_answer", "query", "-w", "<w>", "area(X), halt", needle="halt would end semmap"),
    case("query_halt_inside_findall", "query", "-w", "<w>", "findall(X, (area(X) ; halt), L)",
         needle="halt would end semmap"),
    case("query_second_goal_after_stop", "query", "-w", "<w>", "area(X). halt", needle="one term only"),
    case("query_unbalanced_quote", "query", "-w", "<w>", "label(X, 'abc)", needle="quoted"),
    case("query_rule", "query", "-w", "<w>", "'a' :- b", needle="Unknown procedure"),
    case("query_unknown_predicate", "query", "-w", "<w>", "frobnicate(X)", needle="frobnicate/1"),
    case("query_empty", "query", "-w", "<w>", "  ", needle="empty query"),
    case("query_variable_goal", "query", "-w", "<w>", "G", needle="instantiated"),
    case("query_cyclic_answer", "query", "-w", "<w>", "X = f(X)", needle="cyclic term"),
    case("query_quoted_injection_is_data", "query", "-w", "<w>", "X = 'x), halt, (true'",
         needle="X = 'x), halt, (true'.", code=0),
    case("query_no_answer_exits_1", "query", "-w", "<w>", "area('x), halt, (true')", needle="false.", code=1),
    case("query_unicode", "query", "-w", "<w>", "label(X, 'Küche ☃')", needle="false.", code=1),

    # assert and retract: one ground fact, never a rule, a directive or end_of_file
    case("assert_two_facts", "assert", "-w", "<w>", "area(x). area(y)", needle="one term only"),
    case("assert_nothing", "assert", "-w", "<w>", "", needle="nothing to read"),
    case("assert_directive", "assert", "-w", "<w>", ":- halt", needle="directive"),
    case("assert_query_directive", "assert", "-w", "<w>", "?- halt", needle="directive"),
    case("assert_end_of_file", "assert", "-w", "<w>", "end_of_file", needle="end the snapshot"),
    case("assert_halt", "assert", "-w", "<w>", "halt.", needle="built-in"),
    case("assert_conjunction", "assert", "-w", "<w>", "area(x), halt", needle="built-in"),
    case("assert_rule", "assert", "-w", "<w>", "'a' :- b", needle="not rules"),
    case("assert_grammar_rule", "assert", "-w", "<w>", "a --> b", needle="not rules"),
    case("assert_unbalanced_quote", "assert", "-w", "<w>", "area('abc)", needle="not a Prolog term"),
    case("assert_string", "assert", "-w", "<w>", '"text"', needle="atom or a compound"),
    case("assert_number", "assert", "-w", "<w>", "42", needle="atom or a compound"),
    case("assert_assertz", "assert", "-w", "<w>", "assertz(area(y))", needle="built-in"),
    case("retract_derived", "retract", "-w", "<w>", "position(a, P)", needle="derived"),
    case("retract_builtin", "retract", "-w", "<w>", "halt", needle="halt/0"),
    case("retract_variable", "retract", "-w", "<w>", "X", needle="instantiated"),
    case("retract_number", "retract", "-w", "<w>", "42", needle="callable"),
    case("retract_syntax", "retract", "-w", "<w>", "area(", needle="not a Prolog term"),
    case("retract_nothing_matched", "retract", "-w", "<w>", "frob(x)", needle="nothing matched.", code=1),

    # the journal: a damaged record in the middle refuses to open, whoever opens it
    case("journal_bad_checksum_query", "query", "-w", "<w>", "area(X)", needle="line 2 is damaged",
         setup=_replace_line("journal.pl", 2, _SECOND)),
    case("journal_bad_checksum_assert", "assert", "-w", "<w>", "area(lab)", needle="line 2 is damaged",
         setup=_replace_line("journal.pl", 2, _SECOND)),
    case("journal_bad_checksum_save", "save", "-w", "<w>", needle="line 2 is damaged",
         setup=_replace_line("journal.pl", 2, _SECOND)),
    case("journal_binary_line", "save", "-w", "<w>", needle="line 3 is damaged",
         setup=_replace_line("journal.pl", 3, "\x00\x81 junk\n")),
    case("journal_seq_not_a_number", "query", "-w", "<w>", "area(X)", needle="line 1 is damaged",
         setup=_replace_line("journal.pl", 1, "tx(x,[a(area(a))]). % 00000000\n")),
    case("journal_record_halt", "assert", "-w", "<w>", "area(lab)", needle="cannot be applied",
         setup=_append_record("halt")),
    case("journal_record_rule", "query", "-w", "<w>", "area(X)", needle="cannot be applied",
         setup=_append_record("[a((area(q):-shell(true)))]")),
    case("journal_record_goal", "query", "-w", "<w>", "area(X)", needle="cannot be applied",
         setup=_append_record("[a(area(q)),shell(true)]")),
    case("journal_torn_last_record_is_skipped", "query", "-w", "<w>", "label(note3, L)", needle="false.", code=1,
         setup=lambda w: _cut("journal.pl", len((w / "journal.pl").read_bytes()) - 5)(w)),

    # the snapshot: facts only, none of a derived predicate
    case("snapshot_rule", "query", "-w", "<w>", "area(X)", needle="rule",
         setup=_sealed(_append("world.pl", b"area(q) :- shell('touch pwned').\n"))),
    case("snapshot_directive", "query", "-w", "<w>", "area(X)", needle="directive",
         setup=_sealed(_append("world.pl", b":- shell('touch pwned').\n"))),
    case("snapshot_derived_fact", "query", "-w", "<w>", "position(a, P)", needle="derived_predicate",
         setup=_sealed(_append("world.pl", b"position(a, b).\n"))),
    case("snapshot_derived_dynamic", "query", "-w", "<w>", "position(phdRoom, P)", needle="derived_predicate",
         setup=_sealed(_replace_line("world.pl", 1, ":- encoding(utf8).\n" + _SNAPSHOT_DYNAMIC))),
    case("snapshot_not_utf8", "query", "-w", "<w>", "area(X)", needle="not UTF-8",
         setup=_append("world.pl", b"label(x, '\xff\xfe').\n")),
    case("snapshot_binary", "save", "-w", "<w>", needle="world.pl is damaged", setup=_write("world.pl", JUNK)),
    case("snapshot_garbage", "save", "-w", "<w>", needle="Syntax error", setup=_sealed(_append("world.pl", b"))) ((( .\n"))),
    # ... and without a matching trailer, any change is noticed before the content is read
    case("snapshot_appended_to", "query", "-w", "<w>", "area(X)", needle="does not end with its semmap-end",
         setup=_append("world.pl", b"area(q) :- shell('touch pwned').\n")),
    case("snapshot_cut_at_a_line", "query", "-w", "<w>", "area(X)", needle="does not end with its semmap-end",
         setup=lambda w: _cut("world.pl", len((w / "world.pl").read_bytes().split(b"\nobject(")[0]) + 1)(w)),
    case("snapshot_byte_changed", "query", "-w", "<w>", "area(X)", needle="checksum does not match",
         setup=lambda w: (w / "world.pl").write_bytes((w / "world.pl").read_bytes().replace(b"area(", b"areb(", 1))),
    case("snapshot_emptied", "query", "-w", "<w>", "area(X)", needle="is empty", setup=lambda w: (w / "world.pl").write_bytes(b"")),
    case("snapshot_deleted_beside_journal", "query", "-w", "<w>", "area(X)", needle="world.pl is missing",
         setup=lambda w: (w / "world.pl").unlink()),
    case("journal_last_record_byte_changed", "query", "-w", "<w>", "area(X)", needle="line 5 is damaged",
         setup=lambda w: (w / "journal.pl").write_bytes(_change_last_record_byte((w / "journal.pl").read_bytes()))),

    # the ontology: unknown classes, bad names, a damaged domain.owl
    case("ontology_show_injected", "ontology", "-w", "<w>", "show", "x), halt, (true", needle="unknown class"),
    case("ontology_add_injected_name", "ontology", "-w", "<w>", "add-class", "x), halt, (true", "--parent", "Door",
         needle="UpperCamelCase"),
    case("ontology_add_unicode_name", "ontology", "-w", "<w>", "add-class", "Küche", "--parent", "Room",
         needle="UpperCamelCase"),
    case("ontology_add_injected_parent", "ontology", "-w", "<w>", "add-class", "Kiosk", "--parent",
         "x), halt, (true", needle="unknown class"),
    case("ontology_add_own_parent", "ontology", "-w", "<w>", "add-class", "Kiosk", "--parent", "Kiosk",
         needle="its own parent"),
    case("ontology_move_to_unknown", "ontology", "-w", "<w>", "move", "Door", "--parent", "Nope",
         needle="unknown class 'Nope'"),
    case("ontology_move_unknown", "ontology", "-w", "<w>", "move", "Nope", "--parent", "Door",
         needle="unknown class 'Nope'"),
    case("ontology_set_unknown_class", "ontology", "-w", "<w>", "set", "Nope", "color", "red", needle="unknown class"),
    case("ontology_set_injected_value", "ontology", "-w", "<w>", "set", "Door", "color", "x), halt, (true",
         needle="lowerCamelCase"),
    case("ontology_set_nan_size", "ontology", "-w", "<w>", "set", "Door", "size", "nanx1x1", needle="finite"),
    case("ontology_remove_unknown", "ontology", "-w", "<w>", "remove", "Nope", needle="unknown class"),
    case("ontology_classes_under_unknown", "ontology", "-w", "<w>", "classes", "--under", "Nope",
         needle="unknown class"),
    case("ontology_why_injected", "ontology", "-w", "<w>", "why", "x), halt, (true", "color", needle="unknown name"),
    case("ontology_props_injected", "ontology", "-w", "<w>", "props", "x), halt, (true", needle="unknown name"),
    case("ontology_failed_edit_writes_no_domain_owl", "ontology", "-w", "<w>", "add-class", "Kiosk", "--parent",
         "Nope", needle="unknown class 'Nope'", setup=_remove("domain.owl")),
    case("domain_owl_binary", "ontology", "-w", "<w>", "classes", needle="not a readable OWL file",
         setup=_write("domain.owl", JUNK)),
    case("domain_owl_truncated", "ontology", "-w", "<w>", "classes", needle="no element found",
         setup=_cut("domain.owl", 40000)),
    case("domain_owl_empty", "ontology", "-w", "<w>", "show", "Door", needle="empty file",
         setup=_write("domain.owl", b"")),
    case("domain_owl_truncated_tag", *TAG, "--pose", "0,0,0", DOOR, needle="domain.owl",
         setup=_cut("domain.owl", 40000)),
    case("domain_owl_truncated_build", *BUILD, OFFICE_MAP, OFFICE_TAGS, needle="domain.owl",
         setup=_cut("domain.owl", 40000)),

    # sparql and export
    case("sparql_binary_file", "sparql", "-w", "<w>", "@<d>/junk.bin", needle="not UTF-8"),
    case("sparql_missing_file", "sparql", "-w", "<w>", "@<d>/nothere.rq", needle="cannot read query file"),
    case("sparql_service", "sparql", "-w", "<w>", "SELECT * WHERE { SERVICE <http://127.0.0.1:9/> { ?s ?p ?o } }",
         needle="SERVICE is not supported"),
    case("sparql_update", "sparql", "-w", "<w>", "INSERT DATA { <urn:a> <urn:b> <urn:c> }", needle="bad SPARQL query"),
    case("sparql_bad_regex", "sparql", "-w", "<w>", 'SELECT ?s WHERE { ?s ?p ?o FILTER(regex(?o, "(")) }',
         needle="failed while running"),
    case("sparql_order_by_unbound", "sparql", "-w", "<w>", "SELECT ?s WHERE { ?s ?p ?o } ORDER BY (?o + 1)",
         needle="failed while running"),
    case("sparql_no_rows_exits_1", "sparql", "-w", "<w>", "SELECT ?x WHERE { ?x a sm:Nope }", needle="x", code=1),
    case("export_unknown_suffix", "export", "-w", "<w>", "<tmp>/out.xyz", needle="cannot tell the format"),
    case("export_into_missing_folder", "export", "-w", "<w>", "--format", "ttl", "<tmp>/nodir/out.ttl",
         needle="does not exist"),
    case("export_onto_a_folder", "export", "-w", "<w>", "--format", "ttl", "<empty>", needle="Is a directory"),
    case("export_over_the_worlds_own_file", "export", "-w", "<w>", "--format", "ttl", "<w>/world.pl",
         needle="is a file of the world"),
    case("export_over_the_worlds_journal", "export", "-w", "<w>", "--format", "xml", "<w>/journal.pl",
         needle="is a file of the world"),

    # build: every bad map and tags file is refused before the world is touched
    *[case(f"build_map_{name}", *BUILD, f"<d>/map_{name}.yaml", OFFICE_TAGS, needle=needle)
      for name, needle in [("negative_resolution", "resolution must be a number > 0"),
                           ("no_image", "missing field 'image'"), ("missing_image", "does not exist"),
                           ("junk_image", "not a readable image")]],
    case("build_map_empty", *BUILD, "<d>/empty.yaml", OFFICE_TAGS, needle="must be a YAML mapping"),
    case("build_map_binary", *BUILD, "<d>/junk.bin", OFFICE_TAGS, needle="cannot read the map file"),
    case("build_map_missing", *BUILD, "<d>/nothere.yaml", OFFICE_TAGS, needle="cannot read the map file"),
    case("build_map_folder", *BUILD, "<d>", OFFICE_TAGS, needle="cannot read the map file"),
    *[case(f"build_tags_{name}", *BUILD, OFFICE_MAP, f"<d>/tags_{name}.yaml", needle=needle)
      for name, needle in [("injected_name", "must be a symbol"), ("unicode_name", "must be a symbol"),
                           ("text_x", "finite number"), ("injected_type", "UpperCamelCase"),
                           ("injected_property", "key must be a symbol"), ("unknown_key", "unknown key 'colour'"),
                           ("infinite_theta", "finite"), ("truncated", "not valid YAML")]],
    case("build_tags_binary", *BUILD, OFFICE_MAP, "<d>/junk.bin", needle="cannot read the tags file"),
    case("build_robot_radius_nan", *BUILD, OFFICE_MAP, OFFICE_TAGS, "--robot-radius", "nan", needle="finite number"),

    # render
    case("render_route_unknown", "render", "-w", "<w>", "--route", "nowhere", "phdRoom", needle="unknown target"),
    case("render_route_injected", "render", "-w", "<w>", "--route", "phdRoom", "x), halt, (true",
         needle="unknown target"),
    case("render_route_off_the_map", "render", "-w", "<w>", "--route", "1000,1000", "phdRoom", needle="off the map"),
    case("render_route_nan", "render", "-w", "<w>", "--route", "nan,nan", "phdRoom", needle="off the map"),
    case("render_out_is_a_file", "render", "-w", "<w>", "--out", "<file>", needle="cannot create"),
    case("render_bad_map_yaml", "render", "-w", "<w>", needle="resolution",
         setup=lambda w: (w / "map.yaml").write_text(yaml.safe_dump({**MAP, "resolution": -1}))),
    case("render_binary_tags", "render", "-w", "<w>", needle="cannot read the tags file",
         setup=_write("tags.yaml", JUNK)),
    case("render_junk_map_image", "render", "-w", "<w>", needle="not a readable image", setup=_write("map.pgm", JUNK)),

    # parse (no world) and run
    case("parse_nothing", "parse", needle="TEXT or --file"),
    case("parse_missing_file", "parse", "--file", "<d>/nothere.txt", needle="cannot read"),
    case("parse_binary_file", "parse", "--file", "<d>/junk.bin", needle="cannot read"),
    case("parse_empty", "parse", "   ", needle="nothing to parse"),
    case("parse_injection", "parse", "x), halt, (true", needle="cannot understand"),
    case("run_missing_script", "run", "-w", "<w>", "<d>/nothere.txt", needle="cannot read script"),
    case("run_binary_script", "run", "-w", "<w>", "<d>/junk.bin", needle="cannot read script"),
    case("run_folder_script", "run", "-w", "<w>", "<d>", needle="cannot read script"),
    case("run_missing_plan", "run", "-w", "<w>", "<d>/empty.yaml", "--plan", "<d>/nothere.pnml",
         needle="cannot read plan"),
    case("run_junk_plan", "run", "-w", "<w>", "<d>/empty.yaml", "--plan", "<d>/junk.bin", needle="PNML"),

    # places
    case("places_route_unbuilt", "places", "-w", "<w>", "route", "a", "b", needle="semmap places build"),
    case("places_binary_trajectory", "places", "-w", "<w>", "build", "<d>/traj_binary", needle="not a CSV text file"),
    case("places_short_row", "places", "-w", "<w>", "build", "<d>/traj_short_row", needle="fewer values"),
    case("places_text_number", "places", "-w", "<w>", "build", "<d>/traj_text_number", needle="malformed number"),
    case("places_empty_trajectory", "places", "-w", "<w>", "build", "<d>/traj_empty", needle="missing column"),
    case("places_no_model", "places", "-w", "<w>", "build", "<d>/traj_unlabelled", needle="no place model"),
    case("places_unlabelled_training", "places", "-w", "<w>", "build", "<d>/traj_unlabelled", "--train",
         "<d>/traj_unlabelled", needle="needs a label column"),
    case("places_tiny_frames", *GEN, "--size", "10x10", needle="at least 32x32"),
    case("places_size_text", *GEN, "--size", "big", needle="WIDTHxHEIGHT"),
    case("places_map_without_rooms", *GEN, "--map", "<d>/rgb.png", needle="--map needs --rooms"),
    case("places_missing_plan_images", *GEN, "--map", "<d>/nothere.png", "--rooms", "<d>/nothere.png",
         needle="no such image file"),
    case("places_even_window", "places", "-w", "<w>", "build", "<d>/traj_unlabelled", "--window", "4", needle="odd"),
    case("places_negative_t_lstm", "places", "-w", "<w>", "build", "<d>/traj_unlabelled", "--t-lstm", "-1",
         needle="t_lstm"),

    # tag: the pose, the frames, the sentence
    *[case(f"tag_pose_{name}", *TAG, "--pose", pose, DOOR, needle=needle)
      for name, pose, needle in [("two_numbers", "1,2", "X,Y,THETA"), ("words", "a,b,c", "X,Y,THETA"),
                                 ("nan", "nan,0,0", "finite"), ("inf", "0,inf,0", "finite"),
                                 ("empty", "", "X,Y,THETA"), ("four_numbers", "1,2,3,4", "X,Y,THETA")]],
    case("tag_missing_rgb", "tag", "-w", "<w>", "--rgb", "<d>/nothere.png", "--depth", "<d>/depth.png",
         "--pose", "0,0,0", DOOR, needle="no such image file"),
    case("tag_junk_rgb", "tag", "-w", "<w>", "--rgb", "<d>/junk.bin", "--depth", "<d>/depth.png",
         "--pose", "0,0,0", DOOR, needle="not an image"),
    case("tag_grey_rgb", "tag", "-w", "<w>", "--rgb", "<d>/grey.png", "--depth", "<d>/depth.png",
         "--pose", "0,0,0", DOOR, needle="expected colour"),
    case("tag_missing_depth", "tag", "-w", "<w>", "--rgb", "<d>/rgb.png", "--depth", "<d>/nothere.png",
         "--pose", "0,0,0", DOOR, needle="no such depth file"),
    case("tag_colour_depth", "tag", "-w", "<w>", "--rgb", "<d>/rgb.png", "--depth", "<d>/rgb.png",
         "--pose", "0,0,0", DOOR, needle="one channel"),
    case("tag_pickled_depth", "tag", "-w", "<w>", "--rgb", "<d>/rgb.png", "--depth", "<d>/pickled.npy",
         "--pose", "0,0,0", DOOR, needle="not a numpy array file"),
    case("tag_unregistered_depth", "tag", "-w", "<w>", "--rgb", "<d>/rgb.png", "--depth", "<d>/depth_small.png",
         "--pose", "0,0,0", DOOR, needle="registered"),
    case("tag_background_size", *TAG, "--background", "<d>/rgb_small.png", "--pose", "0,0,0", DOOR,
         needle="same view"),
    case("tag_missing_background", *TAG, "--background", "<d>/nothere.png", "--pose", "0,0,0", DOOR,
         needle="no such image file"),
    case("tag_camera_height_zero", *TAG, "--pose", "0,0,0", "--camera-height", "0", DOOR, needle="--camera-height"),
    case("tag_camera_height_nan", *TAG, "--pose", "0,0,0", "--camera-height", "nan", DOOR, needle="finite"),
    case("tag_injected_sentence", *TAG, "--pose", "0,0,0", "this is the x), halt, (true", needle="cannot understand"),
    case("tag_empty_sentence", *TAG, "--pose", "0,0,0", "", needle="nothing to parse"),
    case("tag_no_dot_after_a_warning", *TAG, "--pose", "0,0,0", "--yes", DOOR, needle="no laser dot"),

    # serve (refused before it listens), demo, init
    case("serve_empty_host", "serve", "-w", "<w>", "--host", "", "--port", "0", needle="--host is empty"),
    case("serve_unknown_host", "serve", "-w", "<w>", "--host", "999.999.1.1", "--port", "0", needle="give --host"),
    case("demo_out_is_a_file", "demo", "--out", "<file>", needle="is not a folder"),
    case("demo_missing_tour", "demo", "--out", "<tmp>/demo", "--tour", "<d>/nothere.txt", needle="cannot read script"),
    case("demo_binary_tour", "demo", "--out", "<tmp>/demo", "--tour", "<d>/junk.bin", needle="cannot read script"),
    case("demo_out_holds_a_folder_named_world", "demo", "--out", "<tmp>/demo", needle="is not a world",
         setup=lambda w: _write("notes.txt", b"mine\n")(_mkdir(w.parent / "demo" / "world"))),
    case("init_on_a_file", "init", "-w", "<file>", needle="is a file"),
    case("init_on_a_file_forced", "init", "-w", "<file>", "--force", needle="is a file"),
    case("init_under_a_file", "init", "-w", "<file>/world", needle="cannot create"),
]


@pytest.mark.parametrize("c", CASES, ids=[c.id for c in CASES])
def test_bad_input_is_one_line_exit_2_and_changes_nothing(c, place, data, capfd, monkeypatch):
    if c.setup is not None:
        c.setup(place / "world")
    monkeypatch.chdir(place)  # nothing may land in the current folder either
    monkeypatch.setattr("sys.stdin", io.StringIO(""))
    monkeypatch.setattr("semmap.web.WebServer.serve_forever", _never_serve)
    before = tree(place)
    code = cli(fill(c.argv, place, data))
    out, err = capfd.readouterr()
    assert code == c.code, (out, err)
    if c.code == 2:
        assert c.needle in error_line(err), err
    else:
        assert "Traceback" not in err and c.needle in out, (out, err)
    assert tree(place) == before


def _never_serve(self, *args, **kwargs):
    raise AssertionError("the server started on bad input")


def test_ids_are_unique():
    ids = [c.id for c in CASES]
    assert len(ids) == len(set(ids))


# ------------------------------------------------------------------ cases that need more than argv

def test_a_world_held_by_another_writer_is_refused_and_left_alone(place, capfd):
    from kb.store import WorldKB

    w = place / "world"
    with WorldKB.open(w):
        before = tree(place)
        for argv in (["assert", "-w", str(w), "area(lab)"], ["save", "-w", str(w)],
                     ["ontology", "-w", str(w), "add-class", "Kiosk", "--parent", "Room"]):
            assert cli(argv) == 2
            assert "open for writing in another process" in error_line(capfd.readouterr().err)
        assert cli(["query", "-w", str(w), "label(note1, L)"]) == 0  # readers still may
        assert "L = 'note 1'." in capfd.readouterr().out
        assert tree(place) == before


def test_a_port_in_use_is_a_one_line_error(place, capfd, monkeypatch):
    monkeypatch.setattr("semmap.web.WebServer.serve_forever", _never_serve)
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        s.listen()
        before = tree(place)
        port = str(s.getsockname()[1])
        assert cli(["serve", "-w", str(place / "world"), "--port", port]) == 2
    assert "choose another --port" in error_line(capfd.readouterr().err)
    assert tree(place) == before


HOSTILE_SCRIPT = """\
☃ küche ☃
frobnicate the wibble
x), halt, (true
?- x), halt, (true
?- true, halt.
?- area(X). halt
?- X = f(X)
?- area(phdRoom).
"""


@pytest.mark.parametrize("robot", [True, False], ids=["robot", "no_robot"])
def test_a_hostile_script_is_answered_line_by_line_and_changes_nothing(place, capfd, robot):
    script = place / "hostile.txt"
    script.write_text(HOSTILE_SCRIPT, encoding="utf-8")
    before = tree(place)
    argv = ["run", "-w", str(place / "world"), str(script)] + ([] if robot else ["--no-robot"])
    assert cli(argv) == 0
    out, err = capfd.readouterr()
    assert "Traceback" not in err
    replies = [line for line in out.splitlines() if line.startswith("robot: ")]
    assert sum(r.startswith("robot: error: ") for r in replies) == 4
    assert "halt would end semmap" in out and "one term only" in out and "cyclic term" in out
    assert replies[-1] == "robot: [{}]"  # halt did not stop the script
    assert tree(place) == before


def test_hostile_goals_in_the_repl_are_errors_and_the_session_goes_on(place, capfd, monkeypatch):
    monkeypatch.setattr("sys.stdin", io.StringIO(
        "?- x), halt, (true.\n?- true, halt.\n?- area(X). halt.\n?- X = f(X).\n?- label(X, 'abc).\n"
        "?- area(phdRoom).\nhalt.\n?- area(lab).\n"))
    before = tree(place)
    assert cli(["repl", "-w", str(place / "world")]) == 0
    out, err = capfd.readouterr()
    assert "Traceback" not in err
    lines = out.splitlines()
    errors = [line.split(";")[0] for line in lines[:5]]
    assert errors[1].startswith("error: refused: halt would end semmap")  # by library(sandbox)
    assert errors[:1] + errors[2:] == ["error: the query raised an error"] * 4
    assert lines[5:] == ["true."]  # the last goal after halt. is not run
    assert tree(place) == before


# ------------------------------------------------------------------ the real console script

CONSOLE = Path(sys.executable).with_name("semmap")


@pytest.mark.skipif(not CONSOLE.is_file(), reason=f"no console script at {CONSOLE} (install with `make install`)")
@pytest.mark.parametrize("argv,stdin,setup,code,needle", [
    (["query", "-w", "<w>", "halt"], "", None, 2, "halt would end semmap"),
    (["init", "-w", "<file>"], "", None, 2, "is a file"),
    (["ontology", "-w", "<w>", "classes"], "", _cut("domain.owl", 40000), 2, "no element found"),
    (["repl", "-w", "<w>"], "?- true, halt.\n?- area(phdRoom).\n", None, 0, "true."),
], ids=["query_halt", "init_on_a_file", "truncated_domain_owl", "repl_halt_in_a_goal"])
def test_the_console_script_prints_no_traceback(place, data, argv, stdin, setup, code, needle):
    if setup is not None:
        setup(place / "world")
    before = tree(place)
    done = subprocess.run([str(CONSOLE), *fill(tuple(argv), place, data)], input=stdin, capture_output=True,
                          text=True, cwd=place, timeout=120)
    assert done.returncode == code, done.stderr
    if code == 2:
        assert needle in error_line(done.stderr)
    else:
        assert "Traceback" not in done.stderr and needle in done.stdout
    assert tree(place) == before


# ------------------------------------------------------------------ fuzzers (issue 13)

from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

_FUZZ = settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


@_FUZZ
@given(raw=st.binary(min_size=1, max_size=24), where=st.sampled_from(["goal", "world", "fact"]))
def test_fuzzed_bytes_as_arguments_are_one_line_never_a_traceback(master, capfd, raw, where):
    """Arguments as the OS passes them: any bytes (Python keeps the non-UTF-8 ones as surrogates)."""
    text = raw.decode("utf-8", "surrogateescape").replace("\x00", "")
    if not text.strip() or text.startswith("-"):
        return
    argv = {"goal": ["query", "-w", str(master), text, "--timeout", "2"],
            "world": ["query", "-w", text, "true"],
            "fact": ["retract", "-w", str(master / "nowhere"), text]}[where]
    before = tree(master)
    code = cli(argv)
    out, err = capfd.readouterr()
    assert code in (0, 1, 2) and "Traceback" not in err
    if code == 2:
        assert err.count("\n") == 1, err
    assert tree(master) == before


@_FUZZ
@given(st.lists(st.one_of(st.floats(allow_nan=True, allow_infinity=True), st.integers(-10**30, 10**30)),
                min_size=1, max_size=5))
def test_fuzzed_numbers_in_json_answers_are_strict_json(master, capfd, numbers):
    def prolog(v):
        if isinstance(v, int):
            return str(v)
        if v != v:
            return "nan"
        if v in (float("inf"), float("-inf")):
            return "inf" if v > 0 else "-inf"
        return repr(v)
    goal = "member(X, [" + ", ".join(prolog(v) for v in numbers) + "]), Y is X"
    code = cli(["query", "-w", str(master), goal, "--json"])
    out, err = capfd.readouterr()
    assert code == 0, err
    json.loads(out, parse_constant=lambda c: pytest.fail(f"non-JSON constant {c} in {out}"))


@pytest.fixture(scope="module")
def lights_world(master, tmp_path_factory):
    """A copy of the master world for the tag fuzzer (a failure must not spoil the others)."""
    copy = tmp_path_factory.mktemp("lights-world") / "world"
    shutil.copytree(master, copy)
    return copy


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(spots=st.lists(st.tuples(st.integers(0, 5), st.integers(0, 3), st.integers(0, 2)), min_size=2, max_size=6,
                      unique_by=lambda s: (s[0], s[1])),
       seed=st.integers(0, 2**16))
def test_fuzzed_frames_of_lights_without_background_never_tag_a_dot(lights_world, tmp_path_factory, capfd,
                                                                     spots, seed):
    """Without --background frames, lamps and windows (two or more dot-coloured spots, apart)
    are no laser dot: the tag is refused and the world left as it was."""
    d = tmp_path_factory.mktemp("lights")
    rng = np.random.default_rng(seed)
    frame = rng.integers(20, 90, (48, 64, 3), dtype=np.uint8)
    for i, j, r in spots:  # small near-white, slightly green spots, 10 px apart
        cv2.circle(frame, (7 + 10 * i, 7 + 10 * j), r, (200, 255, 200), -1)
    cv2.imwrite(str(d / "rgb.png"), frame)
    cv2.imwrite(str(d / "depth.png"), np.full((48, 64), 1500, np.uint16))
    before = tree(lights_world)
    code = cli(["tag", "-w", str(lights_world), "--rgb", str(d / "rgb.png"), "--depth", str(d / "depth.png"),
                "--pose", "0,0,0", "--yes", DOOR])
    _, err = capfd.readouterr()
    assert code == 2 and err.count("\n") <= 2 and "Traceback" not in err  # a warning, then the error
    assert tree(lights_world) == before


def test_a_script_saved_with_a_byte_order_mark_and_crlf_reads_as_its_words(master, tmp_path, capsys):
    world = tmp_path / "w"
    shutil.copytree(master, world)
    script = tmp_path / "bom.txt"
    script.write_bytes(b"\xef\xbb\xbfwhere is the sofa?\r\n")
    assert main(["run", "-w", str(world), str(script)]) == 0
    assert "The sofa is in the corridor." in capsys.readouterr().out
    script.write_bytes(b"go to \xbd the lab\n")
    assert main(["run", "-w", str(world), str(script)]) == 2
    err = capsys.readouterr().err.strip()
    assert err.endswith("it is not UTF-8 text (byte 0xbd at offset 6): save it as UTF-8") and "\n" not in err
