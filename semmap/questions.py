"""Talking about the map: a question frame -> a Prolog goal -> the KB's answer in one sentence;
a stated fact -> a journaled change of the world.

A question ("where is the printer?", "how many pieces of furniture are there?", "is
the window open?") arrives as a frame marked ``question`` (grammars/question.lark).
:func:`answer` grounds its elements (:func:`kb.grounding.resolve`: the clarification
dialogue of every command, candidates and the domain's hint included), builds the
goal with :mod:`kb.terms` (never by pasting text: a name reaches Prolog only as a
quoted atom), runs it, and says the answer in one sentence.  The world answers what
is there; the domain only adds what is typical, said as such ("fridges are usually
white: the domain's default, I have not seen it"), never as a world fact.

A statement of a fact about a known thing ("the heater is on", "the chair is green",
"the door of the lab is closed now") is a STATE_OF_ENTITY, COLOR or SUBSTANCE frame
that is not a question.  :func:`answer` changes the thing's property in one journaled
transaction of :class:`kb.store.WorldKB` (``object/3`` retracted and asserted with the
new value), keeps the old value as ``object_history(Name, Key-Old, Time)``, and
confirms.  A question never changes the world.

Examples:
    >>> from grammars.parser import parse
    >>> from kb.terms import to_text
    >>> to_text(goal_of(parse("how many desks are there?")[0]))
    "aggregate_all(count,','(object(X,_P,_Q),isa(X,'Desk')),N)"
"""

from __future__ import annotations

import contextvars
import math
import re
import time
from dataclasses import dataclass, replace
from typing import Any, Callable

from grammars.frames import Frame, FrameName
from grammars.question_frames import JOINED, PLACE_WORD
from grammars.vocabulary import COLOURS, MATERIALS, ROOM_WORDS, STATES, attribute_of
from kb.errors import SemmapError
from kb.grounding import (Action, Grounding, Referent, class_of_phrase, class_phrase, domain_hint,
                          floor_m2, ground_phrase, name_of, normalise_phrase, resolve, symbol_phrase)
from kb.grounding import plural as _plural
from kb.grounding import singular as _singular
from kb.terms import Compound, Var, term

__all__ = ["Answer", "answer", "goal_of", "about_the_map", "FACT_FRAMES", "NEAR_METRES", "Router", "neighbours",
           "describe", "describe_request", "most_in_a_room", "what_i_see"]

#: frames a statement of a fact gives (not a question): "the heater is on", "the chair is green"
FACT_FRAMES = frozenset({FrameName.STATE_OF_ENTITY, FrameName.COLOR, FrameName.SUBSTANCE})
#: how close one object must be to another to be "near" it (metres, same area)
NEAR_METRES = 2.0
DRIVE_SPEED_MS = 0.5
"""The robot's driving speed for "how long does it take ...?" (the simulated robot's, sim.robot.SimRobot)."""

#: source, target -> a route with ``length`` (metres) and ``waypoints``; source None: the robot
Router = Callable[[Any, Any], Any]

_ROBOT = {"you", "yourself", "robot", "the robot", "u", "ya"}
#: "what's your location?", "your position": the robot's place
_ROBOT_PLACE = re.compile(r"^(?:your|the\s+robot'?s)\s+(?:current\s+|exact\s+)?(?:location|position|whereabouts)$",
                         re.IGNORECASE)
#: the speaker: "where am I?"
_SPEAKER = {"i", "me", "we", "us", "myself"}
_PEOPLE = {"anyone", "anybody", "someone", "somebody", "everyone", "everybody", "people", "person", "nobody",
           "no one", "anyone there", "somebody there"}
_EVERYWHERE = {"", "building", "house", "home", "map", "world", "flat", "apartment", "here", "place",
               "whole building", "whole house", "there", "whole place", "whole map", "your map"}
#: what a whole map may be called when no area of it has that name
_BUILDINGS = frozenset({"office", "offices", "office building", "lab building", "school", "hospital", "home",
                        "house", "flat", "apartment", "building"})
#: a THEME or ENTITY that names no class: every object ("list everything in the kitchen")
_ANYTHING = ("objects", "things", "object", "thing", "", "everything", "anything", "stuff", "items", "item")
_PART_WORDS = ("pieces of", "piece of", "kinds of", "kind of", "types of", "type of", "sorts of", "sort of",
               "items of", "item of")
_NUMBERS = ["no", "one", "two", "three", "four", "five", "six", "seven", "eight", "nine", "ten", "eleven", "twelve"]


@dataclass(frozen=True)
class Answer:
    """The robot's answer to a question or a stated fact.

    Attributes:
        frame: the frame answered.
        reply: one sentence.
        goal: the Prolog goal the answer came from (None when nothing was asked of the KB).
        grounding: the element's grounding when the robot asks back (``grounding.question``).
        changed: True when a stated fact changed the world.
        referents: the things the answer is about, as its elements named them (what a
            next "it" or "there" refers to: :class:`semmap.mentions.Mentions`).
    """

    frame: Frame
    reply: str
    goal: Compound | None = None
    grounding: Grounding | None = None
    changed: bool = False
    referents: tuple[Referent, ...] = ()

    @property
    def asks(self) -> bool:
        """True when the reply is a question back to the user (an unknown or ambiguous name)."""
        return self.grounding is not None and not self.grounding.grounded

    def as_grounding(self) -> Grounding:
        """The frame's :class:`Grounding` (action ANSWER or STATE, the goal), for a dialogue turn."""
        if self.grounding is not None:
            return self.grounding
        action = Action.ANSWER if self.frame.question else Action.STATE
        return Grounding(self.frame, action, self.referents, goal=self.goal)


def about_the_map(frame: Frame) -> bool:
    """True for a frame this module answers: a question, or a stated fact about a thing."""
    return frame.question or frame.name in FACT_FRAMES


# ----- small KB helpers --------------------------------------------------------

def _and(*goals: Any) -> Any:
    out = goals[-1]
    for g in reversed(goals[:-1]):
        out = Compound(",", (g, out))
    return out


def _value(v: Any) -> Any:
    return getattr(v, "value", v)


def _the(kb: Any, symbol: str) -> str:
    """The robot's name for one symbol: its most specific label that names it alone ("the
    meeting table", not "the table"), else the door between two rooms, else the label in
    its area."""
    labels = sorted((str(_value(a["L"])) for a in kb.query(term("label", symbol, Var("L")))), key=len, reverse=True)
    for lab in labels:
        if ground_phrase(kb, lab).symbols == [symbol]:
            return f"the {lab}"
    base = labels[0] if labels else symbol_phrase(symbol)
    door = kb.query_one(term("door_between", symbol, Var("A"), Var("B")))
    if door:
        return f"the {base} between {_the(kb, door['A'])} and {_the(kb, door['B'])}"
    area = None if _is_area(kb, symbol) else _area_of(kb, symbol)
    if not area:
        return f"the {base}"
    said = f"the {base} in the {name_of(kb, area)}"
    # four chairs in the living room: the symbol tells them apart
    return said if len(ground_phrase(kb, said).symbols) <= 1 else f"{said} ({symbol})"


def _cap(text: str) -> str:
    return text[:1].upper() + text[1:]


#: nouns that are counted in pieces: "a piece of furniture", never "a furniture"
_MASS_NOUNS = frozenset({"furniture", "tableware", "cutlery", "clothing", "food", "equipment"})


def _count(n: int, word: str) -> str:
    number = _NUMBERS[n] if n < len(_NUMBERS) else str(n)
    if word in _MASS_NOUNS:
        return f"a piece of {word}" if n == 1 else f"{number} pieces of {word}"
    if n == 1:
        return f"{'an' if word[:1] in 'aeiou' else 'a'} {word}"
    return f"{number} {_plural(word)}"


def _listing(items: list[str]) -> str:
    if not items:
        return "nothing"
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " and " + items[-1]


#: where a noun phrase's head ends: "the desks in the phd room" -> "the desks"
_AFTER_HEAD = re.compile(r"\s+(?:in|on|of|at|near|by|next|inside|behind|beside|under|with|that|which)\s.*$",
                         re.IGNORECASE)


def _is_plural(phrase: str) -> bool:
    words = normalise_phrase(_AFTER_HEAD.sub("", phrase.strip())).split()
    return bool(words) and words[-1].endswith("s") and not words[-1].endswith("ss")


#: a relative clause after a listed noun: "the rooms (that) you know", "the things we have"
_KNOWN_TAIL = re.compile(r"\s+(?:that\s+|which\s+)?(?:you|we|i|they)\s+(?:know|have|see|saw|remember|found)"
                         r"(?:\s+(?:of|about))?$")


def _strip_parts(phrase: str) -> str:
    """"pieces of furniture" -> "furniture"; "which rooms" -> "rooms"; "the rooms you know" -> "rooms"."""
    words = _KNOWN_TAIL.sub("", normalise_phrase(phrase))
    if words == "whats" or words.startswith("whats "):
        words = words[len("whats"):].strip()
    for w in ("which ", "what ", "who "):
        if words.startswith(w):
            words = words[len(w):]
    for p in _PART_WORDS:
        if words.startswith(p + " "):
            return words[len(p) + 1:]
    return words


