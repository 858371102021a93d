"""What every sub-command shares: the world option, opening a world, output."""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path
from typing import Any

from kb.errors import KBError
from kb.store import SNAPSHOT, JOURNAL, WorldKB

__all__ = ["add_world_option", "open_world", "world_path", "print_json", "warn", "format_answer"]


def add_world_option(parser: argparse.ArgumentParser) -> None:
    """Add ``-w/--world DIR`` (default ``./world``)."""
    parser.add_argument("-w", "--world", default="world", metavar="DIR",
                        help="the world folder (default: ./world)")


def world_path(args: argparse.Namespace) -> Path:
    return Path(args.world)


def open_world(args: argparse.Namespace, *, readonly: bool = False) -> WorldKB:
    """Open the world named by ``args.world``; a missing one is a one-line error."""
    path = world_path(args)
    if not path.is_dir():
        raise KBError(f"no world at {path}: create one with `semmap init -w {path}` "
                      "(or pass -w DIR)")
    if not (path / SNAPSHOT).exists() and not (path / JOURNAL).exists():
        raise KBError(f"{path} is not a world (no {SNAPSHOT} or {JOURNAL}): "
                      f"create one with `semmap init -w {path}`")
    kb = WorldKB.open(path, readonly=readonly)
    if kb.journal_report.warning:
        warn(kb.journal_report.warning)
    return kb


def print_json(value: Any) -> None:
    json.dump(value, sys.stdout, ensure_ascii=False)
    sys.stdout.write("\n")


def warn(message: str) -> None:
    print(f"semmap: warning: {message}", file=sys.stderr)


def format_answer(shown: dict[str, str]) -> str:
    """An answer as the SWI-Prolog toplevel prints it (``P = pose(1.0, 2.0, 0.0)``)."""
    if not shown:
        return "true"
    return ",\n".join(f"{name} = {text}" for name, text in shown.items())
