"""The ``semmap`` command line: one console script, a sub-command per job.

Exit status: 0 done (for ``query``: at least one answer), 1 a query with no
answer, 2 bad input or usage (one line on stderr saying what to fix).
"""

from __future__ import annotations

import argparse
import contextlib
import fcntl
import importlib
import os
import re
import shutil
import sys
from pathlib import Path
from typing import Sequence

from kb.errors import KBError, SemmapError
from kb.store import WorldKB
from kb.terms import to_json
from semmap.cli_common import (add_goal_options, add_world_option, format_answer, json_text, open_world,
                               world_path)

__all__ = ["main", "build_parser"]

# The parts' command modules, each with register(subparsers).
PART_COMMANDS = ("cli_language", "cli_ontology", "cli_mapping", "cli_tag", "cli_places",
                 "cli_robot", "cli_web", "cli_ros",
                 "cli_fleet")  # after cli_ontology: it adds --store to sparql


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
        if not _looks_like_world(path):
            raise KBError(f"{path} is not a semmap world (no world.pl or journal.pl written by semmap): "
                          "--force replaces only a world; choose another folder")
    absolute = path.resolve()
    staging = absolute.with_name("." + absolute.name + ".init-tmp") if absolute.name else None
    if staging is None:
        raise KBError(f"cannot make a world at {path}: choose a folder below it")
    with _held(path):  # no one may hold the world while it is replaced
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
                _copy_example(args.example, staging / "examples")
            else:
                with WorldKB.open(staging, create=True) as kb:
                    _load_domain(kb, staging)
                    kb.save()
            _replace_folder(staging, absolute)
        except BaseException:
            shutil.rmtree(staging, ignore_errors=True)
            raise
    print(f"created world {path}" + (f" from the {args.example} example" if args.example else ""))
    if args.example:
        print(f"the example's files (tour, scene, map, tags{', RGB-D frames' if (path / 'examples' / 'frames').is_dir() else ''}) "
              f"are in {path / 'examples'}")
    return 0


def _copy_example(name: str, dest: Path) -> None:
    """Copy the bundled example's inputs (the package data) to ``dest``, for the README's commands."""
    from semmap.cli_mapping import EXAMPLES_DIR
    shutil.copytree(EXAMPLES_DIR / name, dest, ignore=shutil.ignore_patterns("__pycache__", "*.py"))


def _looks_like_world(path: Path) -> bool:
    """Whether ``path`` holds a world semmap wrote: a snapshot with semmap's header, or a
    journal whose first record is one of semmap's."""
    from kb.snapshot import parse_record
    snapshot, journal = path / "world.pl", path / "journal.pl"
    try:
        if snapshot.is_file():
            with open(snapshot, "rb") as f:
                return b"%  semmap world snapshot" in f.read(400)
        if journal.is_file():
            with open(journal, "rb") as f:
                first = f.readline().decode("utf-8", "replace")
            return parse_record(first) is not None
    except OSError:
        return False
    return False