def _objects_group(kb: Any, symbols: list[str]) -> str:
    """"5 doors, the corridor window and a sofa": objects grouped by their name."""
    names: dict[str, int] = {}
    for s in symbols:
        n = name_of(kb, s)
        names[n] = names.get(n, 0) + 1
    return _listing([_count(c, n) for n, c in names.items()])


def _is_area(kb: Any, symbol: str) -> bool:
    return kb.ask(term("area", symbol))


def _area_of(kb: Any, symbol: str) -> str | None:
    if _is_area(kb, symbol):
        return symbol
    a = kb.query_one(term("located_in", symbol, Var("A")))
    return a["A"] if a else None


def _robot_pose(kb: Any) -> tuple[float, float] | None:
    a = kb.query_one(term("robot_pose", Var("P")))
    p = a["P"] if a else None
    if isinstance(p, Compound) and p.arity >= 2:
        return float(p.args[0]), float(p.args[1])
    return None


def _area_at(kb: Any, x: float, y: float) -> str | None:
    goal = _and(term("cell", Var("_I"), term("box", Var("X0"), Var("Y0"), Var("X1"), Var("Y1")), Var("A"), Var("_O"),
                     Var("_D")),
                term("\\==", Var("A"), ""), term("=<", Var("X0"), x), term("<", x, Var("X1")),
                term("=<", Var("Y0"), y), term("<", y, Var("Y1")))
    a = kb.query_one(goal)
    return a["A"] if a else None


def _source_note(source: Any) -> str:
    """"" for the thing's own value; for an inherited one, what the domain says instead."""
    if isinstance(source, Compound) and source.functor == "class":
        return (f" (I have not seen it: that is the domain's default for "
                f"{_plural(class_phrase(str(source.args[0])))})")
    return ""


def _property(kb: Any, symbol: str, key: str) -> tuple[Compound, list[tuple[Any, Any]]]:
    goal = term("property_source", symbol, key, Var("V"), Var("S"))
    return goal, [(_value(a["V"]), a["S"]) for a in kb.query(goal)]


# ----- grounding one element ------------------------------------------------------

class _Ask(Exception):
    """An element that cannot be grounded: the grounding holds the question back."""

    def __init__(self, grounding: Grounding):
        super().__init__(grounding.question)
        self.grounding = grounding


#: the referents grounded while one :func:`answer` runs (None outside it)
_GROUNDED: contextvars.ContextVar[list[Referent] | None] = contextvars.ContextVar("grounded", default=None)


def _symbol(kb: Any, frame: Frame, element: str) -> str:
    """The one world symbol an element names, or raise _Ask with the clarification question."""
    r = resolve(kb, frame, element, Action.ANSWER if frame.question else Action.STATE)
    if isinstance(r, Grounding):
        raise _Ask(r)
    assert isinstance(r, Referent) and r.symbol
    grounded = _GROUNDED.get()
    if grounded is not None:
        grounded.append(r)
    return r.symbol


def _symbols(kb: Any, frame: Frame, element: str) -> list[str]:
    """Every symbol a plural phrase names ("the armchairs"), or each part of a compound
    ("the sink and the toilet") names, else the one of :func:`_symbol`."""
    phrase = frame.get(element) or ""
    parts = _conjuncts(phrase)
    if len(parts) > 1:
        out: list[str] = []
        for part in parts:
            out += [s for s in _symbols(kb, replace(frame, elements=_with_element(frame, element, part)), element)
                    if s not in out]
        return out
    if _is_plural(phrase):
        found = [s for s in ground_phrase(kb, phrase).symbols if kb.ask(term("instance_of", s, Var("_C")))]
        if len(found) > 1:
            return found
    return [_symbol(kb, frame, element)]


#: "and" / "or" between two noun phrases (a determiner follows it)
_CONJUNCTION = re.compile(r"\s*,?\s+(?:and|or)\s+(?=(?:the|a|an|my|your|our|this|that)\s)", re.IGNORECASE)


def _conjuncts(phrase: str) -> list[str]:
    """"the sink and the toilet" -> ["the sink", "the toilet"]; one phrase -> [phrase]."""
    return [p for p in _CONJUNCTION.split(phrase.strip()) if p.strip()] or [phrase]


def _with_element(frame: Frame, element: str, text: str) -> tuple[tuple[str, str], ...]:
    """``frame``'s elements with ``element`` said as ``text``."""
    return tuple((n, text if n == element else v) for n, v in frame.elements)


def _everywhere(kb: Any, phrase: str) -> bool:
    """True when ``phrase`` names the whole map: "the building", "the house", "the map", and
    "the office" or "the flat" when no area of the map is called so."""
    words = normalise_phrase(phrase)
    if words in _EVERYWHERE:
        return True
    return words in _BUILDINGS and not any(kb.ask(term("area", s)) for s in ground_phrase(kb, words).symbols)


def _place(kb: Any, frame: Frame, element: str) -> str | None:
    """The area (or thing) an optional place element names; None for the whole building."""
    phrase = frame.get(element) or ""
    if _everywhere(kb, phrase):
        return None
    return _symbol(kb, frame, element)


def _class(kb: Any, phrase: str) -> str | None:
    words = _strip_parts(phrase)
    return class_of_phrase(kb, words) if words else None


# ----- the answers, one per frame ----------------------------------------------------

def _locating(kb: Any, frame: Frame, routes: Router | None) -> Answer:
    if frame.lexical_unit == "where before":
        return _where_before(kb, frame)
    phrase = normalise_phrase(frame.get("SOUGHT_ENTITY") or "")
    if phrase in _ROBOT or (frame.get("SOUGHT_ENTITY") or "").lower() in _ROBOT or \
            _ROBOT_PLACE.match((frame.get("SOUGHT_ENTITY") or "").strip()):
        return _robot_where(kb, frame)
    if phrase in _SPEAKER:
        # "where am I?": the map holds the robot, not the people it talks to
        me = _robot_where(kb, frame)
        return Answer(frame, f"I don't know where you are: I cannot see people in the map. {me.reply}", me.goal)
    symbols = _symbols(kb, frame, "SOUGHT_ENTITY")
    if len(symbols) > 1:
        goal = term("located_in", Var("X"), Var("Area"))
        areas = sorted({_area_of(kb, s) or "" for s in symbols} - {""})
        where = _listing([_the(kb, a) for a in areas]) if areas else "places I cannot name"
        return Answer(frame, f"The {normalise_phrase(frame.get('SOUGHT_ENTITY') or '')} are in {where}.", goal)
    s = symbols[0]
    if _is_area(kb, s):
        goal = term("position", s, Var("Pose"))
        a = kb.query_one(goal)
        near = neighbours(kb, s)
        said = f"{_cap(_the(kb, s))} is a place of the map"
        if a and isinstance(a["Pose"], Compound):
            said += f", around ({float(a['Pose'].args[0]):.1f}, {float(a['Pose'].args[1]):.1f})"
        if near:
            said += f"; it connects to {_listing([_the(kb, r) for r, _ in near])}"
        return Answer(frame, said + ".", goal)
    goal = term("located_in", s, Var("Area"))
    a = kb.query_one(goal)
    if a is None:
        return Answer(frame, f"I know {_the(kb, s)}, but not which room it is in.", goal)
    return Answer(frame, f"{_cap(_the(kb, s))} is in {_the(kb, a['Area'])}.", goal)


_DESCRIBE = re.compile(r"(?:please\s+)?(?:(?:can|could)\s+you\s+)?(?:describe|tell\s+me\s+(?:more\s+)?about|"
                       r"what\s+do\s+you\s+know\s+about|what\s+can\s+you\s+tell\s+me\s+about|"
                       r"(?:give\s+me\s+)?(?:some\s+)?info(?:rmation)?\s+(?:on|about))\s+(?P<what>.+?)[\s?.!]*",
                       re.IGNORECASE)


_MOST = re.compile(r"(?:which|what)\s+(?:room|area|place)\s+(?:has|holds|contains|keeps)\s+the\s+"
                   r"(?P<how>most|fewest|least)\s+(?P<what>.+?)[\s?.!]*", re.IGNORECASE)


def most_in_a_room(kb: Any, text: str) -> Answer | None:
    """"which room has the most chairs / objects?", "... the fewest things": the area with most
    (or fewest) of them (``located_in/2``), or None for other text."""
    m = _MOST.fullmatch(" ".join((text or "").split()))
    if m is None:
        return None
    words = normalise_phrase(m.group("what"))
    anything = _strip_parts(words) in _ANYTHING
    cls = None if anything else class_of_phrase(kb, words)
    frame = Frame(FrameName.QUANTITY, (("INDIVIDUALS", m.group("what")),), "how many", text, question=True)
    if cls is None and not anything:
        return Answer(frame, f"I don't know what {words} are: ask about a kind of thing the map holds.")
    counts = []
    for a in kb.query(term("area", Var("A"))):
        _, found = _things_in(kb, a["A"])
        if cls:
            found = [x for x in found if kb.ask(term("isa", x, cls))]
        counts.append((len(found), a["A"]))
    if not counts or max(c for c, _ in counts) == 0:
        return Answer(frame, f"I know of no {words} in any room.", _count_goal(cls or "PhysicalObject", None))
    most = m.group("how").lower() == "most"
    best = max(c for c, _ in counts) if most else min(c for c, _ in counts)
    rooms = [r for c, r in counts if c == best]
    what = words if best != 1 else _singular(words)
    return Answer(frame, f"{_cap(_listing([_the(kb, r) for r in rooms]))} "
                         f"{'has' if len(rooms) == 1 else 'have'} the {m.group('how').lower()}: "
                         f"{_NUMBERS[best] if best < len(_NUMBERS) else best} {what}.",
                  _count_goal(cls or "PhysicalObject", rooms[0]))


