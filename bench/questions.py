"""Questions and statements about the map: the share answered right, a keyword baseline, latency.

The sets are the project's own (``tests/semmap/questions_*.jsonl``), on both bundled
examples (office, home), across every kind of question of issue 14 (where, which room,
what is in / near, how many, is there, is X open / red, is X a kind of Y, colour,
material, size, kind, how far, which rooms connect, the way, where the robot is, which
rooms / objects) and statements of a fact (the world must hold the fact afterwards), an
unknown name (the robot must ask back) and a question the KB cannot answer.

* *held-out* (``questions_heldout.jsonl``, 67 items) was written first, worded as a
  stranger would, before the question grammar existed, and its failures are never
  printed: it is the estimate on unseen questions;
* *held-out-2* (``questions_heldout2.jsonl``, 36 items) was written later, by someone who
  had not read the grammar, after it reached 100 % on *held-out*; its failures are never
  printed either (first measured at 88.9 %, against 100 % on *held-out*: the grammar had
  learnt the first set's wording).  Its twin half (the other 36 items written with it) went
  into *dev*;
* *held-out-3* (``questions_heldout3.jsonl``, 50 items) was written after *held-out-2*
  reached 97 %, again before reading the grammar or the other sets (only the examples'
  ``tags.yaml``), 100 items across every kind above, worded as many strangers would
  (polite forms, "could you tell me", "whereabouts", "got any", "pls", "right now",
  compound subjects, contractions, a few typos); the odd lines form this set, whose
  failures are never printed, the even lines went into *dev* (first measured at 72.0 %);
* *dev* (``questions_dev.jsonl``, 271 items) is what the grammar and the answers were
  developed on (``--errors`` prints its failures): the first 107, the 50 even lines of
  *held-out-3*'s batch, then 114 sentences written while fixing those, each a new wording
  of a kind the batch had shown weak (same author, never copied from a held-out set).

Only the totals of the held-out sets are printed, never their failures; the held-out-3
per-kind counts are left out too (printed and in the JSON line: its total only).

An item is right when the reply holds every expected word (``a|b``: either), starts
with "Yes"/"No" for a yes/no question, asks back when it should (and only then), states
a distance equal to the route length (mapping.planning, from the robot) within 0.15 m,
leaves the asked fact true in the world for a statement, and never holds a parser
diagnostic.  Questions run in one robot session per world, which must leave the world's
facts as they were; each statement runs on a fresh copy of the world.

Baseline (same run, same judge): a keyword answerer with the same KB and no grammar:
it finds the longest label in the text, answers "where" with ``located_in/2``, "how
many" by counting labels, "is there" by a label's existence, "colour" with
``property/3``, and anything else with "I don't know".

Latency: text to reply through the dialogue (the grammars, the question fallback,
grounding, the query, the sentence), in process, for each question (statements
excluded: they write to disk), the best of 3 runs each, median and p90 over the questions; the "how far" and "way" questions also
plan a metric route (A*), reported apart.  Timings are noisy on a shared machine.

Usage: ``python bench/questions.py [--errors]``; ends with one JSON line.
"""

from __future__ import annotations

import json
import os
import re
import shutil
import statistics
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

SETS = {"dev": ROOT / "tests" / "semmap" / "questions_dev.jsonl",
        "held-out": ROOT / "tests" / "semmap" / "questions_heldout.jsonl",
        "held-out-2": ROOT / "tests" / "semmap" / "questions_heldout2.jsonl",
        "held-out-3": ROOT / "tests" / "semmap" / "questions_heldout3.jsonl"}
_DIAGNOSTIC = re.compile(r"at character \d|grammar|\^|unexpected (word|character)|Traceback", re.IGNORECASE)
_METRES = re.compile(r"(\d+(?:\.\d+)?)\s*m\b")


def load_set(name: str) -> list[dict]:
    """The items of one set (``dev`` or ``held-out``)."""
    return [json.loads(line) for line in SETS[name].read_text(encoding="utf-8").splitlines() if line.strip()]