@contextlib.contextmanager
def _held(path: Path):
    """Hold ``path``'s write lock (when it is a folder already): refuse while another
    process has the world open for writing."""
    if not path.is_dir():
        yield
        return
    try:
        lock = open(path / ".lock", "a+")
    except OSError as e:
        raise KBError(f"cannot replace {path}: {e.strerror or e}") from None
    try:
        try:
            fcntl.flock(lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            raise KBError(f"world {path} is open for writing in another process; close it there "
                          "before replacing it") from None
        yield
    finally:
        lock.close()


def _replace_folder(staging: Path, path: Path) -> None:
    """Make ``path`` the world built in ``staging``: the folder swapped in one rename when
    it can be; the current folder (``-w .``) and its parents are emptied and filled in place."""
    cwd = Path.cwd().resolve()
    if path == cwd or path in cwd.parents:
        for entry in path.iterdir():
            if entry.name == ".lock":
                continue  # held by this process until the world is in place
            shutil.rmtree(entry) if entry.is_dir() and not entry.is_symlink() else entry.unlink()
        for entry in sorted(staging.iterdir(), key=lambda e: e.name in ("world.pl", "journal.pl")):
            os.replace(entry, path / entry.name)
        staging.rmdir()
        return
    if path.exists():
        old = path.with_name("." + path.name + ".init-old")
        shutil.rmtree(old, ignore_errors=True)
        path.rename(old)
        staging.rename(path)
        shutil.rmtree(old, ignore_errors=True)
    else:
        path.parent.mkdir(parents=True, exist_ok=True)
        staging.rename(path)


def _load_domain(kb: WorldKB, world: Path) -> None:
    """Give a new world its copy of the taxonomy and the domain facts."""
    try:
        from ontology.bridge import sync_domain
        from ontology.taxonomy import load_world_taxonomy
    except ImportError:
        return
    sync_domain(kb, load_world_taxonomy(world))


def cmd_query(args: argparse.Namespace) -> int:
    """Print each answer as it comes (in bounded memory, however many there are)."""
    kb = open_world(args, readonly=True)
    try:
        answers = kb.iter_text(args.goal, limit=args.limit, safe=not args.unsafe, timeout=args.timeout)
        try:
            count = _print_answers(answers, args.json)
        finally:
            answers.close()
    finally:
        kb.close()
    return 0 if count else 1


def _print_answers(answers, as_json: bool) -> int:
    """Print the answers as the toplevel does (or as one JSON list); how many there were."""
    out = sys.stdout
    count = 0
    previous = None
    for values, shown in answers:
        if as_json:
            out.write(("[" if count == 0 else ",") + json_text({k: to_json(v) for k, v in values.items()}))
        else:
            if previous is not None:
                out.write(format_answer(previous) + " ;\n")
            previous = shown
        count += 1
    if as_json:
        out.write(("]" if count else "[]") + "\n")
    else:
        out.write(format_answer(previous) + ".\n" if previous is not None else "false.\n")
    return count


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
    print(f"plain Prolog: {swipl_command(world_path(args))}")
    return 0


def swipl_command(world: Path, options: Sequence[str] = ()) -> str:
    """The ``swipl`` command that loads the installed schema and the world's snapshot
    (``options`` go before the files, where swipl reads them)."""
    import shlex

    import kb as kb_package
    schema = Path(kb_package.__file__).resolve().parent / "world.pl"
    return shlex.join(["swipl", *options, str(schema), str((world / "world.pl").resolve())])


def cmd_prolog(args: argparse.Namespace) -> int:
    """Print the ``swipl`` command for the world (the snapshot; say so when changes are unsaved)."""
    from kb.store import JOURNAL, SNAPSHOT
    world = world_path(args)
    open_world(args, readonly=True).close()  # a missing or damaged world is the usual one-line error
    journal = world / JOURNAL
    if not (world / SNAPSHOT).is_file() or (journal.is_file() and journal.read_text(encoding="utf-8").strip()):
        print(f"semmap: note: {world} has changes not in {SNAPSHOT} yet: "
              f"run `semmap save -w {world}` first", file=sys.stderr)
    print(swipl_command(world, args.swipl_options))
    return 0


def cmd_repl(args: argparse.Namespace) -> int:
    from semmap.repl import run_repl
    from semmap.cli_fleet import repl_sync
    with open_world(args) as kb:
        stop_sync = repl_sync(args, kb)  # --store URL: the world syncs with the fleet meanwhile
        try:
            return run_repl(kb, history=args.history, safe=not args.unsafe, timeout=args.timeout)
        finally:
            stop_sync()


def build_parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="semmap", description="Semantic maps for mobile robots: build, keep and use them.")
    parser.add_argument("--version", action=_VersionAction, help="print the version and exit")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND", parser_class=_Parser)
    sub.required = True

    p = sub.add_parser("init", help="create a new world, empty or from an example")
    add_world_option(p)
    p.add_argument("--example", choices=["office", "home"], help="start from a bundled example, built")
    p.add_argument("--force", action="store_true",
                   help="replace an existing world (only a folder semmap wrote, and only while no "
                        "other process holds it)")
    p.set_defaults(func=cmd_init)

    p = sub.add_parser("query", help="run a Prolog goal and print each answer")
    add_world_option(p)
    p.add_argument("goal", help="a Prolog goal, e.g. 'position(phdRoom, P)'")
    p.add_argument("--json", action="store_true", help="print the answers as one JSON list")
    p.add_argument("--limit", type=int, default=None, metavar="N", help="at most N answers")
    add_goal_options(p)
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

    p = sub.add_parser("prolog", help="print the swipl command that loads the world in plain Prolog")
    add_world_option(p)
    p.add_argument("swipl_options", nargs="*", metavar="-- SWIPL_OPTION",
                   help="options for swipl, after `--` (e.g. -- -g 'position(phdRoom, P), print(P), nl' -t halt)")
    p.set_defaults(func=cmd_prolog)

    p = sub.add_parser("repl", help="interactive Prolog and plain-language session")
    add_world_option(p)
    p.add_argument("--history", default=None, metavar="FILE",
                   help="history file (default: ~/.semmap_history)")
    add_goal_options(p)
    from semmap.cli_fleet import add_store_options
    add_store_options(p, session=True)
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


class _VersionAction(argparse.Action):
    """``--version``: the installed distribution's version, looked up only when asked."""

    def __init__(self, option_strings: list[str], dest: str, help: str | None = None):
        super().__init__(option_strings, dest=argparse.SUPPRESS, default=argparse.SUPPRESS, nargs=0, help=help)

    def __call__(self, parser, namespace, values, option_string=None) -> None:  # type: ignore[override]
        from importlib.metadata import PackageNotFoundError, version
        try:
            text = version("semmap")
        except PackageNotFoundError:  # run from a checkout that was never installed
            text = "(not installed)"
        sys.stdout.write(f"semmap {text}\n")
        parser.exit(0)


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    bad = next((a for a in argv if _not_utf8(a)), None)
    if bad is not None:
        print(f"semmap: error: an argument is not valid UTF-8 text ({ascii(bad)[:80]}): "
              "semmap takes UTF-8 names, goals and paths", file=sys.stderr)
        return 2
    parser = build_parser()
    args = parser.parse_args(argv)
    if getattr(args, "limit", None) is not None and args.limit < 1:
        parser.error(f"--limit must be at least 1, got {args.limit}")
    try:
        if getattr(args, "interruptible", False):
            from kb.sandbox import ctrl_c_interrupts_goals
            with ctrl_c_interrupts_goals():
                return int(args.func(args) or 0)
        return int(args.func(args) or 0)
    except SemmapError as e:
        print(f"semmap: error: {_one_line(str(e))}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("semmap: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        return 0


def _not_utf8(arg: str) -> bool:
    """An argument the OS gave as bytes that are not UTF-8 (Python keeps them as lone
    surrogates, which no file, Prolog atom or terminal can take)."""
    try:
        arg.encode("utf-8")
    except UnicodeEncodeError:
        return True
    return False


def _one_line(text: str) -> str:
    return " ".join(text.split())


if __name__ == "__main__":
    sys.exit(main())