SEE_METRES = 4.5
"""How far the robot's camera sees a thing ("what can you see?"): the dot detector's range."""

_SEE = re.compile(r"(?:what\s+(?:can|do)\s+you\s+see(?:\s+(?:now|around\s+you|from\s+here))?|look\s+around|"
                  r"what(?:'s|\s+is)\s+around\s+you|what\s+is\s+near\s+you|what(?:'s|\s+is)\s+(?:in\s+)?front\s+of\s+you)"
                  r"[\s?.!]*", re.IGNORECASE)


def what_i_see(kb: Any, text: str) -> Answer | None:
    """"what can you see?", "look around": the things of the robot's room within
    :data:`SEE_METRES` of it, nearest first (None for other text)."""
    if not _SEE.fullmatch(" ".join((text or "").split())):
        return None
    frame = Frame(FrameName.BEING_LOCATED, (("THEME", "what"), ("LOCATION", "near you")), "what", text, question=True)
    xy = _robot_pose(kb)
    if xy is None:
        return Answer(frame, "I do not know where I am: the map has no pose of mine yet.")
    area = _area_at(kb, *xy)
    goal = _and(term("robot_pose", Var("Me")), term("located_in", Var("X"), area or Var("_A")),
                term("object", Var("X"), Var("P"), Var("_Q")))
    _, found = _things_in(kb, area) if area else (None, [])
    near = []
    for sym in found:
        a = kb.query_one(term("object", sym, Var("P"), Var("_Q")))
        if a and isinstance(a["P"], Compound):
            d = math.hypot(float(a["P"].args[0]) - xy[0], float(a["P"].args[1]) - xy[1])
            if d <= SEE_METRES:
                near.append((d, sym))
    where = f"in {_the(kb, area)}" if area else "here"
    if not near:
        return Answer(frame, f"I see nothing I know {where} within {SEE_METRES:g} m of me.", goal)
    return Answer(frame, f"Around me {where}, within {SEE_METRES:g} m: {_objects_group(kb, [s for _, s in sorted(near)])}.",
                  goal)


def describe_request(text: str) -> str | None:
    """The phrase of "describe the kitchen", "tell me about the sofa", "what do you know about
    the lab?", or None for any other text."""
    m = _DESCRIBE.fullmatch(" ".join((text or "").split()))
    return m.group("what") if m else None


def describe(kb: Any, phrase: str) -> Answer:
    """What the map holds about ``phrase``: for an area its floor, its neighbours and what is in
    it; for a thing its kind, its room and its own properties (colour, material, state, size).
    The thing described is the answer's referent (what a next "it" is)."""
    return _noting_referents(_describe, kb, phrase)


def _describe(kb: Any, phrase: str) -> Answer:
    frame = Frame(FrameName.LOCATING, (("SOUGHT_ENTITY", phrase),), "describe", f"describe {phrase}", question=True)
    try:
        s = _symbol(kb, frame, "SOUGHT_ENTITY")
    except _Ask as ask:
        g = ask.grounding
        return Answer(frame, g.question or "Which one do you mean?", g.goal, g)
    goal = term("property_source", s, Var("K"), Var("V"), "own")
    if _is_area(kb, s):
        parts = [f"{_cap(_the(kb, s))} is a place of the map"]
        m2 = floor_m2(kb, s)
        if m2 > 0:
            parts[0] += f" of about {m2:.0f} m² of floor"
        near = neighbours(kb, s)
        if near:
            parts.append(f"it connects to {_listing(sorted({_the(kb, r) for r, _ in near}))}")
        _, found = _things_in(kb, s)
        parts.append(f"in it: {_objects_group(kb, found)}" if found else "I know of nothing in it")
        return Answer(frame, "; ".join(parts) + ".", goal)
    cls = kb.query_one(term("instance_of", s, Var("C")))
    cls = cls["C"] if cls and isinstance(cls["C"], str) else None
    supers = [c for c in _superclasses(kb, cls) if c != "PhysicalObject"] if cls else []
    kind = f" ({_article(class_phrase(cls))}" + (f", a kind of {class_phrase(supers[0])})" if supers else ")") \
        if cls else ""
    area = _area_of(kb, s)
    said = f"{_cap(_the(kb, s))}{kind} is " + (f"in {_the(kb, area)}" if area else "in no room I know")
    facts = []
    for a in kb.query(goal):
        k, v = a["K"], _value(a["V"])
        if k == "size" and isinstance(v, Compound) and v.arity == 3:
            w, d, h = (float(x) for x in v.args)
            facts.append(f"{w:g} m wide, {d:g} m deep and {h:g} m high")
        elif k in ("color", "material"):
            facts.append(f"{'made of ' if k == 'material' else ''}{v}")
        elif isinstance(v, str) and v in ("true", "false") and isinstance(k, str):
            facts.append(k if v == "true" else _OPPOSITE_STATE.get(k, f"not {k}"))
    facts.sort(key=lambda f: " wide, " in f)  # the size last
    return Answer(frame, said + (f"; it is {_listing(facts)}" if facts else "") + ".", goal)


_OPPOSITE_STATE = {"open": "closed", "on": "off", "locked": "unlocked", "broken": "working", "empty": "full"}


def _article(words: str) -> str:
    return f"{'an' if words[:1].lower() in 'aeiou' else 'a'} {words}"


def _where_before(kb: Any, frame: Frame) -> Answer:
    """"where was the printer before?", "has the printer moved?": from object_history/3, the
    poses a thing had before it was moved (the newest first), with when it was moved."""
    if normalise_phrase(frame.get("SOUGHT_ENTITY") or "") in _ROBOT:  # "where were you before?"
        me = _robot_where(kb, frame)
        return Answer(frame, f"I keep where I am, not where I was: {me.reply}", me.goal)
    s = _symbol(kb, frame, "SOUGHT_ENTITY")
    goal = term("object_history", s, Var("Pose"), Var("Time"))
    moves = [(float(a["Time"]), a["Pose"]) for a in kb.query(goal)
             if isinstance(a["Pose"], Compound) and a["Pose"].functor == "pose" and isinstance(a["Time"], (int, float))]
    the = _the(kb, s)
    now = _area_of(kb, s)
    asked_yes_no = (frame.text or "").lower().split()[:1] in (["has"], ["have"], ["was"], ["were"])
    if not moves:
        where = f": it is in {_the(kb, now)}" if now else ""
        no = "No: as far as I know" if asked_yes_no else "As far as I know"
        return Answer(frame, f"{no}, {the} has not moved since it was put in the map{where}.", goal)
    t, pose = max(moves)
    x, y = float(pose.args[0]), float(pose.args[1])
    before = _area_at(kb, x, y)
    was = f"in {_the(kb, before)}, at ({x:.1f}, {y:.1f})," if before else f"at ({x:.1f}, {y:.1f}),"
    when = time.strftime("%H:%M on %d %b %Y", time.localtime(t))
    more = f"; it has moved {_NUMBERS[len(moves)] if len(moves) < len(_NUMBERS) else len(moves)} times" \
        if len(moves) > 1 else ""
    cur = kb.query_one(term("object", s, Var("P"), Var("_Q")))
    at = cur["P"] if cur and isinstance(cur["P"], Compound) else None
    here = f" at ({float(at.args[0]):.1f}, {float(at.args[1]):.1f})" if at is not None else ""
    now_in = (f"; it is now{here}, also in {_the(kb, now)}" if now == before else f"; it is now in {_the(kb, now)}{here}") \
        if now else ""
    said = f"{_cap(the)} was {was} until it was moved at {when}{now_in}{more}."
    return Answer(frame, f"Yes: {said[:1].lower()}{said[1:]}" if asked_yes_no else said, goal)


def _robot_where(kb: Any, frame: Frame) -> Answer:
    goal = term("robot_pose", Var("Pose"))
    xy = _robot_pose(kb)
    if xy is None:
        return Answer(frame, "I do not know where I am: the map has no pose of mine yet.", goal)
    area = _area_at(kb, *xy)
    where = f"in {_the(kb, area)}" if area else "outside every room I know"
    return Answer(frame, f"I am {where}, at ({xy[0]:.1f}, {xy[1]:.1f}).", goal)


def _things_in(kb: Any, area: str) -> tuple[Compound, list[str]]:
    goal = term("findall", Var("X"), _and(term("located_in", Var("X"), area), term("object", Var("X"), Var("_P"),
                                                                                  Var("_Q"))), Var("L"))
    a = kb.query_one(goal)
    return goal, [x for x in (a["L"] if a else []) if isinstance(x, str)]


