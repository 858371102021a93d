"""The question fallback: a question no grammar accepts, read from cues in its words.

The grammars take the phrasings someone wrote rules for; a stranger's wording ("kettle
location please?", "chairs, how many in total?", "the sofa - its colour?") falls
through them.  When a text no grammar set accepts *reads as a question* -- a wh-word, "how many / much / far / big", a leading auxiliary ("is", "are",
"does", "can", ...) or a final "?" -- :func:`guess` builds the question frame from:

* the **entity**: the longest phrase of the text that names something of the world (a
  label, an everyday synonym, a class: :func:`kb.grounding.ground_phrase`); a room after
  "in" / "inside" / "within" is the *place* of the question;
* the first **cue** that matches, in this order: "how many / number of / count" ->
  QUANTITY of the class named; "how far / distance" -> DISTANCE to the thing named;
  "colour" -> COLOR; "made of / material" -> SUBSTANCE; "how big / size / dimensions" ->
  DIMENSION; "connect / next to / adjacent / lead" with a room -> ADJACENCY; "way / route /
  get to / reach" -> the way (MOTION); "is there / any / got" -> EXISTENCE; a state
  ("open", "closed", a final "on" / "off"), a colour or a material word with a thing ->
  the yes/no question; "where / location / find / whereabouts" -> LOCATING; a room after
  "in" with "what / which / anything" -> BEING_LOCATED; what is left: a bare thing name
  ("remote??") -> LOCATING.

No cue or no entity: no guess (the robot keeps its "I did not understand").  The frame is
answered by :func:`semmap.questions.answer` as usual; the dialogue says what it understood
first (:attr:`Guess.said`: "If you are asking where the kettle is: ...").  A text any
grammar set accepts as a command never reaches it; a request to the robot ("can you ...",
"please ...") and a bare name are tried only after the command fallback's proposal
(:attr:`Guess.first` False); statements do not read as questions; it never changes the
world.  The dialogue also reads a parsed question again from its cues when the world does
not know the name the grammar cut ("the armchairs, roughly").

Examples:
    >>> reads_as_question("kettle location please?"), reads_as_question("the kettle is here")
    (True, False)
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from grammars.frames import Frame, FrameName, fact_frame
from grammars.vocabulary import COLOURS, MATERIALS, ROOM_WORDS, STATES
from grammars.words import split_clitics
from kb.errors import SemmapError
from kb.grounding import class_phrase, ground_phrase, normalise_phrase, singular
from kb.terms import Var, term

__all__ = ["Guess", "guess", "reads_as_question", "understood"]

_WORDS = re.compile(r"[^\W_]+(?:[-'][^\W_]+)*")
#: words that open a question
_WH = frozenset("what which where how who whose whats wheres hows whereabouts".split())
_AUXILIARIES = frozenset("is are was were does do did can could would will have has may shall isnt arent".split())
#: a text longer than this (in words) is no question to guess (and would cost many look-ups)
_MOST_WORDS = 30
#: the longest phrase looked at as a name, in words
_LONGEST = 4
#: words a name neither starts nor ends with (they belong to the question, not to the name)
_NOT_NAME = frozenset("""
    what which where how who whose whats wheres is are was were does do did can could would will have has
    may shall there here it its it's they them their you your i me my we us our please pls tell show know
    many much far big large tall wide high long number count total colour color colours colors coloured
    colored shade made material materials size sizes dimension dimensions measurements location position
    whereabouts find found way route path directions reach get go connect connects connected connecting
    adjacent adjoining next lead leads neighbour neighbours neighbouring neighbor neighbors neighboring
    got any anything something everything some exist exists open opened closed shut on off locked unlocked
    broken working empty full in inside within at of to from for by and or the a an this that these those
    now currently right still exactly overall all at yes no so just then thing things one ones
    s 's do dont don't doesn't up with over near behind under beside between through along across via past onto
    towards toward about around into out
    """.split()) | COLOURS | frozenset(MATERIALS) | frozenset(STATES)
_PLACE_PREPOSITIONS = frozenset({"in", "inside", "within", "into"})
_ARTICLES = frozenset({"the", "a", "an", "this", "that", "your", "my", "our"})
#: trailing words after "on" / "off" that still leave it the state ("is the tv on right now?")
_AFTER_STATE = frozenset({"now", "right", "currently", "still", "at", "the", "moment", "or", "not", "yes", "no"})
_YES_NO = re.compile(r"^(Yes|No), (.+)$", re.DOTALL)
_COUNTING = ("how many", "number of", "number", "count", "counts", "quantity", "tally")
#: "what does the kitchen hold": what is in a room named without "in"
_CONTENTS = ("contents", "contain", "contains", "hold", "holds", "inside")
#: asking whether something is there ("got one?", "do we have one?"); "where" asks where instead
_EXISTS = ("is there", "are there", "any", "got", "exist", "exists", "have", "has")
#: what follows the "do" of a question ("do you ...", "do the desks ..."), not of an emphatic request
_SUBJECTS = frozenset("you u ya i we they he she it the a an any some these those this that my your our".split())
_ANY_THING = frozenset({"anything", "something", "everything", "things", "objects", "stuff", "items"})


@dataclass(frozen=True)
class Guess:
    """A question frame read from cues, and what the robot understood, said back.

    Attributes:
        frame: the question frame (``question=True``), answered as a parsed one.
        said: the question as understood, as a clause ("where the kettle is").
    """

    frame: Frame
    said: str
    #: True when a question cue (not a bare name) gave the frame and the text is no request to
    #: the robot ("can you ..."): the guess is tried before the command fallback's proposal
    first: bool = False


@dataclass(frozen=True)
class _Name:
    """A phrase of the text that names something of the world: words ``start:end``."""

    start: int
    end: int
    phrase: str
    area: bool
    #: how many symbols the phrase names (1: one thing; more: a class or an ambiguous label)
    count: int

    @property
    def plural(self) -> bool:
        return singular(self.phrase) != self.phrase


def _tokens(text: str) -> list[str]:
    split, _ = split_clitics(text)
    return [w.lower() for w in _WORDS.findall(split)]


def reads_as_question(text: str) -> bool:
    """True when ``text`` reads as a question: a final "?", a leading auxiliary, a wh-word,
    or "how many / much / far / big"."""
    if text.rstrip().endswith("?"):
        return True
    words = _tokens(text)
    return bool(words) and (words[0] in _AUXILIARIES or any(w in _WH for w in words))


def _has(words: list[str], *phrases: str) -> bool:
    """True when one of ``phrases`` (one or more words each) is said in ``words``."""
    padded = f" {' '.join(words)} "
    return any(f" {p} " in padded for p in phrases)


def _vocabulary(kb: Any) -> set[str]:
    """The words of the world's labels and of the domain's class names (singular)."""
    words: set[str] = set()
    try:
        for a in kb.query(term("label", Var("_S"), Var("L"))):
            words.update(_WORDS.findall(str(getattr(a["L"], "value", a["L"])).lower()))
        for a in kb.query(term("subclass_of", Var("C"), Var("_P"))):
            words.update(class_phrase(str(a["C"])).split())
    except SemmapError:
        return set()
    return {singular(w) for w in words}


def _symbols(kb: Any, phrase: str) -> list[str]:
    try:
        return ground_phrase(kb, phrase).symbols
    except SemmapError:
        return []


def _names(kb: Any, words: list[str]) -> list[_Name]:
    """The phrases of ``words`` that name something of the world, longest first, not overlapping.

    A phrase of several words is looked up only when its last word (its head) is a word of
    the world or names something alone (an everyday synonym: "the kitchen telly"), which
    keeps the look-ups few."""
    vocabulary = _vocabulary(kb)
    alone = {i: _symbols(kb, w) for i, w in enumerate(words) if w not in _NOT_NAME}
    heads = {i for i, w in enumerate(words) if singular(w) in vocabulary or alone.get(i)}
    found: list[_Name] = []
    taken: set[int] = set()
    for size in range(min(_LONGEST, len(words)), 0, -1):
        for i in range(len(words) - size + 1):
            span = words[i:i + size]
            if span[0] in _NOT_NAME or i + size - 1 not in heads or taken & set(range(i, i + size)):
                continue
            phrase = " ".join(span)
            symbols = alone[i] if size == 1 else _symbols(kb, phrase)
            if symbols:
                area = span[-1] in ROOM_WORDS or all(kb.ask(term("area", s)) for s in symbols)
                found.append(_Name(i, i + size, phrase, area, len(symbols)))
                taken |= set(range(i, i + size))
    return sorted(found, key=lambda n: n.start)


def _after(words: list[str], names: list[_Name], prepositions: frozenset[str]) -> _Name | None:
    """The first name said after one of ``prepositions`` ("in the kitchen", "from the lab")."""
    for n in names:
        before = [w for w in words[max(0, n.start - 2):n.start] if w not in _ARTICLES]
        if before and before[-1] in prepositions:
            return n
    return None


def _place_of(words: list[str], names: list[_Name]) -> _Name | None:
    """The room the question is about ("... in the kitchen"): an area said after "in"."""
    return _after(words, [n for n in names if n.area], _PLACE_PREPOSITIONS)


def _route_of(words: list[str], names: list[_Name]) -> tuple[_Name | None, _Name | None]:
    """The goal and the source of a distance ("from the lab to the bathroom", "lab to bathroom")."""
    goal = _after(words, names, frozenset({"to", "till", "until"}))
    source = _after(words, [n for n in names if n is not goal], frozenset({"from"}))
    if goal is not None and source is None:
        source = next((n for n in names if n.end <= goal.start), None)
    if goal is None:
        goal = next((n for n in names if n is not source), None)
    return goal, source


def _state_word(words: list[str], thing: _Name) -> str | None:
    """A state, colour or material the question offers for ``thing`` ("open", "red", "wooden");
    "on" / "off" only at the end (else "on" is where: "the cup on the table")."""
    for i, w in enumerate(words):
        if thing.start <= i < thing.end:
            continue
        if w in ("on", "off"):
            if all(x in _AFTER_STATE for x in words[i + 1:]):
                return w
            continue
        if w in STATES or w in COLOURS or w in MATERIALS:
            return w
    return None


def _the(phrase: str) -> str:
    return f"the {normalise_phrase(phrase)}"


def _be(name: _Name) -> str:
    return "are" if name.plural else "is"


def _q(name: FrameName, pairs: list[tuple[str, str]], lu: str, text: str) -> Frame:
    return Frame(name, tuple((n, s) for n, s in pairs if s), lu, text, question=True)


def guess(kb: Any, text: str) -> Guess | None:
    """The question ``text`` asks, read from its cues and the world's names, or None (see the module doc)."""
    if not reads_as_question(text):
        return None
    words = _tokens(text)
    if len(words) > _MOST_WORDS:
        return None
    names = _names(kb, words)
    if not names:
        return None
    place = _place_of(words, names)
    if place is None and any(not n.area for n in names):
        place = next((n for n in names if n.area and n.count == 1), None)  # "kitchen: any kettle?"
    things = [n for n in names if n is not place]
    counting = _has(words, *_COUNTING)
    # the name asked about: the longest; counting, a class (plural) before one thing, else the most specific
    thing = max(things, key=lambda n: (n.end - n.start, n.plural if counting else -n.count)) if things else None
    said = _by_cue(words, text, thing, place, _route_of(words, names))
    if said is None or said.frame.lexical_unit == "bare":
        return said
    return Guess(said.frame, said.said, first=not _is_request(words))