def judge(item: dict, reply: str, asked: bool, kb: Any, route_length: float | None = None) -> bool:
    """True if ``reply`` (``asked``: the robot asked back) is a right answer to ``item``."""
    low = reply.lower()
    if _DIAGNOSTIC.search(reply):
        return False
    if bool(item.get("ask")) != asked:
        return False
    for want in item.get("expect", []):
        if not any(alt.lower() in low for alt in want.split("|")):
            return False
    if "yes" in item and not low.startswith("yes" if item["yes"] else "no"):
        return False
    if "route" in item:
        said = [float(m) for m in _METRES.findall(reply)]
        if route_length is None or not any(abs(v - route_length) <= 0.15 for v in said):
            return False
    if "fact" in item:
        return kb.ask(kb.parse_term(item["fact"]))
    return True


def _world(tmp: Path, name: str) -> Path:
    from semmap.cli_mapping import init_example
    path = tmp / name
    init_example(path, name)
    return path


def _route_length(session: Any, target: str) -> float | None:
    from mapping.planning import plan_route
    from mapping.occupancy import MapError
    try:
        return plan_route(session.sm, (session.sim.x, session.sim.y, session.sim.theta), target).length
    except MapError:
        return None


class KeywordBaseline:
    """Answers by keywords and labels over the same KB, no grammar (see the module doc)."""

    def __init__(self, kb: Any):
        from kb.terms import Var, term
        self.kb, self.term, self.Var = kb, term, Var
        self.labels = sorted({(str(getattr(a["L"], "value", a["L"])), a["S"])
                              for a in kb.query(term("label", Var("S"), Var("L")))}, key=lambda p: -len(p[0]))

    def _find(self, text: str) -> tuple[str, list[str]]:
        low = f" {text.lower()} "
        for label, _ in self.labels:
            for form in (label, label + "s", label + "es"):
                if f" {form} " in low.replace("?", " "):
                    return label, [s for lab, s in self.labels if lab == label]
        return "", []

    def reply(self, text: str) -> str:
        term, Var = self.term, self.Var
        low = text.lower()
        label, syms = self._find(text)
        if not syms:
            return "I don't know."
        if "how many" in low:
            return f"There are {len(syms)} {label}s."
        if low.startswith(("is there", "are there")):
            return f"Yes, there is a {label}."
        if "colo" in low:
            a = self.kb.query_one(term("property", syms[0], "color", Var("V")))
            return f"It is {a['V']}." if a else "I don't know."
        if "where" in low or "which room" in low:
            a = self.kb.query_one(term("located_in", syms[0], Var("A")))
            return f"The {label} is in the {a['A']}." if a else "I don't know."
        return "I don't know."


def _facts(kb: Any) -> list[str]:
    from kb.terms import to_text
    return sorted(to_text(f) for f in kb.facts("world"))