def _near(kb: Any, symbol: str) -> tuple[Compound, list[str]]:
    """The objects of ``symbol``'s area within :data:`NEAR_METRES` of it, nearest first."""
    area = _area_of(kb, symbol)
    me = kb.query_one(term("object", symbol, Var("P"), Var("_Q")))
    goal = _and(term("located_in", Var("X"), area or Var("_A")), term("object", Var("X"), Var("P"), Var("_Q")))
    if me is None or area is None or not isinstance(me["P"], Compound):
        return goal, []
    x0, y0 = float(me["P"].args[0]), float(me["P"].args[1])
    out = []
    for a in kb.query(goal):
        if a["X"] == symbol or not isinstance(a["P"], Compound):
            continue
        d = math.hypot(float(a["P"].args[0]) - x0, float(a["P"].args[1]) - y0)
        if d <= NEAR_METRES:
            out.append((d, a["X"]))
    if not out:
        # nothing within reach: the nearest thing of the same area
        nearest = [(math.hypot(float(a["P"].args[0]) - x0, float(a["P"].args[1]) - y0), a["X"])
                   for a in kb.query(goal) if a["X"] != symbol and isinstance(a["P"], Compound)]
        return goal, [min(nearest)[1]] if nearest else []
    return goal, [s for _, s in sorted(out)]


_NEAR_WORDS = ("near", "next to", "beside", "close to", "close by", "by", "around", "round", "in front of", "behind")


def _being_located(kb: Any, frame: Frame) -> Answer:
    """what is in / near X (THEME a wh-phrase, maybe naming a class: "which desks")."""
    loc = frame.get("LOCATION") or ""
    low = loc.lower().strip()
    near = low.startswith(_NEAR_WORDS)
    around = re.match(r"(?:close\s+by|nearby|around|round)\s+", loc, re.IGNORECASE)
    if around:
        # "what's around the sofa": near it
        loc = "near " + loc[around.end():]
        low = loc.lower()
        frame = replace(frame, elements=_with_element(frame, "LOCATION", loc))
    if (frame.get("THEME") or "").lower().split()[:1] == ["who"]:
        return Answer(frame, f"I don't know who is {loc or 'there'}: I keep things and places in the map, not people.")
    if not near and _everywhere(kb, loc):
        # "which objects are in the map", "what rooms does this house have": the whole world
        return _list(kb, replace(frame, elements=(("ENTITY", frame.get("THEME") or ""),)))
    place = _symbol(kb, frame, "LOCATION")
    cls = _class(kb, frame.get("THEME") or "")
    cls = None if cls in (None, "PhysicalObject") or _strip_parts(frame.get("THEME") or "") in _ANYTHING else cls
    if near and _is_area(kb, place) and not low.startswith(("in front of", "behind")):
        # "what is next to the living room": the rooms beside a room are its neighbours
        return _adjacency(kb, replace(frame, elements=(("GROUND", loc),)))
    if near or not _is_area(kb, place):
        goal, found = _near(kb, place)
        where = f"near {_the(kb, place)}"
    else:
        goal, found = _things_in(kb, place)
        where = f"in {_the(kb, place)}"
    if cls:
        found = [s for s in found if kb.ask(term("isa", s, cls))]
    if not found:
        what = _plural(class_phrase(cls)) if cls else "nothing"
        return Answer(frame, f"I know of {'no ' + what if cls else 'nothing'} {where}.", goal)
    return Answer(frame, f"{_cap(where)} there {'is' if len(found) == 1 else 'are'} {_objects_group(kb, found)}.", goal)


def _read_again(kb: Any, frame: Frame) -> Frame | None:
    """A yes/no question the grammar read as STATE_OF_ENTITY because its last word could be a
    state, read again: "is the sofa in the living room?" (ENTITY "the sofa in the living",
    STATE "room") -> BEING_LOCATED when the place names one thing of the world; "are the lab and
    the corridor connected?", "is the lab adjacent to the meeting room?" -> ADJACENCY; None for
    a state word or anything else."""
    entity, state = frame.get("ENTITY") or "", frame.get("STATE") or ""
    if not state or state.lower() in STATES or state.lower() in COLOURS:
        return None
    pair = _conjuncts(entity)
    if state.lower() in ("connected", "linked", "joined", "adjacent", "neighbours", "neighbors") and len(pair) == 2:
        # "are the lab and the corridor connected?"
        return Frame(FrameName.ADJACENCY, (("FIGURE", pair[0]), ("GROUND", pair[1])), frame.lexical_unit, frame.text,
                     question=True)
    joined = JOINED.match(f"{entity} {state}")
    if joined:  # "is the lab adjacent to the meeting room?" (STATE "room")
        return Frame(FrameName.ADJACENCY, (("FIGURE", joined.group(1)), ("GROUND", joined.group(2))),
                     frame.lexical_unit, frame.text, question=True)
    m = PLACE_WORD.search(entity)
    if m is None or not entity[:m.start()].strip():
        return None
    place = f"{entity[m.start():].strip()} {state}"
    if len(ground_phrase(kb, place).symbols) != 1:
        return None
    return Frame(FrameName.BEING_LOCATED, (("THEME", entity[:m.start()].strip()), ("LOCATION", place)),
                 frame.lexical_unit, frame.text, question=True)


def _state_question(kb: Any, frame: Frame, routes: Router | None) -> Answer:
    """"is the window open?", or the question :func:`_read_again` finds it really is."""
    again = _read_again(kb, frame)
    if again is None:
        return _yes_no(kb, frame, routes)
    return _adjacency(kb, again) if again.name is FrameName.ADJACENCY else _is_it_there(kb, again)


def _is_it_there(kb: Any, frame: Frame) -> Answer:
    """"is the kettle in the kitchen?", "are the stools near the counter?", "are you in the corridor?":
    yes or no, with where the thing (or the robot) is when the answer is no."""
    theme = frame.get("THEME") or ""
    words = normalise_phrase(theme)
    loc = frame.get("LOCATION") or ""
    near = loc.lower().startswith(_NEAR_WORDS)
    if words in _PEOPLE:  # "is anyone in the kitchen?"
        return Answer(frame, "I cannot tell: I keep things and places in the map, not people.")
    place = _symbol(kb, frame, "LOCATION")
    if words in _SPEAKER:
        return _locating(kb, replace(frame, elements=(("SOUGHT_ENTITY", words),)), None)  # as "where am I?"
    if words in _ROBOT:
        me = _robot_where(kb, frame)
        xy = _robot_pose(kb)
        if xy is None or near or not _is_area(kb, place):
            return me
        if _area_at(kb, *xy) == place:
            return Answer(frame, f"Yes, I am in {_the(kb, place)}.", me.goal)
        return Answer(frame, f"No, {me.reply[:1].lower()}{me.reply[1:]}", me.goal)
    things = _symbols(kb, frame, "THEME")
    if near or not _is_area(kb, place):
        goal, found = _near(kb, place)
        where = f"near {_the(kb, place)}"
        inside = [t for t in things if t in found]
    else:
        goal = term("located_in", things[0] if len(things) == 1 else Var("X"), place)
        inside = [t for t in things if kb.ask(term("located_in", t, place))]
        where = f"in {_the(kb, place)}"
    if len(things) == 1:
        t = things[0]
        if inside:
            return Answer(frame, f"Yes, {_the(kb, t)} is {where}.", goal)
        if near:
            return Answer(frame, f"No, {_the(kb, t)} is not within {NEAR_METRES:g} m of {_the(kb, place)}.", goal)
        area = _area_of(kb, t)
        elsewhere = f": it is in {_the(kb, area)}" if area and area != place else ""
        return Answer(frame, f"No, {_the(kb, t)} is not {where}{elsewhere}.", goal)
    name = normalise_phrase(theme)
    if len(inside) == len(things):
        return Answer(frame, f"Yes, {'both' if len(things) == 2 else 'all'} {name} are {where}.", goal)
    if not inside:
        return Answer(frame, f"No, none of the {name} is {where}.", goal)
    return Answer(frame, f"{_cap(_NUMBERS[len(inside)] if len(inside) < len(_NUMBERS) else str(len(inside)))} of the {len(things)} {name} "
                         f"{'is' if len(inside) == 1 else 'are'} {where}.", goal)


def _count_goal(cls: str, area: str | None) -> Compound:
    parts = [term("object", Var("X"), Var("_P"), Var("_Q")), term("isa", Var("X"), cls)]
    if area is not None:
        parts.append(term("located_in", Var("X"), area))
    return term("aggregate_all", "count", _and(*parts), Var("N"))


def _area_goal(cls: str | None) -> Compound:
    parts = [term("area", Var("X"))] + ([term("isa", Var("X"), cls)] if cls else [])
    return term("findall", Var("X"), _and(*parts), Var("L"))


def _rooms_word(phrase: str) -> bool:
    words = _strip_parts(phrase).split()
    return bool(words) and words[-1] in ROOM_WORDS


