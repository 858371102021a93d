"""The one exception root of semmap, and the KB's own error.

Every part raises a subclass of :class:`SemmapError` for bad input, with a
message a user can act on; the CLI prints it on one line and exits with
status 2.  This module is pure Python (no Prolog engine), so every part may
import it.
"""

from __future__ import annotations

from kb.messages import swipl_wording

__all__ = ["SemmapError", "KBError", "SandboxError", "GoalTimeout", "AnswerTooLarge"]


class SemmapError(Exception):
    """Root of every error semmap reports to a user."""


class KBError(SemmapError):
    """A world knowledge base operation failed.

    Attributes:
        goal: the goal (as Prolog text) that failed, when there is one.
        prolog_message: Prolog's own message for the error, when there is one.
    """

    def __init__(self, message: str, goal: str | None = None, prolog_message: str | None = None):
        self.goal = goal
        self.prolog_message = prolog_message = swipl_wording(prolog_message) if prolog_message else prolog_message
        parts = [message]
        if goal:
            parts.append(f"goal: {goal}")
        if prolog_message:
            parts.append(f"prolog: {prolog_message}")
        super().__init__(swipl_wording("; ".join(parts)))


class SandboxError(KBError):
    """A typed goal was refused before it ran: SWI-Prolog's library(sandbox) found
    an unsafe predicate in it, or it would change the world past the journal."""


class GoalTimeout(KBError):
    """A typed goal (with building its answers) ran past its time limit."""


class AnswerTooLarge(KBError):
    """The answers of a typed goal would be longer than the text allowed."""
