"""The pieces below both the parser and the fallback: the grammar contexts, and the
text as the grammars read it (clitics split from their words).
"""

from __future__ import annotations

import enum
import re

from grammars.frames import ParseError

__all__ = ["Context", "split_clitics"]

#: a clitic written against its word, as people type: "let's", "don't", "i'm", "where's"
_CLITIC = re.compile(r"(?<=[^\W_])(?:n't|'s|'m|'re|'ve|'d|'ll)(?![\w'])", re.IGNORECASE)
_PLURAL_POSSESSIVE = re.compile(r"(?<=[sS])'(?=\s)")
_APOSTROPHES = str.maketrans({"\u2019": "'", "\u2018": "'", "\u02bc": "'"})


def split_clitics(text: str) -> tuple[str, list[int] | None]:
    """``text`` with each clitic split from its word, and where each character came from.

    The grammars read clitics as words of their own ("let 's go", "do n't
    move", as the HuRIC transcripts write them); typed text joins them.  The
    second value maps every position of the split text (and its end) to a
    position of ``text``, so element spans are cut from what the user wrote;
    it is None when nothing was split.

    Examples:
        >>> split_clitics("let's go")
        ("let 's go", [0, 1, 2, 3, 3, 4, 5, 6, 7, 8])
        >>> split_clitics("go home")
        ('go home', None)
    """
    # the plural possessive "the kids' room": its apostrophe is no word (same length, same offsets)
    typed = _PLURAL_POSSESSIVE.sub(" ", text.translate(_APOSTROPHES))
    if "'" not in typed:
        return typed, None
    out: list[str] = []
    offsets: list[int] = []
    last = 0
    for m in _CLITIC.finditer(typed):
        out.append(typed[last:m.start()])
        offsets.extend(range(last, m.start()))
        out.append(" ")
        offsets.append(m.start())
        last = m.start()
    if not out:
        return typed, None
    out.append(typed[last:])
    offsets.extend(range(last, len(typed) + 1))
    return "".join(out), offsets


class Context(enum.Enum):
    """A grammar set, named by the robot state that loads it.

    With no context the sets are tried in this order: commands, then the
    (narrow) answers, then the (open) statements.
    """

    MOTION = "motion"  #: commands: motion, following, turning, finding, ... and manipulation
    CONFIRMATION = "confirmation"  #: answers: "yes", "no, it is in the lab"
    CATEGORIZATION = "categorization"  #: tagging: "this is the emergency door"
    QUESTION = "question"  #: questions about the map: "where is the printer?", "how many desks are there?"

    @classmethod
    def of(cls, value: "Context | str | None") -> "Context | None":
        """The context named ``value`` (case-insensitive), or None for None."""
        if value is None or isinstance(value, Context):
            return value
        try:
            return cls(str(value).strip().lower())
        except ValueError:
            names = ", ".join(c.value for c in cls)
            raise ParseError(f"unknown context {value!r}: use one of {names}") from None

