"""``semmap demo``, and ``semmap run`` on the simulated robot.

``semmap run -w W SCRIPT`` carries a script out on the simulated robot when the
world has a map (``map.yaml``); a world without one falls back to the language
part's reporting run.  ``SCRIPT`` may be ``-``: lines are read from standard
input as they come (a conversation).  ``--plan P.pnml`` runs another Petri Net
Plan; ``--no-robot`` only reports what would be done.

``semmap demo [--out DIR]`` builds a world from ``examples/office``, runs
``examples/office/tour.txt`` on the robot, prints the transcript and writes
``before/`` and ``after/`` pictures, ``tour.png`` (the robot's path) and the saved
world (``DIR/world``) into DIR (default ``./demo-out``).
"""

from __future__ import annotations

import argparse
import shutil
import sys
import time
from pathlib import Path
from typing import Iterable, Iterator, TextIO

from kb.errors import SemmapError
from semmap.cli_common import SCRIPT_GOAL_SECONDS, add_goal_options, add_world_option, open_world, world_path

__all__ = ["register", "cmd_run", "cmd_demo", "run_script", "script_lines", "DemoError", "draw_tour"]


class DemoError(SemmapError):
    """The demo cannot write its output folder."""


def script_lines(source: str | Path, stdin: TextIO | None = None) -> Iterator[str]:
    """The utterances of a script, comments and blank lines dropped; ``-`` reads stdin lazily.

    Raises:
        ParseError: the file cannot be read.
    """
    if str(source) == "-":
        stream = stdin if stdin is not None else sys.stdin
        for line in stream:
            s = line.strip()
            if s and not s.startswith("#"):
                yield s
        return
    from semmap.cli_language import read_script
    yield from read_script(Path(source))


def _print_turn(turn, as_json: bool, out: TextIO) -> None:
    if as_json:
        out.write(turn.to_json_text() + "\n")
    else:
        if turn.utterance:
            out.write(f"user: {turn.utterance}\n")
        out.write(f"robot: {turn.reply}\n")
    out.flush()


def run_script(session, lines: Iterable[str], *, as_json: bool = False, out: TextIO | None = None) -> list:
    """Greet, then answer each line on the robot, printing the transcript as it goes."""
    from semmap.dialogue import Turn
    stream = out if out is not None else sys.stdout
    turns = [Turn("", action="WELCOME", reply=session.start())]
    _print_turn(turns[0], as_json, stream)
    for line in lines:
        turn = session.handle(line)
        turns.append(turn)
        _print_turn(turn, as_json, stream)
    return turns


def cmd_run(args: argparse.Namespace) -> int:
    from semmap.behaviour import load_plan
    from semmap.robot import RobotSession
    path = world_path(args)
    if getattr(args, "no_robot", False) or (path.is_dir() and not (path / "map.yaml").is_file()):
        from semmap.cli_language import cmd_run as language_run
        return language_run(args)
    plan = load_plan(args.plan) if getattr(args, "plan", None) else None
    # read the script before the world is touched: a bad script leaves it as it was
    lines: Iterable[str] = script_lines(args.script) if args.script == "-" else list(script_lines(args.script))
    with open_world(args) as kb:
        session = RobotSession(kb, plan=plan, seed=getattr(args, "seed", 0) or 0)
        session.query_timeout = getattr(args, "timeout", None)
        run_script(session, lines, as_json=args.json)
    return 0


def draw_tour(sm, trail, out: Path, scale: int = 2) -> Path:
    """The overview with the robot's path (green) and where it ended (red), cropped, with a
    scale bar and the map frame's axes (:func:`mapping.render.render_tour`)."""
    from mapping.occupancy import MapError
    from mapping.render import render_tour
    try:
        return render_tour(sm, trail, out, scale)
    except MapError as e:
        raise DemoError(str(e)) from None


def cmd_demo(args: argparse.Namespace) -> int:
    from kb.store import WorldKB
    from mapping.render import render
    from semmap.cli_mapping import EXAMPLES_DIR, init_example
    from semmap.robot import RobotSession, world_semantic_map

    t0 = time.perf_counter()
    example = args.example
    tour = Path(args.tour) if args.tour else EXAMPLES_DIR / example / "tour.txt"
    lines = list(script_lines(tour))
    out = Path(args.out)
    world = out / "world"
    if out.exists() and not out.is_dir():
        raise DemoError(f"{out} is not a folder: choose another --out")
    if world.exists():
        if not ((world / "world.pl").exists() or (world / "journal.pl").exists()):
            raise DemoError(f"{world} exists and is not a world: choose another --out")
        shutil.rmtree(world)
    for sub in ("before", "after"):
        shutil.rmtree(out / sub, ignore_errors=True)
    out.mkdir(parents=True, exist_ok=True)
    init_example(world, example)
    with WorldKB.open(world) as kb:
        before = world_semantic_map(kb)
        render(before, out / "before")
        session = RobotSession(kb, seed=args.seed)
        transcript: list[str] = []

        class _Tee:
            def write(self, s: str) -> int:
                transcript.append(s)
                return sys.stdout.write(s)

            def flush(self) -> None:
                sys.stdout.flush()

        run_script(session, lines, out=_Tee())  # type: ignore[arg-type]
        kb.save()
        render(session.sm, out / "after")
        draw_tour(session.sm, session.sim.trail, out / "tour.png")
        (out / "transcript.txt").write_text("".join(transcript), encoding="utf-8")
        n_before, n_after = len(before.tags.objects), len(session.sm.tags.objects)
    print(f"demo: {len(lines)} lines, {n_before} -> {n_after} objects, robot drove "
          f"{session.sim.odometer:.1f} m in {time.perf_counter() - t0:.1f} s; wrote {out}/before, {out}/after, "
          f"{out}/tour.png, {out}/transcript.txt and the saved world {world}")
    return 0


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``demo``; make ``run`` carry scripts out on the simulated robot."""
    run = subparsers.choices.get("run")
    if run is None:
        run = subparsers.add_parser("run", help="run a natural-language command script on the robot")
        add_world_option(run)
        run.add_argument("script", help="the script: one utterance a line ('-': standard input)")
        run.add_argument("--json", action="store_true", help="one JSON object a turn")
    run.add_argument("--plan", metavar="P.pnml", help="the Petri Net Plan (default: the bundled acquisition plan)")
    run.add_argument("--no-robot", action="store_true", help="only report what would be done (no simulated robot)")
    run.add_argument("--seed", type=int, default=0, help="seed of the simulated sensors (default 0)")
    add_goal_options(run, unsafe=False, default_timeout=SCRIPT_GOAL_SECONDS)  # for its `?-` lines
    run.set_defaults(func=cmd_run)

    p = subparsers.add_parser("demo", help="the main job: a tour of the office example on the simulated robot")
    p.add_argument("--out", default="demo-out", metavar="DIR", help="output folder (default: ./demo-out)")
    p.add_argument("--example", default="office", choices=["office", "home"], help="the example (default office)")
    p.add_argument("--tour", metavar="SCRIPT", help="another script (default: the example's tour.txt)")
    p.add_argument("--seed", type=int, default=0, help="seed of the simulated sensors (default 0)")
    p.set_defaults(func=cmd_demo)
