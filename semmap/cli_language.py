"""Sub-commands of the language part: ``semmap parse`` and ``semmap run``."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

from kb.errors import SemmapError

__all__ = ["register", "cmd_parse", "cmd_run", "read_script", "CONTEXTS"]

CONTEXTS = ("motion", "confirmation", "categorization")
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
    r.set_defaults(func=cmd_run)


def _frames_text(frames) -> str:
    lines = []
    for f in frames:
        els = ", ".join(f"{k}={v!r}" for k, v in f.elements)
        mark = "  [proposed: the robot asks before acting]" if f.proposed else ""
        lines.append(f"{f.name.value}({f.lexical_unit!r}{', ' if els else ''}{els}){mark}")
    lines += [f"unknown: {u!r} (no frame has its verb)" for u in getattr(frames, "unknown", ())]
    return "\n".join(lines)


def frames_json(frames: list) -> dict:
    """``{"frames": [...]}``, plus ``"unknown": [...]`` for later commands whose verb no frame has."""
    out: dict = {"frames": [f.to_json() for f in frames]}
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
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise ParseError(f"cannot read {path}: {exc}") from None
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


def read_script(path: Path) -> list[str]:
    """The utterances of a command script: comments and blank lines dropped."""
    from grammars.frames import ParseError

    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise ParseError(f"cannot read script {path}: {exc}") from None
    out = []
    for line in text.splitlines():
        stripped = line.strip()
        if not stripped or stripped.startswith("#"):
            continue
        out.append(stripped)
    return out


def cmd_run(args: argparse.Namespace) -> int:
    from kb.terms import to_json
    from semmap.cli_common import open_world
    from semmap.dialogue import Dialogue, Turn

    lines = read_script(Path(args.script))
    kb = open_world(args, readonly=True)
    try:
        dialogue = Dialogue(kb)
        for line in lines:
            if line.startswith("?-"):
                goal = line[2:].strip().rstrip(".")
                try:
                    answers = kb.query_text(goal, limit=20)
                    reply = json.dumps([{k: to_json(v) for k, v in a.items()} for a in answers]) \
                        if answers else "false."
                except SemmapError as exc:
                    reply = f"error: {exc}"
                turn = Turn(line, action="QUERY", reply=reply)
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