def _is_request(words: list[str]) -> bool:
    """True for a text addressed to the robot as a request ("can you ...", "please ...", "let's ...",
    the emphatic "do reach the lab")."""
    return words[:1] in (["please"], ["let"], ["lets"]) or len(words) > 1 and (
        words[0] in ("can", "could", "would", "will") and words[1] in ("you", "u", "ya")
        or words[0] == "do" and words[1] not in _SUBJECTS)


def _by_cue(words: list[str], text: str, thing: _Name | None, place: _Name | None,
            route: tuple[_Name | None, _Name | None]) -> Guess | None:
    """The first cue of the module doc's order that matches (``thing``: the name asked about)."""
    where = f" in {_the(place.phrase)}" if place else ""
    place_text = place.phrase if place else ""
    if _has(words, *_COUNTING):
        what = thing.phrase if thing else next((w for w in words if w in _ANY_THING), "")
        if what:
            return Guess(_q(FrameName.QUANTITY, [("INDIVIDUALS", what), ("LOCATION", place_text)], "how many", text),
                         f"how many {normalise_phrase(what)} there are{where}")
        return None
    target = thing or place
    if target is None:
        return None
    if _has(words, "how far", "distance", "far"):
        goal, source = route
        goal = goal or target
        src = source.phrase if source and source is not goal else ""
        return Guess(_q(FrameName.DISTANCE, [("GOAL", goal.phrase), ("SOURCE", src and f"from {src}")], "how far", text),
                     f"how far {_the(goal.phrase)} {_be(goal)}" + (f" from {_the(src)}" if src else ""))
    if _has(words, "colour", "color", "colours", "colors", "coloured", "colored", "shade"):
        return Guess(_q(FrameName.COLOR, [("COLOR", "what colour"), ("ENTITY", target.phrase)], "what colour", text),
                     f"what colour {_the(target.phrase)} {_be(target)}")
    if _has(words, "made of", "made from", "made out of", "material", "materials", "built of"):
        return Guess(_q(FrameName.SUBSTANCE, [("SUBSTANCE", "what material"), ("ENTITY", target.phrase)],
                        "what material", text), f"what {_the(target.phrase)} {_be(target)} made of")
    if _has(words, "how big", "how large", "size", "sizes", "dimension", "dimensions", "measurements"):
        return Guess(_q(FrameName.DIMENSION, [("DIMENSION", "size"), ("OBJECT", target.phrase)], "size", text),
                     f"how big {_the(target.phrase)} {_be(target)}")
    room = place or (target if target.area else None)
    if room is not None and _has(words, "connect", "connects", "connected", "connecting", "next to", "adjacent",
                                 "adjoining", "lead", "leads", "neighbour", "neighbours", "neighbouring",
                                 "neighbor", "neighbors", "neighboring", "beside"):
        return Guess(_q(FrameName.ADJACENCY, [("FIGURE", "which rooms"), ("GROUND", room.phrase)], "which rooms",
                        text), f"which rooms connect to {_the(room.phrase)}")
    if _has(words, "way", "route", "path", "directions", "get to", "reach", "reaching"):
        return Guess(_q(FrameName.MOTION, [("GOAL", target.phrase)], "how do i get to", text),
                     f"the way to {_the(target.phrase)}")
    return _yes_no_or_where(words, text, thing, place)


