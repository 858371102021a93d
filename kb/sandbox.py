"""Typed goals under control: the sandbox, a time limit, and Ctrl-C.

A goal a user types (``semmap query``, the REPL, ``?-`` lines of scripts, the
web view's Prolog box) runs through :meth:`kb.store.WorldKB.solve_text` or
:meth:`~kb.store.WorldKB.iter_text`.  With ``safe=True`` it is first checked
by SWI-Prolog's own ``library(sandbox)`` (kb/sandbox.pl; the check SWISH and
Pengines use): a goal that could reach the shell, the file system, ``halt``
or another module is refused with :class:`~kb.errors.SandboxError` before
anything runs.  Changes of the world inside a goal (``assertz/1``,
``retract/1``, ...) are redirected by kb/kbapi.pl to the journal, or refused
in a world open read-only; none stays in memory only.

A time limit stops a goal the same way Ctrl-C does: a watchdog thread sends
``thread_signal/2`` to the Prolog thread running it, which throws there at its
next call; a :class:`GoalGuard` counts only the time Prolog runs for the goal
(running it and reading its answers), not the time its caller holds an answer
(the REPL waiting for ``;``).  A signal that arrives after its goal ended is
ignored (each goal has its own token).

Examples:
    >>> import tempfile
    >>> from kb.errors import SandboxError, GoalTimeout
    >>> from kb.store import WorldKB
    >>> kb = WorldKB.open(tempfile.mkdtemp(), create=True)
    >>> try:
    ...     kb.solve_text("shell('ls')", safe=True)
    ... except SandboxError as e:
    ...     print(str(e).split(" may not")[0].removeprefix("refused: "))
    shell/2
    >>> try:
    ...     kb.solve_text("repeat, fail", timeout=0.2)
    ... except GoalTimeout:
    ...     print("stopped")
    stopped
    >>> kb.close()
"""

from __future__ import annotations

import contextlib
import itertools
import os
import signal
import threading
import time
from typing import Iterator

from kb.engine import ENGINE

__all__ = ["GoalGuard", "interrupt_goals", "ctrl_c_interrupts_goals"]

_tokens = itertools.count(1)


class GoalGuard:
    """The time budget and the interrupt handle of one typed goal.

    The engine calls :meth:`resume` before Prolog runs for the goal and
    :meth:`pause` after; while it runs, the watchdog may stop it.
    """

    def __init__(self, timeout: float | None):
        self.token = next(_tokens)
        self.timeout = timeout
        self.used = 0.0
        self.fired: str | None = None  # "time" or "interrupt" once a signal was sent
        self._thread: int | None = None
        self._since: float | None = None

    @property
    def expired(self) -> bool:
        return self.timeout is not None and (self.fired == "time" or self.used > self.timeout)

    def deadline(self) -> float | None:
        """The monotonic time at which the running goal runs out (None: no limit)."""
        if self.timeout is None or self._since is None:
            return None
        return self._since + max(0.0, self.timeout - self.used)

    def resume(self, thread_id: int) -> None:
        self._thread = thread_id
        self._since = time.monotonic()
        _WATCHDOG.add(self)

    def pause(self) -> None:
        _WATCHDOG.remove(self)
        if self._since is not None:
            self.used += time.monotonic() - self._since
        self._since = None

    def stop(self, reason: str) -> None:
        """Ask the goal's Prolog thread to throw (``time`` or ``interrupt``)."""
        if self._thread is None or self.fired is not None:
            return
        self.fired = reason
        error = f"kb_time_limit({self.timeout:g})" if reason == "time" else "kb_interrupted"
        ENGINE.signal_thread(self._thread, f"kbapi:kb_interrupt({self.token}, {error})")


class _Watchdog:
    """One daemon thread for the process: stops running goals past their deadline."""

    def __init__(self) -> None:
        self._running: set[GoalGuard] = set()
        self._cond = threading.Condition()
        self._thread: threading.Thread | None = None

    def add(self, guard: GoalGuard) -> None:
        with self._cond:
            self._running.add(guard)
            if guard.timeout is not None:
                if self._thread is None:
                    self._thread = threading.Thread(target=self._run, name="kb-watchdog", daemon=True)
                    self._thread.start()
                self._cond.notify()

    def remove(self, guard: GoalGuard) -> None:
        with self._cond:
            self._running.discard(guard)

    def running(self) -> list[GoalGuard]:
        with self._cond:
            return list(self._running)

    def _run(self) -> None:
        while True:
            with self._cond:
                now = time.monotonic()
                due = [g for g in self._running if (g.deadline() or float("inf")) <= now]
                for g in due:
                    self._running.discard(g)
                if not due:
                    deadlines = [d for d in (g.deadline() for g in self._running) if d is not None]
                    self._cond.wait(timeout=(min(deadlines) - now) if deadlines else None)
                    continue
            for g in due:  # outside the lock: the goal's thread may be pausing
                g.stop("time")


_WATCHDOG = _Watchdog()


def interrupt_goals() -> int:
    """Stop every typed goal running now (as Ctrl-C does); how many were told."""
    guards = _WATCHDOG.running()
    for g in guards:
        g.stop("interrupt")
    return len(guards)


@contextlib.contextmanager
def ctrl_c_interrupts_goals() -> Iterator[None]:
    """Within the block, Ctrl-C (SIGINT) stops a running typed goal, as in swipl.

    Python sees SIGINT only between bytecodes, never while Prolog runs; so the
    signal's byte is also written to a pipe (``signal.set_wakeup_fd``) that a
    thread reads, which stops the goal; Python then raises KeyboardInterrupt
    as usual.  Only in the main thread; elsewhere the block does nothing.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    r, w = os.pipe()
    os.set_blocking(w, False)
    try:
        old = signal.set_wakeup_fd(w)
    except ValueError:
        os.close(r)
        os.close(w)
        yield
        return

    def listen() -> None:
        while True:
            try:
                data = os.read(r, 64)
            except OSError:
                return
            if not data:
                return
            if signal.SIGINT in data:
                interrupt_goals()

    listener = threading.Thread(target=listen, name="kb-ctrl-c", daemon=True)
    listener.start()
    try:
        yield
    finally:
        signal.set_wakeup_fd(old)
        os.close(w)  # the listener reads end of file and ends
        listener.join(timeout=1)
        os.close(r)