def run(errors: bool = False) -> dict:
    from grammars.parser import parse
    from kb.store import WorldKB
    from semmap.questions import about_the_map, answer
    from semmap.robot import RobotSession

    result: dict = {}
    latencies: list[float] = []
    route_latencies: list[float] = []
    untouched = True
    with tempfile.TemporaryDirectory() as tmp_name:
        tmp = Path(tmp_name)
        worlds = {w: _world(tmp, w) for w in ("office", "home")}
        for set_name in SETS:
            items = load_set(set_name)
            right = base_right = 0
            failures = []
            by_kind: dict[str, list[int]] = {}
            for w, path in worlds.items():
                mine = [it for it in items if it["world"] == w]
                copy = tmp / f"{set_name}-{w}"
                shutil.copytree(path, copy)
                with WorldKB.open(copy) as kb:
                    session = RobotSession(kb)
                    session.start()
                    baseline = KeywordBaseline(kb)
                    before = _facts(kb)
                    for it in mine:
                        if "fact" in it or it["kind"].startswith("statement"):
                            continue
                        ok, base_ok = _one(it, session, kb, baseline)
                        right, base_right = right + ok, base_right + base_ok
                        by_kind.setdefault(it["kind"], []).append(ok)
                        if not ok:
                            failures.append((it, session.log[-1].reply))
                        (route_latencies if it["kind"] in ("distance", "way") else latencies).append(
                            _latency(it["text"], kb, session.dialogue.routes, parse, about_the_map, answer))
                    untouched = untouched and _facts(kb) == before
                for it in mine:
                    if not ("fact" in it or it["kind"].startswith("statement")):
                        continue
                    fresh = tmp / f"{set_name}-{w}-{len(failures)}-{right}-{base_right}"
                    shutil.copytree(path, fresh)
                    with WorldKB.open(fresh) as kb:
                        session = RobotSession(kb)
                        session.start()
                        ok, base_ok = _one(it, session, kb, KeywordBaseline(kb))
                    right, base_right = right + ok, base_right + base_ok
                    by_kind.setdefault(it["kind"], []).append(ok)
                    if not ok:
                        failures.append((it, session.log[-1].reply))
                    shutil.rmtree(fresh, ignore_errors=True)
            n = len(items)
            result[set_name] = {"n": n, "right": round(100 * right / n, 1),
                                "baseline_right": round(100 * base_right / n, 1),
                                "kinds": {k: f"{sum(v)}/{len(v)}" for k, v in sorted(by_kind.items())}}
            if set_name == "held-out-3":
                result[set_name]["kinds"] = {}  # its total only (see the module doc)
            if errors and set_name == "dev":
                for it, reply in failures:
                    print(f"  FAIL [{it['world']}] {it['text']!r} -> {reply}")
    result["latency_ms"] = {"median": round(statistics.median(latencies), 3),
                            "p90": round(sorted(latencies)[int(0.9 * len(latencies))], 3),
                            "route_median": round(statistics.median(route_latencies), 3) if route_latencies else None}
    result["questions_leave_world_untouched"] = untouched
    return result


def _latency(text: str, kb: Any, routes: Any, parse: Any, about_the_map: Any, answer: Any) -> float:
    """Milliseconds from the text to the reply: the dialogue's whole path (the grammars,
    the question fallback when they take nothing, grounding, the KB query, the sentence),
    the best of 3 runs (the machine is shared: the least disturbed run is the one that
    measures the code).  ``parse``, ``about_the_map`` and ``answer`` are kept for callers
    of the old signature."""
    from semmap.dialogue import Dialogue
    best = float("inf")
    for _ in range(3):
        dialogue = Dialogue(kb)  # a fresh one: nothing pending, nothing mentioned
        dialogue.routes = routes
        t0 = time.perf_counter()
        dialogue.handle(text)
        best = min(best, (time.perf_counter() - t0) * 1000)
    return best


def _one(item: dict, session: Any, kb: Any, baseline: KeywordBaseline) -> tuple[bool, bool]:
    """Run one item on the robot session (and the baseline); (right, baseline right)."""
    route = _route_length(session, item["route"]) if "route" in item else None
    turn = session.handle(item["text"])
    if turn.question:
        session.dialogue.pending = None  # the next item is a new question, not the answer
    ok = judge(item, turn.reply, turn.question, kb, route)
    base = baseline.reply(item["text"])
    base_ok = judge(item, base, base.endswith("?"), kb, route) if "fact" not in item else False
    return ok, base_ok


def main() -> None:
    errors = "--errors" in sys.argv
    r = run(errors)
    for name in SETS:
        s = r[name]
        print(f"{name:10} n={s['n']:3}  right {s['right']:5.1f} %   keyword baseline {s['baseline_right']:5.1f} %")
        if s["kinds"]:
            print("          " + "  ".join(f"{k} {v}" for k, v in s["kinds"].items()))
    lat = r["latency_ms"]
    print(f"question answered (text to reply, the whole dialogue): median {lat['median']} ms, p90 {lat['p90']} ms; "
          f"with a metric route (how far, the way): median {lat['route_median']} ms")
    print(f"questions left the world untouched: {r['questions_leave_world_untouched']}")
    print(json.dumps(r, sort_keys=True))


if __name__ == "__main__":
    main()
