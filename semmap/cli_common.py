"""What every sub-command shares: the world option, opening a world, output."""

from __future__ import annotations

import argparse
import json
import math
import sys
from pathlib import Path
from typing import Any

from kb.errors import KBError
from kb.store import SNAPSHOT, JOURNAL, WorldKB

__all__ = ["add_world_option", "add_goal_options", "number_in", "open_world", "world_path", "print_json", "json_text",
           "finite_json", "warn", "format_answer", "seconds", "script_query",
           "SCRIPT_GOAL_SECONDS", "SCRIPT_ANSWER_CHARS"]


def add_world_option(parser: argparse.ArgumentParser) -> None:
    """Add ``-w/--world DIR`` (default ``./world``)."""
    parser.add_argument("-w", "--world", default="world", metavar="DIR",
                        help="the world folder (default: ./world)")


SCRIPT_GOAL_SECONDS = 10.0
"""How long a ``?-`` line of a script may run (``semmap run --timeout`` changes it): a shared
script is someone else's code."""
SCRIPT_ANSWER_CHARS = 100_000
"""At most this many characters of answers for a ``?-`` line of a script."""


def script_query(kb: Any, line: str, timeout: float | None = None) -> str:
    """The reply to a script's ``?-`` line: its answers (at most 20) as JSON, ``false.``, or
    ``error: ...``.  The goal runs in SWI-Prolog's sandbox with a time and answer limit."""
    from kb.errors import SemmapError
    from kb.terms import to_json
    goal = line.strip().removeprefix("?-").strip().rstrip(".")
    try:
        answers = kb.query_text(goal, limit=20, safe=True,
                                timeout=SCRIPT_GOAL_SECONDS if timeout is None else timeout,
                                max_answer_chars=SCRIPT_ANSWER_CHARS)
    except SemmapError as exc:
        return f"error: {exc}"
    return json_text([{k: to_json(v) for k, v in a.items()} for a in answers]) if answers else "false."


def seconds(text: str) -> float:
    """An argparse type: a time limit in seconds, a finite number > 0."""
    try:
        value = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"a number of seconds, got {text!r}") from None
    if not (0 < value < float("inf")):
        raise argparse.ArgumentTypeError(f"a number of seconds > 0, got {text!r}")
    return value


def add_goal_options(parser: argparse.ArgumentParser, *, unsafe: bool = True,
                     default_timeout: float | None = None) -> None:
    """Add ``--timeout S`` (and ``--unsafe``) for commands that run typed Prolog goals."""
    limit = f"default {default_timeout:g} s" if default_timeout else "default: none"
    parser.add_argument("--timeout", type=seconds, default=default_timeout, metavar="S",
                        help=f"stop a Prolog goal that runs longer than S seconds ({limit}); "
                             "Ctrl-C stops one too")
    if unsafe:
        parser.add_argument("--unsafe", action="store_true",
                            help="run goals in the full SWI-Prolog toplevel, not in SWI-Prolog's "
                                 "library(sandbox) (which refuses the shell, files, halt, other "
                                 "modules); changes of the world are journaled either way")
    parser.set_defaults(interruptible=True)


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


def finite_json(value: Any) -> Any:
    """``value`` with each infinite or NaN float as Prolog writes it (``1.0Inf``,
    ``-1.0Inf``, ``1.5NaN``): JSON has no such numbers."""
    if isinstance(value, float) and not math.isfinite(value):
        return "1.5NaN" if value != value else ("1.0Inf" if value > 0 else "-1.0Inf")
    if isinstance(value, list):
        return [finite_json(v) for v in value]
    if isinstance(value, dict):
        return {k: finite_json(v) for k, v in value.items()}
    return value


def json_text(value: Any) -> str:
    """Strict JSON text of ``value`` (never ``Infinity`` or ``NaN``)."""
    return json.dumps(finite_json(value), ensure_ascii=False, allow_nan=False)


def print_json(value: Any) -> None:
    sys.stdout.write(json_text(value) + "\n")


def warn(message: str) -> None:
    print(f"semmap: warning: {message}", file=sys.stderr)


def format_answer(shown: dict[str, str]) -> str:
    """An answer as the SWI-Prolog toplevel prints it (``P = pose(1.0, 2.0, 0.0)``)."""
    if not shown:
        return "true"
    return ",\n".join(f"{name} = {text}" for name, text in shown.items())


def number_in(kind: type, low: float, high: float, what: str):
    """An argparse ``type=`` that reads a ``kind`` (int or float) from ``low`` to ``high``.

    Examples:
        >>> number_in(int, 0, 65535, "a port is a number")("8000")
        8000
    """
    def convert(text: str):
        try:
            value = kind(text)
        except ValueError:
            raise argparse.ArgumentTypeError(f"{what} {low:g}..{high:g}, got {text!r}") from None
        if not low <= value <= high:
            raise argparse.ArgumentTypeError(f"{what} {low:g}..{high:g}, got {value:g}")
        return value
    return convert
