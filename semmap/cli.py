"""The ``semmap`` command line: one console script, a sub-command per job.

Exit status: 0 done (for ``query``: at least one answer), 1 a query with no
answer, 2 bad input or usage (one line on stderr saying what to fix).
"""

from __future__ import annotations

import argparse
import importlib
import re
import shutil
import sys
from pathlib import Path
from typing import Sequence

from kb.errors import KBError, SemmapError
from kb.store import WorldKB
from kb.terms import to_json
from semmap.cli_common import add_world_option, format_answer, open_world, print_json, world_path

__all__ = ["main", "build_parser"]

# The parts' command modules, each with register(subparsers).
PART_COMMANDS = ("cli_language", "cli_ontology", "cli_mapping", "cli_tag", "cli_places",
                 "cli_robot", "cli_web")


class _Parser(argparse.ArgumentParser):
    """argparse, but usage errors are one line (and exit status 2)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        missing = re.fullmatch(r"argument (\S+): expected one argument", message)
        if missing:  # argparse takes "--pose -1,2,0" for two options
            option = missing.group(1).split("/")[-1]
            message += f" (give {option} a value; one that starts with '-' is written {option}=VALUE)"
        self.exit(2, f"{self.prog}: error: {message} (see `{self.prog} --help`)\n")


def cmd_init(args: argparse.Namespace) -> int:
    path = world_path(args)
    if path.exists() and not path.is_dir():
        raise KBError(f"{path} is a file, not a folder: choose another folder for the world")
    if path.exists() and any(path.iterdir()):
        if not args.force:
            raise KBError(f"{path} already exists and is not empty: choose another folder, "
                          "or pass --force to replace it")
    staging = path.with_name(path.name + ".init-tmp")
    try:
        if staging.exists():
            shutil.rmtree(staging)
        staging.mkdir(parents=True)
    except OSError as e:
        raise KBError(f"cannot create {path}: {e.strerror or e}; choose another folder") from None
    try:
        if args.example:
            from semmap.cli_mapping import init_example
            init_example(staging, args.example)
        else:
            with WorldKB.open(staging, create=True) as kb:
                _load_domain(kb, staging)
                kb.save()
        if path.exists():
            shutil.rmtree(path)
        staging.rename(path)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    print(f"created world {path}" + (f" from the {args.example} example" if args.example else ""))
    return 0


def _load_domain(kb: WorldKB, world: Path) -> None:
    """Give a new world its copy of the taxonomy and the domain facts."""
    try:
        from ontology.bridge import sync_domain
        from ontology.taxonomy import load_world_taxonomy
    except ImportError:
        return
    sync_domain(kb, load_world_taxonomy(world))


def cmd_query(args: argparse.Namespace) -> int:
    kb = open_world(args, readonly=True)
    try:
        answers = kb.solve_text(args.goal, limit=args.limit)
    finally:
        kb.close()
    if args.json:
        print_json([{k: to_json(v) for k, v in values.items()} for values, _ in answers])
    elif answers:
        print(" ;\n".join(format_answer(shown) for _, shown in answers) + ".")
    else:
        print("false.")
    return 0 if answers else 1


def _change(args: argparse.Namespace, kind: str) -> int:
    with open_world(args) as kb:
        term = kb.parse_term(args.fact)
        if kind == "assert":
            kb.assert_(term)
            print("asserted.")
            return 0
        removed = kb.retract_all(term) if args.all else int(kb.retract(term))
        print(f"retracted {removed}." if removed else "nothing matched.")
        return 0 if removed else 1


def cmd_save(args: argparse.Namespace) -> int:
    with open_world(args) as kb:
        kb.save()
    print(f"saved {world_path(args) / 'world.pl'}")
    return 0


def cmd_repl(args: argparse.Namespace) -> int:
    from semmap.repl import run_repl
    with open_world(args) as kb:
        return run_repl(kb, history=args.history)


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="semmap", description="Semantic maps for mobile robots: build, keep and use them.")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    p = sub.add_parser("init", help="create a new world, empty or from an example")
    add_world_option(p)
    p.add_argument("--example", choices=["office", "home"], help="start from a bundled example, built")
    p.add_argument("--force", action="store_true", help="replace an existing folder")
    p.set_defaults(func=cmd_init)

    p = sub.add_parser("query", help="run a Prolog goal and print each answer")
    add_world_option(p)
    p.add_argument("goal", help="a Prolog goal, e.g. 'position(phdRoom, P)'")
    p.add_argument("--json", action="store_true", help="print the answers as one JSON list")
    p.add_argument("--limit", type=int, default=None, metavar="N", help="at most N answers")
    p.set_defaults(func=cmd_query)

    for name in ("assert", "retract"):
        p = sub.add_parser(name, help=f"{name} a fact (journaled at once)")
        add_world_option(p)
        p.add_argument("fact", help="a Prolog fact, e.g. \"label(phdRoom, 'phd room')\"")
        if name == "retract":
            p.add_argument("--all", action="store_true", help="retract every matching fact")
        p.set_defaults(func=lambda a, n=name: _change(a, n))

    p = sub.add_parser("save", help="write the snapshot world.pl and empty the journal")
    add_world_option(p)
    p.set_defaults(func=cmd_save)

    p = sub.add_parser("repl", help="interactive Prolog and plain-language session")
    add_world_option(p)
    p.add_argument("--history", default=None, metavar="FILE",
                   help="history file (default: ~/.semmap_history)")
    p.set_defaults(func=cmd_repl)

    for module in PART_COMMANDS:
        try:
            mod = importlib.import_module(f"semmap.{module}")
        except ModuleNotFoundError as e:
            if e.name == f"semmap.{module}":
                continue
            raise
        mod.register(sub)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "limit", None) is not None and args.limit < 1:
        parser.error(f"--limit must be at least 1, got {args.limit}")
    try:
        return int(args.func(args) or 0)
    except SemmapError as e:
        print(f"semmap: error: {_one_line(str(e))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("semmap: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


def _one_line(text: str) -> str:
    return " ".join(text.split())


if __name__ == "__main__":
    sys.exit(main())