def _quantity(kb: Any, frame: Frame) -> Answer:
    phrase = frame.get("INDIVIDUALS") or ""
    words = _strip_parts(phrase)
    if _rooms_word(phrase):
        cls = "Room" if words.split()[-1].startswith("room") and class_of_phrase(kb, "room") else None
        goal = _area_goal(cls)
        a = kb.query_one(goal)
        rooms = a["L"] if a else []
        return Answer(frame, f"There {'is' if len(rooms) == 1 else 'are'} {_count(len(rooms), words.split()[-1].rstrip('s'))}"
                             f": {_listing([_the(kb, r) for r in rooms])}." if rooms else "I know no rooms.", goal)
    cls = "PhysicalObject" if words in _ANYTHING else _class(kb, phrase)
    area = _place(kb, frame, "LOCATION")
    where = f" in {_the(kb, area)}" if area else ""
    if cls is None:
        labelled = [s for s in ground_phrase(kb, phrase).symbols if kb.ask(term("instance_of", s, Var("_C")))]
        if not labelled:
            return Answer(frame, f"I don't know what {normalise_phrase(phrase) or 'that'} are, so I cannot count them.")
        if area is not None:
            labelled = [s for s in labelled if kb.ask(term("located_in", s, area))]
        goal = term("label", Var("X"), normalise_phrase(phrase))
        n = len(labelled)
        return Answer(frame, f"There {'is' if n == 1 else 'are'} {_count(n, _singular(words))}{where}.", goal)
    goal = _count_goal(cls, area)
    a = kb.query_one(goal)
    n = int(a["N"]) if a else 0
    if area is not None and (cls == "Door" or kb.ask(term("subclass_of", cls, "Door"))):
        # "how many doors does the lab have": its doors stand on its walls, in either room (door_between/3)
        doors = {x["D"] for x in kb.query(term("door_between", Var("D"), area, Var("_B")))} | \
            {x["D"] for x in kb.query(term("door_between", Var("D"), Var("_A"), area))}
        inside = {x["X"] for x in kb.query(_and(term("located_in", Var("X"), area), term("isa", Var("X"), cls)))}
        n = len(doors | inside)
        goal = Compound(";", (term("door_between", Var("X"), area, Var("_B")), term("door_between", Var("X"), Var("_A"), area)))
    noun = _singular(words) if words else class_phrase(cls)
    if n != 1 and " of " in normalise_phrase(phrase):
        # "pieces of furniture": said as the user said it
        return Answer(frame, f"There are {_NUMBERS[n] if n < len(_NUMBERS) else n} {normalise_phrase(phrase)}{where}.", goal)
    if n == 0:
        return Answer(frame, f"There are no {_plural(noun)}{where} that I know of.", goal)
    if n == 1:
        return Answer(frame, f"There is one {noun}{where}.", goal)
    return Answer(frame, f"There are {_count(n, noun)}{where}.", goal)


def _existence(kb: Any, frame: Frame) -> Answer:
    entity = frame.get("ENTITY") or ""
    listing = entity.lower().split()[:1] in (["which"], ["what"]) or frame.lexical_unit in ("list", "name")
    if normalise_phrase(entity) in ("anything", "something", "everything") and frame.get("PLACE"):
        # "is there anything near the sofa?", "anything in the kitchen?": what is there
        return _being_located(kb, replace(frame, elements=(("THEME", "what"), ("LOCATION", frame.get("PLACE") or ""))))
    if listing:
        return _list(kb, frame)
    between = re.match(r"\s*between\s+(.+?)\s+and\s+(.+)$", frame.get("PLACE") or "", re.IGNORECASE)
    if between:  # "is there a door between the lab and the corridor?": whether the two rooms connect
        return _adjacency(kb, Frame(FrameName.ADJACENCY, (("FIGURE", between.group(1)), ("GROUND", between.group(2))),
                                    "is", frame.text, question=True))
    area = _place(kb, frame, "PLACE")
    where = f" in {_the(kb, area)}" if area else ""
    cls = _class(kb, entity)
    noun = _singular(_strip_parts(entity))
    if cls is None:
        found = [s for s in ground_phrase(kb, entity).symbols if kb.ask(term("instance_of", s, Var("_C")))]
        goal = term("label", Var("X"), noun)
    else:
        goal = _count_goal(cls, area)
        found = [a["X"] for a in kb.query(_and(term("object", Var("X"), Var("_P"), Var("_Q")), term("isa", Var("X"), cls)))]
    if area is not None:
        found = [s for s in found if kb.ask(term("located_in", s, area))]
    if not found:
        hint = domain_hint(kb, noun, cls)
        said = f"No, I know of no {noun}{where}."
        if hint:
            said = said[:-1] + f"; {hint} (that is what is typical, not something I have seen)."
        return Answer(frame, said, goal)
    if len(found) == 1:
        at = "" if area else f" in {_the(kb, _area_of(kb, found[0]))}" if _area_of(kb, found[0]) else ""
        named = _the(kb, found[0])
        also = "" if named == f"the {noun}" or named.startswith(f"the {noun} in ") else f": {named}"
        return Answer(frame, f"Yes, there is {_count(1, noun)}{where}{at}{also}.", goal)
    areas = sorted({_area_of(kb, s) for s in found} - {None})
    at = "" if area or not areas else f", in {_listing([_the(kb, a) for a in areas])}"
    return Answer(frame, f"Yes, there are {_count(len(found), noun)}{where}{at}.", goal)


def _list(kb: Any, frame: Frame) -> Answer:
    entity = frame.get("ENTITY") or ""
    words = _strip_parts(entity)
    area = _place(kb, frame, "PLACE")
    if _rooms_word(entity):
        goal = _area_goal(None)
        a = kb.query_one(goal)
        rooms = a["L"] if a else []
        return Answer(frame, f"I know {_count(len(rooms), 'place')}: {_listing([_the(kb, r) for r in rooms])}.", goal)
    cls = None if words in _ANYTHING else _class(kb, entity)
    if area is not None:
        goal, found = _things_in(kb, area)
    else:
        goal = term("findall", Var("X"), term("object", Var("X"), Var("_P"), Var("_Q")), Var("L"))
        a = kb.query_one(goal)
        found = [x for x in (a["L"] if a else []) if isinstance(x, str)]
    if cls:
        found = [s for s in found if kb.ask(term("isa", s, cls))]
    where = f" in {_the(kb, area)}" if area else ""
    if not found:
        return Answer(frame, f"I know of no {words or 'objects'}{where}.", goal)
    return Answer(frame, f"I know {_objects_group(kb, found)}{where}.", goal)


def _state_word(word: str) -> tuple[str, str] | None:
    return STATES.get(word.lower())


def _say_value(key: str, value: Any) -> str:
    """How a property value reads: open-false -> "closed", on-true -> "on", color-red -> "red"."""
    v = str(value)
    if key == "open":
        return "open" if v == "true" else "closed" if v == "false" else v
    if key == "on":
        return "on" if v == "true" else "off" if v == "false" else v
    if v in ("true", "false"):
        return key if v == "true" else f"not {key}"
    return v.replace("_", " ")


#: "is the kitchen far?": a distance asked as a state
_DISTANCE_STATES = frozenset({"far", "near", "close", "nearby"})


def _yes_no(kb: Any, frame: Frame, routes: Router | None = None) -> Answer:
    """is X open / on / red / wooden (STATE_OF_ENTITY, COLOR, SUBSTANCE asked with a value);
    "are the armchairs green": asked of each, yes only if yes for all."""
    if (frame.get("STATE") or "").lower() in _DISTANCE_STATES and frame.name is FrameName.STATE_OF_ENTITY:
        return _distance(kb, replace(frame, elements=(("GOAL", frame.get("ENTITY") or ""),)), routes)
    word = (frame.get("STATE") or "").lower()
    if frame.name is FrameName.STATE_OF_ENTITY and word and _state_word(word) is None and class_of_phrase(kb, word):
        # "are desks tables?", "is the desk a table": a kind said as the state
        return _categorization(kb, replace(frame, elements=(("ITEM", frame.get("ENTITY") or ""), ("CATEGORY", word))))
    symbols = _symbols(kb, frame, "ENTITY")
    if len(symbols) == 1:
        return _yes_no_one(kb, frame, symbols[0])
    answers = [_yes_no_one(kb, frame, s) for s in symbols]
    said = (frame.get("COLOR") or frame.get("SUBSTANCE") or frame.get("STATE") or "").lower()
    phrase = normalise_phrase(frame.get("ENTITY") or "")
    every = "both" if len(symbols) == 2 else f"all {len(symbols)}"
    if all(a.reply.startswith("Yes") for a in answers):
        return Answer(frame, f"Yes, {every} {phrase} are {said}.", answers[0].goal)
    groups: dict[str, list[str]] = {}  # what is said of a thing -> the things it is said of
    known: dict[str, bool] = {}  # ... and whether the map knew it (a yes or a no)
    for s, a in zip(symbols, answers):
        m = re.match(rf"^(?:Yes|No), {re.escape(_the(kb, s))} is (.+?)\.?$", a.reply)
        value = m.group(1) if m else a.reply.rstrip(".")
        groups.setdefault(value, []).append(s)
        known.setdefault(value, a.reply.startswith(("Yes, ", "No, ")))
    if not any(known.values()):
        return Answer(frame, f"I don't know whether the {phrase} are {said}: the map says nothing about it.",
                      answers[0].goal)
    lead = "No" if all(a.reply.startswith("No") for a in answers) else "Not all of them"
    if len(groups) == 1 and lead == "No" and known[next(iter(groups))]:
        return Answer(frame, f"No, {every} {phrase} are {next(iter(groups))}.", answers[0].goal)
    parts = [f"{_listing([_the(kb, s) for s in ss])} {'is' if len(ss) == 1 else 'are'} {v}" if known[v] else v
             for v, ss in groups.items()]
    return Answer(frame, f"{lead}: " + "; ".join(parts) + ".", answers[0].goal)


