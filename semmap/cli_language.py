"""Sub-commands of the language part: ``semmap parse`` and ``semmap run``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path


__all__ = ["register", "cmd_parse", "cmd_run", "read_script", "CONTEXTS"]

CONTEXTS = ("motion", "confirmation", "categorization", "question")
"""The values of :class:`grammars.parser.Context`, for ``--context``: written out so that
building the parser does not load the grammars (a test keeps the two equal)."""


def register(subparsers: argparse._SubParsersAction) -> None:
    """Add ``parse`` and ``run``."""
    from semmap.cli_common import add_world_option

    p = subparsers.add_parser("parse", help="frames of a command (no world needed)")
    p.add_argument("text", nargs="?", help="the command, e.g. 'go to the phd room'")
    p.add_argument("--file", metavar="F", help="parse every line of F (one JSON object a line with --json)")
    p.add_argument("--context", choices=CONTEXTS,
                   help="the grammar set to try first (default: every set)")
    p.add_argument("--json", action="store_true", help="print JSON")
    p.add_argument("--strict", action="store_true",
                   help="grammars only: no fallback proposal for a phrasing they do not accept")
    p.set_defaults(func=cmd_parse)

    r = subparsers.add_parser("run", help="run a natural-language command script on a world")
    add_world_option(r)
    r.add_argument("script", help="the script: one utterance a line, '#' comments, '?-' queries")
    r.add_argument("--json", action="store_true", help="one JSON object a turn")
    r.add_argument("--debug", action=_DebugAction,
                   help="when nothing parses, also say the parser's diagnostic (as SEMMAP_DEBUG=1)")
    r.set_defaults(func=cmd_run)


class _DebugAction(argparse.Action):
    """``--debug``: the robot's replies also carry the parser's diagnostic (``SEMMAP_DEBUG=1``),
    for ``semmap run`` on the robot as on the language part alone."""

    def __init__(self, option_strings, dest, **kwargs):
        super().__init__(option_strings, dest, nargs=0, default=False, **kwargs)

    def __call__(self, parser, namespace, values, option_string=None):
        import os
        os.environ["SEMMAP_DEBUG"] = "1"
        setattr(namespace, self.dest, True)


def _frames_text(frames) -> str:
    lines = []
    for f in frames:
        els = ", ".join(f"{k}={v!r}" for k, v in f.elements)
        mark = "  [proposed: the robot asks before acting]" if f.proposed else \
            "  [question: answered from the map]" if f.question else ""
        lines.append(f"{f.name.value}({f.lexical_unit!r}{', ' if els else ''}{els}){mark}")
    lines += [f"unknown: {u!r} (no frame has its verb)" for u in getattr(frames, "unknown", ())]
    return "\n".join(lines)


def _frame_json(frame) -> dict:
    """A frame's JSON; a question or a stated fact also gets the Prolog ``"goal"`` it asks."""
    from kb.terms import to_text
    from semmap.questions import goal_of
    out = frame.to_json()
    goal = goal_of(frame)
    if goal is not None:
        out["goal"] = to_text(goal)
    return out


def frames_json(frames: list) -> dict:
    """``{"frames": [...]}``, plus ``"unknown": [...]`` for later commands whose verb no frame has.

    A question's frame (or a stated fact's) carries ``"goal"``: the Prolog goal written from
    its words alone (``semmap run --json`` shows the goal run in the world)."""
    out: dict = {"frames": [_frame_json(f) for f in frames]}
    unknown = getattr(frames, "unknown", ())
    if unknown:
        out["unknown"] = list(unknown)
    return out


def cmd_parse(args: argparse.Namespace) -> int:
    from grammars.frames import ParseError
    from grammars.parser import parse

    if (args.text is None) == (args.file is None):
        raise ParseError("give either TEXT or --file F")
    if args.text is not None:
        frames = parse(args.text, args.context, fallback=not args.strict)
        if args.json:
            print(json.dumps(frames_json(frames), ensure_ascii=False))
        else:
            print(_frames_text(frames))
        return 0
    path = Path(args.file)
    try:
        lines = path.read_text(encoding="utf-8-sig").splitlines()  # a byte-order mark (Windows editors) is no word
    except (OSError, UnicodeDecodeError) as exc:
        raise ParseError(f"cannot read {path}: {_decode_hint(exc)}") from None
    failed = 0
    for line in lines:
        try:
            frames = parse(line, args.context, fallback=not args.strict)
            out = frames_json(frames)
        except ParseError as exc:
            failed += 1
            out = {"error": str(exc)}
        if args.json:
            print(json.dumps(out, ensure_ascii=False))
        else:
            print(out["error"] if "error" in out else _frames_text(frames).replace("\n", " ; "))
    return 0


def _decode_hint(exc: Exception) -> str:
    """The reason a text file cannot be read, with what to do about bytes that are not UTF-8."""
    if isinstance(exc, UnicodeDecodeError):
        return f"it is not UTF-8 text (byte 0x{exc.object[exc.start]:02x} at offset {exc.start}): save it as UTF-8"
    return str(exc)


def read_script(path: Path) -> list[str]:
    """The utterances of a command script: comments and blank lines dropped."""
    from grammars.frames import ParseError

    try:
        text = path.read_text(encoding="utf-8-sig")  # a byte-order mark (Windows editors) is no word
    except (OSError, UnicodeDecodeError) as exc:
        raise ParseError(f"cannot read script {path}: {_decode_hint(exc)}") from None
    out = []
    for line in text.splitlines():
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        out.append(stripped)
    return out


def _routes(kb):
    """Routes for "how far" / "the way to" questions, from ``robot_pose/1``, in a world with a map
    (None without one); the map is loaded at the first such question."""
    if not (Path(kb.path) / "map.yaml").is_file():
        return None
    cache: dict = {}

    def routes(source, target):
        from kb.terms import Compound, Var, term
        from mapping.occupancy import MapError
        from mapping.planning import plan_route
        from semmap.robot import world_semantic_map
        if "sm" not in cache:
            cache["sm"] = world_semantic_map(kb)
        if source is None:
            a = kb.query_one(term("robot_pose", Var("P")))
            if a is None or not isinstance(a["P"], Compound):
                raise MapError("the map has no pose of mine yet (robot_pose/1)")
            source = tuple(float(v) for v in a["P"].args)
        return plan_route(cache["sm"], source, target)
    return routes


def cmd_run(args: argparse.Namespace) -> int:
    from semmap.cli_common import open_world, script_query
    from semmap.dialogue import Dialogue, Turn

    lines = read_script(Path(args.script))
    kb = open_world(args, readonly=True)
    try:
        dialogue = Dialogue(kb)
        dialogue.routes = _routes(kb)
        for line in lines:
            if line.startswith("?-"):  # sandboxed, with a time and answer limit
                turn = Turn(line, action="QUERY", reply=script_query(kb, line, getattr(args, "timeout", None)))
            else:
                turn = dialogue.handle(line)
            if args.json:
                print(turn.to_json_text())
            else:
                print(f"user: {line}")
                print(f"robot: {turn.reply}")
            sys.stdout.flush()
    finally:
        kb.close()
    return 0
