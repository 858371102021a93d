"""HuRIC: how well the grammars read real spoken commands to a home robot.

Reads ``../shared/data/huric/huric_en.jsonl`` (527 commands with their
FrameNet frames) and prints, per frame and overall:

* identification: the command's frames exactly right, in order;
* element exact match: each gold element's span equal to ours after
  lower-casing and whitespace normalisation (elements that only name the
  addressee -- Agent, or a Theme/Inspector/Perceiver/Cognizer/Donor that is
  "you" or "robot" -- are not scored);
* coverage: commands parsed at all.

"Robot frames" are those a wheeled base executes (DESIGN.md's first language
table); the goals (issue 14), on commands never looked at, are >= 93 % element
match over commands made only of robot frames and >= 95 % identification over
all commands.
The baseline, measured in the same run, is a keyword spotter that names the
frame of the first known verb (no grammar): the ratio shows what the grammar
adds.  The grammar was written from the FrameNet/HuRIC conventions, not from
these sentences; ``--split`` also reports each HuRIC subset separately, as a
check on sentences from other sources.

Dev / held-out split: up to the third round the grammar was developed looking
only at the failures of the even-numbered lines of the corpus file (lines 2, 4,
6, ... counting from 1: *dev*).  In the fourth round the failures of lines 1, 5,
9, ... (*dev-2*) were looked at too.  In the fifth round the quarter that had
been held out (lines 3, 7, 11, ...: *quarter*, kept for comparison) was cut in
two: the failures of lines 3, 11, 19, ... (line % 8 == 3, *dev-3*) were looked
at; lines 7, 15, 23, ... (line % 8 == 7, *held-out*) have never been looked at,
and their figures (aggregates only: their failures are never printed) show how
the grammar does on commands it was not written against.  *odd* (dev-2 +
quarter) is the held-out half of the first three rounds, kept for comparison.

Grammar + fallback: a second table scores the same halves when a command no
grammar accepts gets the fallback's proposal (grammars/fallback.py), which the
robot confirms with the user before acting; a proposal counts as identified
only if its frames are right, and the number of proposals and their precision
(right / made) are printed.

Strangers' commands: a third table scores ``tests/grammars/stranger_commands.jsonl``
(or ``--extra PATH``), 100 commands written in HuRIC's conventions, before the
grammar files were read, as other people would speak to a home robot (politeness,
"and then", relative clauses, Path and Manner, "upstairs", indirect requests,
disfluencies).  Its even lines are *stranger-dev* (failures may be looked at);
its odd lines are *stranger-held-out* (aggregates only, failures never printed).

Usage: ``python bench/huric.py [--split] [--errors N]
[--errors-from dev|dev-2|dev-3|stranger-dev] [--extra PATH]``
(``--errors`` prints dev failures unless told otherwise; there is no choice that
prints the held-out eighth's or the strangers' held-out half's); ends with one
JSON line.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from collections import Counter, defaultdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from grammars.frames import ParseError  # noqa: E402
from grammars.parser import parse  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "huric" / "huric_en.jsonl"
STRANGERS = ROOT / "tests" / "grammars" / "stranger_commands.jsonl"

#: HuRIC frame name -> ours
_NAME = {"Being_in_category": "CATEGORIZATION"}
ROBOT = {"MOTION", "CATEGORIZATION", "COTHEME", "CHANGE_DIRECTION", "INSPECTING", "LOCATING",
         "BEING_LOCATED", "ARRIVING", "HOME", "STOP", "RESUME"}
_ADDRESSEE_ROLES = {"THEME", "INSPECTOR", "PERCEIVER", "COGNIZER", "DONOR"}
_ADDRESSEE = {"you", "robot"}

#: the baseline's keyword list: first verb -> frame
_KEYWORDS = {
    "go": "MOTION", "move": "MOTION", "drive": "MOTION", "walk": "MOTION", "follow": "COTHEME",
    "turn": "CHANGE_DIRECTION", "check": "INSPECTING", "inspect": "INSPECTING", "find": "LOCATING",
    "search": "LOCATING", "look": "LOCATING", "enter": "ARRIVING", "bring": "BRINGING",
    "take": "TAKING", "put": "PLACING", "place": "PLACING", "open": "CLOSURE", "close": "CLOSURE",
    "switch": "CHANGE_OPERATIONAL_STATE", "this": "CATEGORIZATION", "there": "BEING_LOCATED",
    "grab": "TAKING", "get": "BRINGING", "carry": "BRINGING", "give": "GIVING",
}


def frame_name(huric: str) -> str:
    return _NAME.get(huric, huric.upper())


def norm(span: str) -> str:
    return re.sub(r"\s+", " ", span.strip().lower())


def scored_elements(frame: dict) -> dict[str, str]:
    out = {}
    for name, span in frame["elements"].items():
        role = name.upper()
        if role == "AGENT":
            continue
        if role in _ADDRESSEE_ROLES and norm(span) in _ADDRESSEE:
            continue
        out[role] = norm(span)
    return out


def keyword_baseline(text: str) -> list[str]:
    for word in text.lower().split():
        if word in _KEYWORDS:
            return [_KEYWORDS[word]]
    return []


def evaluate(rows: list[dict], fallback: bool = False) -> dict:
    """Scores of the grammars on ``rows``; with ``fallback``, of grammar + fallback proposals."""
    per = defaultdict(lambda: Counter())
    overall = Counter()
    robot = Counter()
    base = Counter()
    errors = []
    t0 = time.perf_counter()
    for row in rows:
        gold = [frame_name(f["frame"]) for f in row["frames"]]
        try:
            frames = parse(row["text"], fallback=fallback)
            ours = [f.name.value for f in frames]
            parsed = True
        except ParseError:
            frames, ours, parsed = [], [], False
        ident = ours == gold
        if any(f.proposed for f in frames):
            overall["proposals"] += 1
            overall["proposals_right"] += ident
            if all(g in ROBOT for g in gold):
                robot["proposals"] += 1
                robot["proposals_right"] += ident
        only_robot = all(g in ROBOT for g in gold)
        for bucket in ([overall, robot] if only_robot else [overall]):
            bucket["commands"] += 1
            bucket["parsed"] += parsed
            bucket["identified"] += ident
        for bucket in ([base, robot] if only_robot else [base]):
            bucket["base_commands"] += 1
            bucket["base_identified"] += keyword_baseline(row["text"]) == gold
        for i, gframe in enumerate(row["frames"]):
            name = gold[i]
            stat = per[name]
            stat["frames"] += 1
            stat["identified"] += ident
            stat["parsed"] += parsed
            mine = frames[i] if ident else None
            mine_el = {n: norm(s) for n, s in mine.elements} if mine else {}
            for role, span in scored_elements(gframe).items():
                ok = mine_el.get(role) == span
                stat["elements"] += 1
                stat["element_ok"] += ok
                overall["elements"] += 1
                overall["element_ok"] += ok
                if only_robot:
                    robot["elements"] += 1
                    robot["element_ok"] += ok
        if not ident:
            errors.append((row["text"], gold, ours))
        else:
            for i, gframe in enumerate(row["frames"]):
                mine_el = {n: norm(s) for n, s in frames[i].elements}
                bad = {r: (s, mine_el.get(r)) for r, s in scored_elements(gframe).items() if mine_el.get(r) != s}
                if bad:
                    errors.append((row["text"], gold[i], bad))
    seconds = time.perf_counter() - t0
    return {"per": per, "overall": overall, "robot": robot, "base": base, "errors": errors,
            "seconds": seconds}


def split(rows: list[dict]) -> dict[str, list[dict]]:
    """The parts of the corpus, by line number counted from 1.

    dev (even lines), dev-2 (lines 1, 5, 9, ...), dev-3 (lines 3, 11, 19, ...),
    held-out (lines 7, 15, 23, ...: never looked at), quarter (dev-3 +
    held-out: the held-out part of the fourth round) and odd (dev-2 + quarter:
    the held-out half of the first three rounds).
    """
    numbered = list(enumerate(rows, 1))
    return {"dev": [r for i, r in numbered if i % 2 == 0],
            "dev-2": [r for i, r in numbered if i % 4 == 1],
            "dev-3": [r for i, r in numbered if i % 8 == 3],
            "held-out": [r for i, r in numbered if i % 8 == 7],
            "quarter": [r for i, r in numbered if i % 4 == 3],
            "odd": [r for i, r in numbered if i % 2 == 1]}


def stranger_split(rows: list[dict]) -> dict[str, list[dict]]:
    """The strangers' commands by line number counted from 1: even lines are
    *stranger-dev* (looked at), odd lines *stranger-held-out* (never looked at)."""
    numbered = list(enumerate(rows, 1))
    return {"stranger-dev": [r for i, r in numbered if i % 2 == 0],
            "stranger-held-out": [r for i, r in numbered if i % 2 == 1]}


def read_rows(path: Path) -> list[dict]:
    """The commands of a HuRIC-format file, one JSON object a line; ValueError names a bad line."""
    rows = []
    for number, line in enumerate(path.read_text(encoding="utf-8").splitlines(), 1):
        if not line.strip():
            continue
        row = json.loads(line)
        if not (isinstance(row, dict) and isinstance(row.get("text"), str) and isinstance(row.get("frames"), list)
                and all(isinstance(f, dict) and "frame" in f and isinstance(f.get("elements"), dict)
                        for f in row["frames"])):
            raise ValueError(f"line {number}: needs \"text\" and \"frames\" (each with \"frame\" and \"elements\")")
        rows.append(row)
    return rows


#: the parts whose failures ``--errors`` may print (never a held-out part's)
LOOKED_AT = ("dev", "dev-2", "dev-3", "stranger-dev")
#: the rows of the tables, in order
PARTS = ("dev", "dev-2", "dev-3", "held-out", "quarter", "odd", "all")


def summary(res: dict) -> dict:
    robot, overall = res["robot"], res["overall"]
    return {"robot_commands": robot["commands"],
            "robot_proposals": robot["proposals"], "robot_proposals_right": robot["proposals_right"],
            "proposals": overall["proposals"], "proposals_right": overall["proposals_right"],
            "proposal_precision": pct(overall["proposals_right"], overall["proposals"]),
            "robot_identification": pct(robot["identified"], robot["commands"]),
            "robot_element_match": pct(robot["element_ok"], robot["elements"]),
            "robot_elements": robot["elements"], "robot_elements_right": robot["element_ok"],
            "all_commands": overall["commands"],
            "all_identification": pct(overall["identified"], overall["commands"]),
            "all_element_match": pct(overall["element_ok"], overall["elements"]),
            "robot_baseline_identification": pct(robot["base_identified"], robot["base_commands"]),
            "all_baseline_identification": pct(res["base"]["base_identified"], res["base"]["base_commands"])}


def pct(a: int, b: int) -> float:
    return round(100.0 * a / b, 1) if b else 0.0


#: the columns of the split tables: (summary key, header, width)
_SPLIT_COLUMNS = (("robot_commands", "robot n", 7), ("robot_identification", "ident%", 7),
                  ("robot_element_match", "elem%", 7), ("all_commands", "all n", 6),
                  ("all_identification", "ident%", 7), ("all_element_match", "elem%", 7))


def print_table(figures: dict[str, dict], parts, columns, first: int = 10) -> None:
    """One table: a row per part, a column per (summary key, header, width)."""
    print(f"{'split':{first}} " + " ".join(f"{head:>{width}}" for _, head, width in columns))
    for part in parts:
        print(f"{part:{first}} " + " ".join(f"{figures[part][key]:>{width}}" for key, _, width in columns))


def stranger_table(rows: list[dict], figures: dict) -> dict[str, dict]:
    """Prints the strangers' table (both halves, grammar and keyword baseline) and
    stores it in ``figures["strangers"]``; returns each half's evaluation."""
    parts = stranger_split(rows)
    parts["strangers-all"] = rows
    results = {name: evaluate(subset) for name, subset in parts.items()}
    figures["strangers"] = {name: summary(r) for name, r in results.items()}
    print(f"strangers' commands ({len(rows)}, written before the grammar was read; the held-out "
          "half never looked at):")
    columns = (*_SPLIT_COLUMNS[:3], ("robot_baseline_identification", "base%", 6),
               *_SPLIT_COLUMNS[3:], ("all_baseline_identification", "base%", 6))
    print_table(figures["strangers"], parts, columns, first=18)
    return results


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--split", action="store_true", help="also report each HuRIC subset")
    ap.add_argument("--errors", type=int, default=0, help="print N failures (misidentified or wrong element)")
    ap.add_argument("--errors-from", choices=LOOKED_AT, default="dev",
                    help="which part's failures --errors prints (default: dev; the held-out "
                         "eighth's and the strangers' held-out half's are never printed)")
    ap.add_argument("--extra", type=Path, default=STRANGERS,
                    help="a HuRIC-format file of other speakers' commands, scored in two halves "
                         "(default: tests/grammars/stranger_commands.jsonl)")
    args = ap.parse_args()
    try:
        extra = read_rows(args.extra)
    except (OSError, ValueError) as exc:
        print(f"cannot read the commands of {args.extra} (one HuRIC JSON object a line): {exc}", file=sys.stderr)
        return 2
    if not DATA.exists():
        print(f"no corpus at {DATA}", file=sys.stderr)
        return 2
    rows = read_rows(DATA)
    res = evaluate(rows)
    per, overall, robot, base = res["per"], res["overall"], res["robot"], res["base"]
    print(f"HuRIC {len(rows)} commands, {sum(s['frames'] for s in per.values())} frames, "
          f"{res['seconds']:.2f} s ({1000 * res['seconds'] / len(rows):.2f} ms a command)")
    print(f"{'frame':28} {'n':>4} {'ident%':>7} {'elem%':>7} {'cover%':>7}")
    figures = {"frames": {}}
    for name in sorted(per, key=lambda n: -per[n]["frames"]):
        s = per[name]
        row = {"n": s["frames"], "identification": pct(s["identified"], s["frames"]),
               "element_match": pct(s["element_ok"], s["elements"]),
               "coverage": pct(s["parsed"], s["frames"])}
        figures["frames"][name] = row
        mark = "*" if name in ROBOT else " "
        print(f"{mark}{name:27} {row['n']:>4} {row['identification']:>7} {row['element_match']:>7} {row['coverage']:>7}")
    for label, s in (("robot-frame commands", robot), ("all commands", overall)):
        print(f"{label:28} {s['commands']:>4} ident {pct(s['identified'], s['commands'])}%  "
              f"elements {pct(s['element_ok'], s['elements'])}%  coverage {pct(s['parsed'], s['commands'])}%")
    b = pct(base["base_identified"], base["base_commands"])
    g = pct(overall["identified"], overall["commands"])
    print(f"baseline (first-verb keyword spotter): ident {b}%; grammar/baseline = {g / b if b else 0:.2f}x")
    figures.update({
        "robot_identification": pct(robot["identified"], robot["commands"]),
        "robot_element_match": pct(robot["element_ok"], robot["elements"]),
        "robot_coverage": pct(robot["parsed"], robot["commands"]),
        "all_identification": g, "all_element_match": pct(overall["element_ok"], overall["elements"]),
        "all_coverage": pct(overall["parsed"], overall["commands"]),
        "baseline_identification": b, "ms_per_command": round(1000 * res["seconds"] / len(rows), 3),
    })
    if args.split:
        subsets = sorted({r["subset"] for r in rows})
        figures["subsets"] = {}
        for sub in subsets:
            r = evaluate([x for x in rows if x["subset"] == sub])
            o = r["overall"]
            figures["subsets"][sub] = pct(o["identified"], o["commands"])
            print(f"  subset {sub:12} {o['commands']:>4} ident {pct(o['identified'], o['commands'])}%  "
                  f"elements {pct(o['element_ok'], o['elements'])}%")
    halves = split(rows)
    figures["split"] = {}
    half_res = {}
    for half, subset in halves.items():
        r = evaluate(subset)
        half_res[half] = r
        figures["split"][half] = summary(r)
    figures["split"]["all"] = summary(res)
    print_table(figures["split"], PARTS, _SPLIT_COLUMNS)
    held = figures["split"]["held-out"]
    met = {"robot_element_match": held["robot_element_match"] >= 93.0,
           "all_identification": held["all_identification"] >= 95.0}
    figures["goals_met_on_held_out"] = met
    print(f"goals on the held-out eighth (never looked at): robot element match {held['robot_element_match']}% "
          f"({held['robot_elements_right']}/{held['robot_elements']}, goal >= 93): "
          f"{'met' if met['robot_element_match'] else 'not met'}; all-frame identification "
          f"{held['all_identification']}% (goal >= 95): {'met' if met['all_identification'] else 'not met'}")
    # grammar + fallback: where no grammar accepts a command, the fallback's proposal
    # (which the robot has confirmed before acting) counts only if its frames are right
    figures["fallback"] = {}
    for half, subset in (*halves.items(), ("all", rows)):
        figures["fallback"][half] = summary(evaluate(subset, fallback=True))
    print("grammar + fallback (a proposal counts only if its frames are right):")
    print_table(figures["fallback"], PARTS, (*_SPLIT_COLUMNS, ("proposals", "proposals", 9),
                                             ("proposals_right", "right", 6),
                                             ("proposal_precision", "precision%", 10)))
    half_res.update(stranger_table(extra, figures))
    shown = half_res[args.errors_from]
    for text, gold, ours in shown["errors"][: args.errors]:
        if isinstance(gold, list):
            print(f"  MISS {text!r}: gold {gold} ours {ours}")
        else:
            print(f"  ELEM {text!r}: {gold} {ours}")
    print(json.dumps(figures, sort_keys=True))
    return 0


if __name__ == "__main__":
    sys.exit(main())