def _yes_no_or_where(words: list[str], text: str, thing: _Name | None, place: _Name | None) -> Guess | None:
    """The cues after the attributes: existence, a state, where, what is in a room, a bare name."""
    where = f" in {_the(place.phrase)}" if place else ""
    place_text = place.phrase if place else ""
    anything = any(w in _ANY_THING for w in words)
    room = place if thing is None else thing if thing.area and place is None else None
    if room is not None and (_has(words, *_CONTENTS) or room is place and (anything or _has(words, "what", "which"))):
        return Guess(_q(FrameName.BEING_LOCATED, [("THEME", "what"), ("LOCATION", room.phrase)], "what", text),
                     f"what is in {_the(room.phrase)}")
    if thing is not None and _has(words, *_EXISTS) and not _has(words, "where", "wheres"):
        some = f"are any {normalise_phrase(thing.phrase)}" if thing.plural else f"is a {normalise_phrase(thing.phrase)}"
        return Guess(_q(FrameName.EXISTENCE, [("ENTITY", thing.phrase), ("PLACE", place_text)], "is there", text),
                     f"whether there {some}{where}")
    target = thing or place
    assert target is not None
    state = _state_word(words, target) if thing is not None else None
    if state is not None:
        base = Frame(FrameName.STATE_OF_ENTITY, (("ENTITY", target.phrase), ("STATE", state)), "is", text)
        return Guess(fact_frame(base, question=True), f"whether {_the(target.phrase)} {_be(target)} {state}")
    located = f"where {_the(target.phrase)} {_be(target)}"
    if _has(words, "where", "wheres", "location", "find", "whereabouts", "located", "position", "which room",
            "what room"):
        return Guess(_q(FrameName.LOCATING, [("SOUGHT_ENTITY", target.phrase)], "where", text), located)
    rest = [w for i, w in enumerate(words) if not target.start <= i < target.end and w not in _NOT_NAME]
    if not rest:  # a bare name: where it is (lexical unit "bare": after the command fallback)
        return Guess(_q(FrameName.LOCATING, [("SOUGHT_ENTITY", target.phrase)], "bare", text), located)
    return None


def understood(said: str, reply: str) -> str:
    """The reply to a guessed question, saying what was understood first (after the "Yes" or
    "No" of a yes/no answer, which stays the first word).

    Examples:
        >>> understood("where the kettle is", "The kettle is in the kitchen.")
        'If you are asking where the kettle is: the kettle is in the kitchen.'
        >>> understood("whether the tv is off", "Yes, the television is off.")
        'Yes, if you are asking whether the tv is off: the television is off.'
    """
    m = _YES_NO.match(reply)
    if m:
        return f"{m.group(1)}, i{understood(said, m.group(2))[1:]}"  # "Yes, if you are asking ..."
    first = reply.split(" ", 1)[0]
    lower = reply if first in ("I", "I'm") or first.startswith("I'") or first[1:2].isupper() \
        else reply[:1].lower() + reply[1:]
    return f"If you are asking {said}: {lower}"
