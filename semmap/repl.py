"""The interactive session: Prolog goals as at the SWI-Prolog toplevel, and
plain-language commands for the robot.

- ``?- goal.`` runs a goal; answers come one at a time: type ``;`` (then
  Enter) for the next, Enter to stop.  A goal may span lines until its ``.``.
- any other line is plain language: in a built world the simulated robot
  carries it out (:class:`semmap.robot.RobotSession`, as ``semmap run``),
  otherwise :class:`semmap.dialogue.Dialogue` grounds it and reports.  Either
  starts at the first such line (a session of goals only loads neither the
  grammars nor the map), except a robot that records its poses on starting.
- Tab completes predicate names and the atoms of the world; the history is
  kept across sessions (``~/.semmap_history`` unless told otherwise).
- ``halt.``, ``:quit`` or end of input leaves.
- goals run in SWI-Prolog's ``library(sandbox)`` (``semmap repl --unsafe`` for the full
  toplevel); ``assertz/1`` and ``retract/1`` of world facts are journaled at once;
  Ctrl-C stops a running goal, ``--timeout S`` stops one after S seconds.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path
from typing import Callable, TextIO

from kb.errors import SemmapError
from kb.store import WorldKB
from kb.terms import Var, term

__all__ = ["Repl", "run_repl"]

PROMPT, CONTINUE = "semmap> ", "|    "  # goals are typed after "?-", as in DESIGN.md
MORE = (";", "n", "r")  # after an answer: the next one, as at swipl's toplevel
HELP = """\
?- goal.        run a Prolog goal (';' + Enter for the next answer, Enter to stop)
plain text      a command for the robot ("go to the phd room", "where is the printer?")
:help           this text
:quit, halt.    leave (the world's journal already holds every change)"""


def _has_robot(kb: WorldKB) -> bool:
    return (Path(kb.path) / "map.yaml").is_file() and not kb.readonly


def _robot_records_at_start(kb: WorldKB) -> bool:
    """Whether the robot would write ``home_pose/1`` or ``robot_pose/1`` on starting (a world
    no session has run in yet has neither): then it starts with the REPL, so that goals
    see them from the first line on."""
    return _has_robot(kb) and not (kb.ask(term("home_pose", Var("_"))) and kb.ask(term("robot_pose", Var("_"))))


def _plain_handler(kb: WorldKB) -> Callable[[str], str]:
    """The robot in a built world (as `semmap run`), else the dialogue that reports."""
    if _has_robot(kb):
        from semmap.robot import RobotSession

        session = RobotSession(kb)
        return lambda line: session.handle(line).reply
    from semmap.dialogue import Dialogue

    dialogue = Dialogue(kb)
    return lambda line: dialogue.handle(line).reply


class Repl:
    """A toplevel over one world; ``feed`` lines, read what it prints."""

    def __init__(self, kb: WorldKB, out: TextIO | None = None, ask_more: Callable[[], str] | None = None,
                 plain: Callable[[str], str] | None = None, *, safe: bool = True,
                 timeout: float | None = None):
        self.kb = kb
        self.safe = safe  # goals checked by SWI-Prolog's library(sandbox) (kb/sandbox.py)
        self.timeout = timeout
        self.out = out if out is not None else sys.stdout  # as it is now, not at import
        self.ask_more = ask_more
        if plain is None and _robot_records_at_start(kb):
            plain = _plain_handler(kb)
        self.plain = plain  # None until the first plain-language line needs it
        self.pending = ""
        # From a pipe every answer is printed at once; the ';' lines a script types after the
        # goal (as at swipl's toplevel) asked for those answers and are not plain language.
        self.printed_all = False

    @property
    def prompt(self) -> str:
        return CONTINUE if self.pending else PROMPT

    def feed(self, line: str) -> bool:
        """Handle one input line; False when the session should end."""
        text = line.strip()
        if self.printed_all and not self.pending and text in MORE:
            return True
        self.printed_all = False
        if self.pending:
            self.pending += " " + text
            if not text.endswith("."):
                return True
            goal, self.pending = self.pending, ""
            return self._goal(goal)
        if not text:
            return True
        if text in (":quit", ":q", "halt.", "?- halt.", ":exit"):
            return False
        if text in (":help", "help.", "?- help."):
            print(HELP, file=self.out)
            return True
        if text.startswith("?-"):
            goal = text[2:].strip()
            if not goal.endswith("."):
                self.pending = goal
                return True
            return self._goal(goal)
        try:
            if self.plain is None:
                self.plain = _plain_handler(self.kb)
            print(self.plain(text), file=self.out)
        except SemmapError as e:
            print(f"error: {e}", file=self.out)
        return True

    def _goal(self, goal: str) -> bool:
        if goal.rstrip(".").strip() == "halt":
            return False
        from semmap.cli_common import format_answer
        answers = self.kb.iter_text(goal, safe=self.safe, timeout=self.timeout)
        try:
            current = next(answers, None)
            if current is None:
                print("false.", file=self.out)
                return True
            while True:
                following = next(answers, None)
                text = format_answer(current[1])
                if following is None:
                    print(text + ".", file=self.out)
                    break
                if self.ask_more is None:
                    print(text + " ;", file=self.out)
                else:
                    reply = self.ask_more_after(text)
                    if reply.strip() not in MORE:
                        print(".", file=self.out)
                        break
                current = following
        except SemmapError as e:
            print(f"error: {e}", file=self.out)
        except KeyboardInterrupt:  # Ctrl-C stopped the goal, as in swipl
            print("% Execution Aborted", file=self.out)
        finally:
            answers.close()
        self.printed_all = self.ask_more is None
        return True

    def ask_more_after(self, text: str) -> str:
        self.out.write(text + " ")
        self.out.flush()
        try:
            return self.ask_more()  # type: ignore[misc]
        except EOFError:
            return ""


def _setup_readline(kb: WorldKB, history: Path) -> None:
    try:
        import readline
    except ImportError:  # not on every platform
        return
    history.parent.mkdir(parents=True, exist_ok=True)
    try:
        readline.read_history_file(history)
    except (FileNotFoundError, OSError):
        pass
    readline.set_history_length(2000)
    import atexit

    atexit.register(lambda: _save_history(readline, history))
    matches: list[str] = []

    def complete(text: str, state: int) -> str | None:
        nonlocal matches
        if state == 0:
            try:
                matches = kb.completions(text)
            except SemmapError:
                matches = []
        return matches[state] if state < len(matches) else None

    readline.set_completer_delims(" \t\n()[],;'\"=+-*/\\<>.?|")
    readline.set_completer(complete)
    readline.parse_and_bind("tab: complete")


def _save_history(readline: object, history: Path) -> None:
    try:
        readline.write_history_file(history)  # type: ignore[attr-defined]
    except OSError:
        pass


def run_repl(kb: WorldKB, history: str | None = None, stdin: TextIO | None = None, *,
             safe: bool = True, timeout: float | None = None) -> int:
    """Run the session until ``halt.`` or end of input (default: ``sys.stdin`` as it is at the
    call); exit status 0.  Goals run in SWI-Prolog's sandbox unless ``safe`` is false, each
    stopped after ``timeout`` seconds when given."""
    stdin = stdin if stdin is not None else sys.stdin
    interactive = stdin.isatty()
    if interactive:
        path = Path(history or os.environ.get("SEMMAP_HISTORY") or Path.home() / ".semmap_history")
        _setup_readline(kb, path)
        print(f"semmap world {kb.path} -- ':help' for help, 'halt.' to leave")
    repl = Repl(kb, ask_more=(lambda: input()) if interactive else None, safe=safe, timeout=timeout)
    while True:
        try:
            line = input(repl.prompt) if interactive else stdin.readline()
        except EOFError:
            break
        except KeyboardInterrupt:
            print()
            repl.pending = ""
            continue
        if not interactive and line == "":
            break
        if not repl.feed(line):
            break
    if interactive:
        print()
    return 0