def _yes_no_one(kb: Any, frame: Frame, s: str) -> Answer:
    """The yes/no answer of :func:`_yes_no` for one thing ``s``."""
    the = _the(kb, s)
    if frame.name is FrameName.COLOR:
        key, want = "color", (frame.get("COLOR") or "").lower()
    elif frame.name is FrameName.SUBSTANCE:
        word = (frame.get("SUBSTANCE") or "").lower()
        key, want = "material", MATERIALS.get(word, word)
    else:
        word = (frame.get("STATE") or "").lower()
        kv = _state_word(word)
        if kv is None:
            goal = term("property", s, Var("Key"), word)
            found = kb.ask(goal)
            return Answer(frame, f"Yes, {the} is {word}." if found else
                          f"I don't know whether {the} is {word}: the map says nothing about it.", goal)
        key, want = kv
    goal, values = _property(kb, s, key)
    if not values:
        said = {"color": "colour", "material": "material"}.get(key)
        if said:
            return Answer(frame, f"I don't know: the map has no {said} for {the}.", goal)
        return Answer(frame, f"I don't know whether {the} is {word}: the map says nothing about it.", goal)
    value, source = values[0]
    note = _source_note(source)
    said = _say_value(key, value)
    if str(value).lower() == want or (key == "color" and want == "gray" and value == "grey"):
        return Answer(frame, f"Yes, {the} is {said}{note}.", goal)
    return Answer(frame, f"No, {the} is {said}{note}.", goal)


def _attribute(kb: Any, frame: Frame) -> Answer:
    """what colour / material is X."""
    key = "color" if frame.name is FrameName.COLOR else "material"
    symbols = _symbols(kb, frame, "ENTITY")
    goal, values = _property(kb, symbols[0], key)
    if len(symbols) > 1:
        seen = {}
        for s in symbols:
            _, vs = _property(kb, s, key)
            if vs:
                seen.setdefault(_say_value(key, vs[0][0]), []).append(s)
        phrase = normalise_phrase(frame.get("ENTITY") or "")
        if len(seen) == 1 and sum(map(len, seen.values())) == len(symbols):
            return Answer(frame, f"The {phrase} are {next(iter(seen))}.", goal)
        if seen:
            return Answer(frame, "; ".join(f"{_listing([_the(kb, s) for s in ss])} {'is' if len(ss) == 1 else 'are'} {v}"
                                           for v, ss in seen.items()).capitalize() + ".", goal)
    the = _the(kb, symbols[0])
    if not values:
        if key == "color":
            return Answer(frame, f"I don't know what colour {the} is: nobody told me and the domain has no typical colour for it.", goal)
        return Answer(frame, f"I don't know what {the} is made of.", goal)
    value, source = values[0]
    if key == "material":
        return Answer(frame, f"{_cap(the)} is made of {_say_value(key, value)}{_source_note(source)}.", goal)
    return Answer(frame, f"{_cap(the)} is {_say_value(key, value)}{_source_note(source)}.", goal)


#: what the map keeps of a thing, said when asked for anything else
_NOT_KEPT = "the map keeps sizes, colours, materials and states, not that"
#: quantities people ask for that the map does not keep ("what is the weight of the sofa")
_UNKEPT = frozenset({"weight", "price", "cost", "age", "value", "temperature"})
#: the words of "how big is X" that ask for the whole size
_SIZE_WORDS = ("big", "large", "small", "size", "sized", "dimensions", "tiny", "huge")
_DIMENSIONS = {"tall": 2, "high": 2, "wide": 0, "long": 0, "deep": 1, "height": 2, "width": 0, "length": 0,
               "depth": 1}


def _dimension(kb: Any, frame: Frame) -> Answer:
    s = _symbol(kb, frame, "OBJECT")
    goal, values = _property(kb, s, "size")
    the = _the(kb, s)
    asked = (frame.get("DIMENSION") or "").lower().split()
    if asked == ["how", "much"]:
        # "how much does the fridge weigh / cost"
        verb = "weighs" if "weigh" in frame.text.lower() else "costs"
        return Answer(frame, f"I don't know how much {the} {verb}: {_NOT_KEPT}.", goal)
    if asked[-1:] and asked[-1] in _UNKEPT:
        # "what's the weight of the sofa": a quantity the map does not keep
        return Answer(frame, f"I don't know the {asked[-1]} of {the}: {_NOT_KEPT}.", goal)
    if asked[:1] == ["how"] and asked[1:] and asked[-1] not in _DIMENSIONS and asked[-1] not in _SIZE_WORDS:
        # "how heavy is the fridge": a quantity the map does not keep
        return Answer(frame, f"I don't know how {asked[-1]} {the} is: {_NOT_KEPT}.", goal)
    size = values[0][0] if values else None
    if not (isinstance(size, Compound) and size.arity == 3) and _is_area(kb, s) and floor_m2(kb, s) > 0:
        # a room: its floor in the cell map
        cells = term("aggregate_all", "count", term("cell", Var("_C"), Var("_B"), s, Var("_O"), Var("_D")), Var("N"))
        return Answer(frame, f"{_cap(the)} has about {floor_m2(kb, s):.0f} m² of floor (its cells in the cell map).",
                      cells)
    if not (isinstance(size, Compound) and size.arity == 3):
        return Answer(frame, f"I don't know how big {the} is.", goal)
    w, d, h = (float(v) for v in size.args)
    note = _source_note(values[0][1])
    which = next((_DIMENSIONS[a] for a in asked if a in _DIMENSIONS), None)
    if which is not None:
        word = {0: "wide", 1: "deep", 2: "high"}[which]
        return Answer(frame, f"{_cap(the)} is {(w, d, h)[which]:g} m {word}{note}.", goal)
    return Answer(frame, f"{_cap(the)} is {w:g} m wide, {d:g} m deep and {h:g} m high{note}.", goal)


def _superclasses(kb: Any, cls: str) -> list[str]:
    return [a["C"] for a in kb.query(term("subclass_of", cls, Var("C"))) if isinstance(a["C"], str)]


def _type(kb: Any, frame: Frame) -> Answer:
    phrase = frame.get("ITEM") or ""
    if _ROBOT_PLACE.match(phrase.strip()):
        return _robot_where(kb, frame)
    if normalise_phrase(PLACE_WORD.split(phrase, maxsplit=1)[0]) in _UNKEPT:
        # "what's the temperature in the kitchen?": a quantity the map does not keep, of a place
        return Answer(frame, f"I don't know {' '.join(phrase.split())}: {_NOT_KEPT}.")
    if normalise_phrase(phrase).split()[:1] in (["nearest"], ["closest"], ["biggest"], ["largest"], ["smallest"]):
        # "what is the closest room to you?", "the biggest room": which one it is, not what kind of thing
        s = _symbol(kb, frame, "ITEM")
        said = re.sub(r"\b(?:to|from) (?:you|yourself)$", "to me", normalise_phrase(phrase))
        return Answer(frame, f"The {said} is {_the(kb, s)}.", term("position", s, Var("Pose")))
    head = _AFTER_HEAD.sub("", phrase.strip())
    if _is_plural(phrase) and (_rooms_word(head) or _strip_parts(head) in _ANYTHING):
        # "what are the rooms?", "what are the things in the lab?": a listing, not a kind
        return _list(kb, replace(frame, elements=(("ENTITY", head), ("PLACE", phrase.strip()[len(head):].strip()))))
    generic = phrase.lower().split()[:1] in (["a"], ["an"])
    cls = class_of_phrase(kb, phrase) if generic else None
    if cls is not None:
        goal = term("subclass_of", cls, Var("Super"))
        supers = _superclasses(kb, cls)
        kinds = _listing([class_phrase(c) for c in supers]) if supers else "a class of its own"
        return Answer(frame, f"{_cap(_count(1, class_phrase(cls)))} is a kind of {kinds}.", goal)
    s = _symbol(kb, frame, "ITEM")
    goal = term("instance_of", s, Var("Class"))
    a = kb.query_one(goal)
    if a is None:
        return Answer(frame, f"I know {_the(kb, s)}, but not what kind of thing it is.", goal)
    c = a["Class"]
    supers = _superclasses(kb, c)
    kind = f", a kind of {_listing([class_phrase(x) for x in supers])}" if supers else ""
    return Answer(frame, f"{_cap(_the(kb, s))} is {_count(1, class_phrase(c))}{kind}.", goal)


def _categorization(kb: Any, frame: Frame) -> Answer:
    """is a desk a kind of table / is the plant a piece of furniture."""
    cat = _strip_parts(frame.get("CATEGORY") or "")
    cls = class_of_phrase(kb, cat)
    if cls is None:
        return Answer(frame, f"I don't know what {_count(1, cat or 'thing')} is, so I cannot tell.")
    phrase = frame.get("ITEM") or ""
    generic = phrase.lower().split()[:1] in (["a"], ["an"]) or not phrase.lower().startswith(("the ", "this", "that", "my"))
    item = class_of_phrase(kb, phrase) if generic else None
    said = _count(1, class_phrase(item)) if item else ""
    if item is None and _is_plural(phrase):
        # "are the stools a kind of seat?": asked of each of them
        things = _symbols(kb, frame, "ITEM")
        if len(things) > 1:
            goal = term("isa", things[0], cls)
            yes = all(kb.ask(term("isa", t, cls)) for t in things)
            every = "both" if len(things) == 2 else f"all {len(things)}"
            kinds = _count(2, class_phrase(cls)).split(" ", 1)[1]
            return Answer(frame, f"{'Yes' if yes else 'No'}, {every} {normalise_phrase(phrase)} are "
                                 f"{'' if yes else 'not '}{kinds}.", goal)
    if item is None:
        # "is the lamp an electronic device?" with two lamps: the same answer for both
        item = _one_class(kb, phrase)
        said = f"the {normalise_phrase(phrase)}" if item else said
    if item is None:
        item = _symbol(kb, frame, "ITEM")
        said = _the(kb, item)
    goal = term("isa", item, cls)
    yes = kb.ask(goal) and item != cls or item == cls
    return Answer(frame, f"{'Yes' if yes else 'No'}, {said} is {'' if yes else 'not '}{_count(1, class_phrase(cls))}.", goal)


