"""Prolog's error messages worded as ``swipl`` words them, without semmap's own names.

A goal a user types runs inside semmap's bridge predicates (module ``kbapi``) and in a
per-world module (``world_1``, ``world_2``, ...), so Prolog's message for an unknown
predicate reads ``kbapi:kb_solve/4: Unknown procedure: world_1:nosuch/1``.  At the
``swipl`` toplevel the same goal says ``Unknown procedure: nosuch/1``: the user never
wrote ``kbapi`` or ``world_1``, so they are taken out.  Pure text, no Prolog engine.

>>> swipl_wording("kbapi:kb_solve/4: Unknown procedure: world_1:nosuch/1")
'Unknown procedure: nosuch/1'
>>> swipl_wording("'<meta-call>'/1: Unknown procedure: foo:bar/0")
'Unknown procedure: foo:bar/0'
>>> swipl_wording("atom_length/2: Arguments are not sufficiently instantiated")
'atom_length/2: Arguments are not sufficiently instantiated'

library(sandbox), checking a goal before it runs, words an unknown predicate as
``procedure `world_1:nosuch(A)' does not exist``; the toplevel says it as above:

>>> swipl_wording("refused: procedure `world_3:nosuch(A,B)' does not exist; goal: nosuch(X, Y)")
'refused: Unknown procedure: nosuch/2; goal: nosuch(X, Y)'
"""

from __future__ import annotations

import re

__all__ = ["swipl_wording"]

# "kbapi:kb_solve/4: " or "'<meta-call>'/1: " at the start: the context of the error is
# one of semmap's bridge predicates or the meta-call wrapping the user's conjunction.
_OUR_CONTEXT = re.compile(r"^(?:kbapi:[a-z_][A-Za-z0-9_]*/\d+|'<meta-call>'/\d+):\s+")
# "world_1:" before a name: the per-world module semmap made (kb.store.WorldKB.open).
_WORLD_MODULE = re.compile(r"(?<![A-Za-z0-9_:])(?:world_\d+|kbapi):(?=[a-z'])")


# library(sandbox)'s "procedure `M:head(A,B)' does not exist" (a head with its variables)
_SANDBOX_UNKNOWN = re.compile(r"procedure `([^`']+?)(?:\(([^`']*)\))?' does not exist")


def _unknown_procedure(match: re.Match) -> str:
    args = match.group(2)
    arity = 0 if args is None else len(_top_level_commas(args)) + 1
    return f"Unknown procedure: {match.group(1)}/{arity}"


def _top_level_commas(text: str) -> list[int]:
    depth, found = 0, []
    for i, ch in enumerate(text):
        depth += ch in "([{"
        depth -= ch in ")]}"
        if ch == "," and depth == 0:
            found.append(i)
    return found


def swipl_wording(message: str) -> str:
    """``message`` (Prolog's text for an error) with semmap's own module names removed.

    Args:
        message: the text Prolog printed for the error (one line).

    Returns:
        The text ``swipl`` prints for the same goal at its toplevel.
    """
    text = _WORLD_MODULE.sub("", _OUR_CONTEXT.sub("", message.strip(), count=1))
    return _SANDBOX_UNKNOWN.sub(_unknown_procedure, text)
