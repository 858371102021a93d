"""Repairs of spoken disfluencies the grammars do not read: a word or a few said twice.

"go to the the kitchen", "go to the go to the kitchen" (a restart): the first copy
of a repeated word sequence is dropped.  The parser tries the repaired text only
when no grammar set accepts the text as said (grammars/parser.py).
"""

from __future__ import annotations

import re

#: longest repeated sequence dropped, in words ("go to the | go to the kitchen" has 3)
MAX_REPEAT = 4
_TOKEN = re.compile(r"\S+")


def without_repeats(text: str) -> str:
    """``text`` with every immediately repeated sequence of up to MAX_REPEAT words said once.

    Examples:
        >>> without_repeats("go to the the kitchen")
        'go to the kitchen'
        >>> without_repeats("go to the go to the kitchen")
        'go to the kitchen'
        >>> without_repeats("go to the kitchen")
        'go to the kitchen'
    """
    words = _TOKEN.findall(text)
    changed = True
    while changed:
        changed = False
        low = [w.lower() for w in words]
        for n in range(MAX_REPEAT, 0, -1):
            i = next((i for i in range(len(words) - 2 * n + 1) if low[i:i + n] == low[i + n:i + 2 * n]), None)
            if i is not None:
                del words[i:i + n]
                changed = True
                break
    return " ".join(words)