def _one_class(kb: Any, phrase: str) -> str | None:
    """The class of every thing ``phrase`` names when they are several of one class, else None."""
    found = ground_phrase(kb, phrase).symbols
    classes = {str(_value(a["C"])) for s in found for a in kb.query(term("instance_of", s, Var("C")))}
    return classes.pop() if len(found) > 1 and len(classes) == 1 else None


def neighbours(kb: Any, area: str) -> list[tuple[str, str | None]]:
    """The areas beside ``area``, each with the door between them (``door_between/3``), or with
    None for an opening with no door tag: two areas whose topological nodes an edge joins
    directly (a world built without door tags has only these)."""
    out: list[tuple[str, str | None]] = []
    for a in kb.query(term("door_between", Var("D"), area, Var("B"))):
        out.append((a["B"], a["D"]))
    for a in kb.query(term("door_between", Var("D"), Var("B"), area)):
        out.append((a["B"], a["D"]))
    node_area = {a["N"]: a["A"] for a in kb.query(term("topo_node", Var("N"), Var("_K"), Var("_P"), Var("A")))
                 if isinstance(a["A"], str)}
    through_doors = {r for r, _ in out}
    for a in kb.query(term("topo_edge", Var("X"), Var("Y"), Var("_B"))):
        other = node_area.get(a["Y"])
        if node_area.get(a["X"]) == area and other and other != area and other not in through_doors \
                and _is_area(kb, other) and not any(r == other for r, _ in out):
            out.append((other, None))
    return out


def _joined_by(kb: Any, doors: list[str | None]) -> str:
    """"through the door between the corridor and the lab", or "through an opening" (no door tag)."""
    named = [_the(kb, d) for d in doors if d]
    return f"through {_listing(named)}" if named else "through an opening (no door tagged between them)"


def _adjacency(kb: Any, frame: Frame) -> Answer:
    s = _symbol(kb, frame, "GROUND")
    area = _area_of(kb, s) or s
    goal = Compound(";", (term("door_between", Var("Door"), area, Var("Room")),
                          term("door_between", Var("Door"), Var("Room"), area)))
    near = neighbours(kb, area)
    if frame.get("FIGURE") and frame.lexical_unit in ("is", "are"):  # "is the corridor connected to the lab?"
        other = _symbol(kb, frame, "FIGURE")
        other = _area_of(kb, other) or other
        if not _is_area(kb, other) or not _is_area(kb, area):
            raise _Cannot(f"I know which rooms connect to each other, not whether {_the(kb, other)} "
                          f"is next to {_the(kb, area)}: ask 'is {_the(kb, other)} near {_the(kb, area)}?'.")
        doors = [d for r, d in near if r == other]
        if doors:
            return Answer(frame, f"Yes, {_the(kb, other)} connects to {_the(kb, area)} {_joined_by(kb, doors)}.", goal)
        said = f"; {_the(kb, area)} connects to {_listing([_the(kb, r) for r, _ in near])}" if near else ""
        return Answer(frame, f"No, no door or opening joins {_the(kb, other)} and {_the(kb, area)}{said}.", goal)
    if not near:
        return Answer(frame, f"No room connects to {_the(kb, area)} as far as I know.", goal)
    return Answer(frame, f"{_cap(_the(kb, area))} connects to {_listing([_the(kb, r) for r, _ in near])}.", goal)


def _route(kb: Any, frame: Frame, routes: Router | None, target: str, source: str | None) -> Any:
    if routes is None:
        raise _Cannot("I cannot plan a route in this world: it has no metric map.")
    try:
        return routes(source, target)
    except SemmapError as exc:
        raise _Cannot(f"I cannot find a way to {_the(kb, target)}: {exc}.") from None


class _Cannot(Exception):
    """A question the KB cannot answer: the message says what is missing."""


def _source(kb: Any, frame: Frame) -> str | None:
    src = normalise_phrase(frame.get("SOURCE") or "")
    if src in ("", "here", "you", "me", "us", "robot"):
        return None
    return _symbol(kb, frame, "SOURCE")


def _distance(kb: Any, frame: Frame, routes: Router | None) -> Answer:
    goal_words = normalise_phrase(frame.get("GOAL") or "")
    if (goal_words in _ROBOT or goal_words in _SPEAKER) and frame.get("SOURCE"):
        # "how far are you from the front door": the robot's distance to the place
        if goal_words in _SPEAKER:  # "how far am I from the kitchen": said from the robot, who cannot see people
            said = _distance(kb, replace(frame, elements=(("GOAL", frame.get("SOURCE") or ""),)), routes)
            return replace(said, reply=f"I don't know where you are; {said.reply[:1].lower()}{said.reply[1:]}")
        frame = replace(frame, elements=(("GOAL", frame.get("SOURCE") or ""),))
    target = _symbol(kb, frame, "GOAL")
    source = _source(kb, frame)
    goal = _and(term("robot_pose", Var("From")) if source is None else term("position", source, Var("From")),
                term("position", target, Var("To")))
    route = _route(kb, frame, routes, target, source)
    start = "me" if source is None else _the(kb, source)
    if frame.lexical_unit == "how long":  # "how long does it take to get to the lab?"
        seconds = route.length / DRIVE_SPEED_MS
        return Answer(frame, f"About {_duration(seconds)}: {_the(kb, target)} is {route.length:.1f} m from {start} "
                             f"along the route I would take, at my {DRIVE_SPEED_MS:g} m/s.", goal)
    return Answer(frame, f"{_cap(_the(kb, target))} is {route.length:.1f} m from {start} along the route I would take.",
                  goal)


def _duration(seconds: float) -> str:
    """"40 seconds", "2 minutes", "1 minute 30 seconds"."""
    s = int(round(seconds))
    if s < 60:
        return f"{s} second{'s' if s != 1 else ''}"
    m, s = divmod(s, 60)
    tail = f" {s} second{'s' if s != 1 else ''}" if s else ""
    return f"{m} minute{'s' if m != 1 else ''}{tail}"


def _way(kb: Any, frame: Frame, routes: Router | None) -> Answer:
    target = _symbol(kb, frame, "GOAL")
    source = _source(kb, frame)  # "how do i get to the kitchen from the lab": None, from the robot
    goal = _and(term("robot_pose", Var("From")) if source is None else term("position", source, Var("From")),
                term("position", target, Var("To")))
    route = _route(kb, frame, routes, target, source)
    xy = _robot_pose(kb)
    start_area = (_area_at(kb, *xy) if xy else None) if source is None else _area_of(kb, source)
    here = start_area
    steps = []
    for w in route.waypoints:
        b = str(w.behaviour)
        if b.startswith("cross_door(") and b.endswith(")"):
            door = b[len("cross_door("):-1]
            rooms = [r for r, d in neighbours(kb, here) if d == door] if here else []
            nxt = rooms[0] if rooms else None
            steps.append(f"through {_the(kb, door)}" + (f" into {_the(kb, nxt)}" if nxt else ""))
            here = nxt or here
    start = f"From {_the(kb, start_area)}" if start_area else "From here"
    if not steps:
        return Answer(frame, f"{start}, {_the(kb, target)} is {route.length:.1f} m away with no door on the way.", goal)
    return Answer(frame, f"{start} go {', then '.join(steps)}: {route.length:.1f} m to {_the(kb, target)}.", goal)


# ----- stated facts -----------------------------------------------------------------

def _fact_value(frame: Frame) -> tuple[str, str] | None:
    if frame.name is FrameName.COLOR:
        word = (frame.get("COLOR") or "").lower()
        return ("color", "grey" if word == "gray" else word) if word in COLOURS else None
    if frame.name is FrameName.SUBSTANCE:
        words = normalise_phrase(frame.get("SUBSTANCE") or "")
        return ("material", MATERIALS.get(words, words.replace(" ", "_"))) if words else None
    return _state_word(frame.get("STATE") or "")


def _state(kb: Any, frame: Frame) -> Answer:
    """A stated fact: the thing's property changed in one journaled transaction, the old value kept."""
    kv = _fact_value(frame)
    if kv is None:
        return Answer(frame, f"I don't know how to note that {normalise_phrase(frame.get('ENTITY') or 'it')} is "
                             f"{frame.get('STATE') or 'so'}: I keep states such as open, closed, on or off, "
                             "colours and materials.")
    symbols = _symbols(kb, frame, "ENTITY")
    if len(symbols) > 1:
        # "the armchairs are blue now": each of them
        said = [_state_one(kb, frame, s, kv) for s in symbols]
        every = "both" if len(symbols) == 2 else f"all {len(symbols)}"
        phrase, value = normalise_phrase(frame.get("ENTITY") or ""), _say_value(*kv)
        if all(a.changed for a in said):
            reply = f"Thanks, noted: {every} {phrase} are {value} now."
        elif not any(a.changed for a in said) and all(a.reply.startswith("I know:") for a in said):
            reply = f"I know: {every} {phrase} are {value} already."
        else:
            reply = " ".join(a.reply for a in said)
        return Answer(frame, reply, said[0].goal, changed=any(a.changed for a in said))
    return _state_one(kb, frame, symbols[0], kv)


