"""What "it", "that" and "there" refer to in a question: the last thing talked about.

A robot session remembers the last world symbol a turn grounded (the thing a
question was about, the place a command went to) and, before a question is
answered, puts a phrase naming it in place of a pronoun said alone, or after a
preposition: "where is the printer?" then "how far is it?" asks how far the
printer is; "go to the kitchen" then "what is in there?" asks what is in the
kitchen.  "it", "that", "this" stand for the thing itself; "there" for a place:
the symbol when it is an area, else, where the element says a place something is
in (LOCATION, PLACE), the area the thing is in, and where it says where to go
or come from (GOAL, SOURCE), the thing itself.  With nothing mentioned yet the
question is left as it was, and its grounding asks what the pronoun means.
"here" is always where the robot is, never the last thing mentioned.
"""

from __future__ import annotations

from dataclasses import replace
from typing import Any, Iterable

from grammars.frames import Frame
from kb.grounding import ground_phrase
from kb.terms import Var, term

__all__ = ["Mentions", "THING_PRONOUNS", "PLACE_PRONOUNS"]

#: pronouns that stand for the last thing mentioned
THING_PRONOUNS = frozenset({"it", "that", "this"})
#: pronouns that stand for the last place mentioned
PLACE_PRONOUNS = frozenset({"there"})
#: the words a pronoun may follow in its element ("near it", "next to that", "in there")
_PREPOSITION_WORDS = frozenset(
    "in on at near inside into onto to from next close beside behind under above below by "
    "of front top outside opposite over up down around across through toward towards".split()
)
#: elements that say where something is (a place there stands for)
_WHERE_ELEMENTS = frozenset({"LOCATION", "PLACE", "GROUND"})


class Mentions:
    """The last world symbol a session's turns grounded, and questions resolved against it.

    Attributes:
        symbol: the last thing or place mentioned (a world symbol), or None.
    """

    def __init__(self, kb: Any):
        self.kb = kb
        self.symbol: str | None = None

    def note(self, turn: Any) -> None:
        """Remember what ``turn`` (a :class:`semmap.dialogue.Turn`) was about: the first symbol
        its last grounded frame names (a turn that grounded nothing changes nothing)."""
        for g in reversed(tuple(getattr(turn, "grounding", ()) or ())):
            named = [r.symbol for r in g.referents if r.symbol]
            if named:
                self.symbol = named[0]
                return

    def resolve(self, frames: Iterable[Frame]) -> list[Frame]:
        """``frames`` with each question's pronoun element naming the last thing mentioned.

        Frames that are not questions (commands, stated facts) are left as they are.
        """
        out = list(frames)
        if self.symbol is None:
            return out
        return [self._resolved(f) if f.question else f for f in out]

    def resolve_phrase(self, span: str, element: str = "SOUGHT_ENTITY") -> str:
        """``span`` ("it", "about it") naming the last thing mentioned, else ``span`` itself."""
        return span if self.symbol is None else self._span(element, span)

    def _resolved(self, frame: Frame) -> Frame:
        elements = tuple((name, self._span(name, span)) for name, span in frame.elements)
        return frame if elements == frame.elements else replace(frame, elements=elements)

    def _span(self, element: str, span: str) -> str:
        words = span.split()
        if not words or not all(w.lower() in _PREPOSITION_WORDS for w in words[:-1]):
            return span
        pronoun = words[-1].lower()
        if pronoun in THING_PRONOUNS:
            symbol = self.symbol
        elif pronoun in PLACE_PRONOUNS:
            symbol = self._place() if element in _WHERE_ELEMENTS else self.symbol
        else:
            return span
        if symbol is None:
            return span
        return " ".join([*words[:-1], self._phrase(symbol)])

    def _place(self) -> str | None:
        """The area last mentioned: the symbol itself, or the area it is in."""
        s = self.symbol
        if s is None or self.kb.ask(term("area", s)):
            return s
        a = self.kb.query_one(term("located_in", s, Var("A")))
        return a["A"] if a and isinstance(a["A"], str) else None

    def _phrase(self, symbol: str) -> str:
        """A phrase that names ``symbol`` alone: its longest such label ("the sofa"), else the symbol."""
        labels = sorted((str(getattr(a["L"], "value", a["L"])) for a in self.kb.query(term("label", symbol, Var("L")))),
                        key=len, reverse=True)
        for label in labels:
            if ground_phrase(self.kb, label).symbols == [symbol]:
                return f"the {label}"
        return symbol