def _state_one(kb: Any, frame: Frame, s: str, kv: tuple[str, str]) -> Answer:
    """The stated fact ``kv`` (key, value) noted for the one thing ``s``."""
    key, value = kv
    the = _the(kb, s)
    row = kb.query_one(term("object", s, Var("Pose"), Var("Props")))
    goal = term("object", s, Var("Pose"), Var("Props"))
    if row is None:
        return Answer(frame, f"{_cap(the)} is a place, not a thing: I keep states of things only.", goal)
    _, old = _property(kb, s, key)
    props = [p for p in (row["Props"] if isinstance(row["Props"], list) else [])]
    own = [p for p in props if isinstance(p, Compound) and p.functor == "-" and p.args[0] == key]
    if own and str(_value(own[0].args[1])) == value:
        return Answer(frame, f"I know: {the} is {_say_value(key, value)} already.", goal)
    if getattr(kb, "readonly", False):
        return Answer(frame, f"I cannot note that {the} is {_say_value(key, value)}: this world is open read-only.",
                      goal)
    new = [p for p in props if p not in own] + [term("-", key, value)]
    with kb.transaction():
        kb.retract(term("object", s, row["Pose"], props))
        kb.assert_(term("object", s, row["Pose"], new))
        if old:
            kb.assert_(term("object_history", s, term("-", key, old[0][0]), round(time.time(), 3)))
    was = f" (it was {_say_value(key, old[0][0])})" if old and str(old[0][0]) != value else ""
    return Answer(frame, f"Thanks, noted: {the} is {_say_value(key, value)} now{was}.", goal, changed=True)


# ----- the entry points ---------------------------------------------------------------

def answer(kb: Any, frame: Frame, *, routes: Router | None = None) -> Answer:
    """Answer one question frame from the KB, or note one stated fact (see the module doc).

    Args:
        kb: the open world (:class:`kb.store.WorldKB`).
        frame: a frame for which :func:`about_the_map` is True.
        routes: plans a route (``routes(source, target)``, source None: from the robot), for
            "how far" and "the way to"; None in a world without a metric map.

    Never raises for a bad or unknown name: the answer then asks back
    (:attr:`Answer.asks`) or says what the robot does not know.  The things the
    elements named are the answer's :attr:`Answer.referents`.
    """
    return _noting_referents(_answer, kb, frame, routes)


def _noting_referents(how: Callable[..., Answer], *args: Any) -> Answer:
    """``how(*args)`` with the things its elements grounded as the answer's referents."""
    grounded: list[Referent] = []
    token = _GROUNDED.set(grounded)
    try:
        said = how(*args)
    finally:
        _GROUNDED.reset(token)
    return replace(said, referents=tuple(grounded)) if grounded and not said.asks else said


def _either(said: Answer) -> Answer:
    """"is the window open or closed?": the value said, without the yes or no."""
    m = re.match(r"^(?:Yes|No), (.*)$", said.reply)
    return replace(said, reply=_cap(m.group(1))) if m else said


def _asks_value(said: str | None) -> bool:
    """True when a COLOR / SUBSTANCE element asks for the value ("what colour", "the colour",
    "what material"), False when it offers one ("red", "wood": a yes/no question)."""
    words = normalise_phrase(said or "").split()
    low = (said or "").lower().split()
    return low[:1] in (["what"], ["which"], ["whats"]) or bool(words) and attribute_of(words[-1]) is not None \
        or words[-1:] == ["material"]


def _answer(kb: Any, frame: Frame, routes: Router | None) -> Answer:
    how = _state if not frame.question else _ANSWERS.get(frame.name)
    if how is None:
        return Answer(frame, f"I cannot answer a {frame.name.value.lower()} question yet.")
    try:
        return how(kb, frame) if how is _state else how(kb, frame, routes)
    except _Ask as ask:
        g = ask.grounding
        return Answer(frame, g.question or "Which one do you mean?", g.goal, g)
    except _Cannot as exc:
        return Answer(frame, str(exc))
    except SemmapError as exc:  # the KB refused a goal (a world being changed meanwhile, ...)
        return Answer(frame, f"Sorry, I could not look that up: {exc}".replace("\n", " "))


_ANSWERS: dict[FrameName, Callable[[Any, Frame, Router | None], Answer]] = {
    FrameName.LOCATING: _locating,
    FrameName.BEING_LOCATED: lambda kb, f, r: _is_it_there(kb, f) if f.lexical_unit in ("is", "are", "am")
    else _being_located(kb, f),
    FrameName.EXISTENCE: lambda kb, f, r: _existence(kb, f),
    FrameName.QUANTITY: lambda kb, f, r: _quantity(kb, f),
    FrameName.STATE_OF_ENTITY: lambda kb, f, r: _either(_yes_no(kb, f, r)) if f.lexical_unit == "or"
    else _state_question(kb, f, r),
    FrameName.COLOR: lambda kb, f, r: _attribute(kb, f) if _asks_value(f.get("COLOR")) else _yes_no(kb, f),
    FrameName.SUBSTANCE: lambda kb, f, r: _attribute(kb, f) if _asks_value(f.get("SUBSTANCE")) else _yes_no(kb, f),
    FrameName.DIMENSION: lambda kb, f, r: _dimension(kb, f),
    FrameName.TYPE: lambda kb, f, r: _type(kb, f),
    FrameName.CATEGORIZATION: lambda kb, f, r: _categorization(kb, f),
    FrameName.ADJACENCY: lambda kb, f, r: _adjacency(kb, f),
    FrameName.DISTANCE: _distance,
    FrameName.MOTION: _way,
}


# ----- the goal from the words alone (semmap parse --json: no world) -------------------

def _guess_symbol(phrase: str) -> str:
    words = normalise_phrase(phrase).split()
    return (words[0] + "".join(w[:1].upper() + w[1:] for w in words[1:])) if words else "_"


def _guess_class(phrase: str) -> str:
    words = _singular(_strip_parts(phrase)).split()
    return "".join(w[:1].upper() + w[1:] for w in words) or "_"


def goal_of(frame: Frame) -> Compound | None:
    """The Prolog goal a question or fact asks, written from its words alone (no world).

    Names are spelt as the KB spells them by convention (``phd room`` -> ``phdRoom``,
    ``desks`` -> ``'Desk'``); in a world the answer grounds them through ``label/2``
    first, so ``semmap run --json`` shows the goal actually run.
    """
    if not about_the_map(frame):
        return None
    n = frame.name
    g = frame.get
    if not frame.question:
        kv = _fact_value(frame)
        return term("property", _guess_symbol(g("ENTITY") or ""), kv[0] if kv else Var("Key"), kv[1] if kv else Var("V"))
    if n is FrameName.LOCATING:
        phrase = g("SOUGHT_ENTITY") or ""
        if normalise_phrase(phrase) in _ROBOT or phrase.lower() in _ROBOT:
            return term("robot_pose", Var("Pose"))
        return term("located_in", _guess_symbol(phrase), Var("Area"))
    if n is FrameName.BEING_LOCATED:
        return term("findall", Var("X"), term("located_in", Var("X"), _guess_symbol(g("LOCATION") or "")), Var("L"))
    if n in (FrameName.QUANTITY, FrameName.EXISTENCE):
        phrase = g("INDIVIDUALS") or g("ENTITY") or ""
        place = g("LOCATION") or g("PLACE")
        area = _guess_symbol(place) if place and normalise_phrase(place) not in _EVERYWHERE else None
        if _rooms_word(phrase):
            return _area_goal(None)
        return _count_goal(_guess_class(phrase), area)
    if n in (FrameName.STATE_OF_ENTITY, FrameName.COLOR, FrameName.SUBSTANCE):
        key = {FrameName.COLOR: "color", FrameName.SUBSTANCE: "material"}.get(n)
        if key is None:
            kv = _state_word(g("STATE") or "")
            key = kv[0] if kv else Var("Key")
        return term("property_source", _guess_symbol(g("ENTITY") or ""), key, Var("V"), Var("Source"))
    if n is FrameName.DIMENSION:
        return term("property_source", _guess_symbol(g("OBJECT") or ""), "size", Var("V"), Var("Source"))
    if n is FrameName.TYPE:
        return term("instance_of", _guess_symbol(g("ITEM") or ""), Var("Class"))
    if n is FrameName.CATEGORIZATION:
        return term("isa", _guess_symbol(g("ITEM") or ""), _guess_class(g("CATEGORY") or ""))
    if n is FrameName.ADJACENCY:
        area = _guess_symbol(g("GROUND") or "")
        return Compound(";", (term("door_between", Var("Door"), area, Var("Room")),
                              term("door_between", Var("Door"), Var("Room"), area)))
    if n in (FrameName.DISTANCE, FrameName.MOTION):
        return _and(term("robot_pose", Var("From")), term("position", _guess_symbol(g("GOAL") or ""), Var("To")))
    return None
