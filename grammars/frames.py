"""FrameNet frames: the values the grammars produce, and the Transformers that build them.

A parse gives one or more :class:`Frame` values ("go to the kitchen and take
the glass" is two).  Frame and element names are FrameNet's in upper case, so
they compare directly with the HuRIC corpus; an element's span is the user's
own text, preposition included (GOAL "to the phd room").

Examples:
    >>> f = Frame(FrameName.MOTION, (("GOAL", "to the phd room"),), "go", "go to the phd room")
    >>> f.get("GOAL")
    'to the phd room'
    >>> f.to_json()
    {'frame': 'MOTION', 'lexical_unit': 'go', 'elements': {'GOAL': 'to the phd room'}}
"""

from __future__ import annotations

import enum
import re
from dataclasses import dataclass, field
from typing import Any, Callable, Iterable

from lark import Token, Transformer, Tree, v_args

from grammars.vocabulary import COLOURS, MATERIALS, PERSON_WORDS, ROOM_WORDS, STATES, attribute_of
from kb.errors import SemmapError

__all__ = [
    "ParseError",
    "FrameName",
    "Frame",
    "Frames",
    "ROBOT_FRAMES",
    "head_word",
    "FrameBuilder",
    "MotionFrames",
    "CategorizationFrames",
    "ConfirmationFrames",
    "QuestionFrames",
    "QUESTION_FRAMES",
]


class ParseError(SemmapError):
    """Text that no grammar set accepts.

    Attributes:
        text: the text that was parsed.
        position: the character offset where parsing failed (None if unknown).
    """

    def __init__(self, message: str, text: str = "", position: int | None = None):
        self.text = text
        self.position = position
        super().__init__(message)


class FrameName(enum.Enum):
    """The frames the grammars recognise (FrameNet names, upper case)."""

    MOTION = "MOTION"  #: go to the phd room
    COTHEME = "COTHEME"  #: follow me
    CHANGE_DIRECTION = "CHANGE_DIRECTION"  #: turn left / turn around
    HOME = "HOME"  #: go home
    STOP = "STOP"  #: stop
    RESUME = "RESUME"  #: go on
    INSPECTING = "INSPECTING"  #: check whether the window in the corridor is open
    LOCATING = "LOCATING"  #: find the printer
    ARRIVING = "ARRIVING"  #: enter the kitchen
    CATEGORIZATION = "CATEGORIZATION"  #: this is the emergency door (HuRIC Being_in_category)
    BEING_LOCATED = "BEING_LOCATED"  #: the printer is in the lab
    CONFIRMATION = "CONFIRMATION"  #: yes / no, it is in the lab
    BRINGING = "BRINGING"  #: bring me the book (manipulation: recognised, not executed)
    TAKING = "TAKING"  #: take the glass
    PLACING = "PLACING"  #: put the mug on the table
    CLOSURE = "CLOSURE"  #: open the cabinet
    CHANGE_OPERATIONAL_STATE = "CHANGE_OPERATIONAL_STATE"  #: turn on the tv
    GIVING = "GIVING"  #: give me the towel
    RELEASING = "RELEASING"  #: drop the vase
    ATTACHING = "ATTACHING"  #: connect to the pc
    PERCEPTION_ACTIVE = "PERCEPTION_ACTIVE"  #: look at me
    MANIPULATION = "MANIPULATION"  #: squeeze the ball, rub the table (FrameNet Manipulation)
    # questions and facts about the map (the question set; statements of the categorization set)
    EXISTENCE = "EXISTENCE"  #: is there a printer? which rooms are there?
    QUANTITY = "QUANTITY"  #: how many desks are there?
    STATE_OF_ENTITY = "STATE_OF_ENTITY"  #: is the window open? / the heater is on
    COLOR = "COLOR"  #: what colour is the sofa? / the chair is green
    SUBSTANCE = "SUBSTANCE"  #: what is the cabinet made of? / the cabinet is made of wood
    DIMENSION = "DIMENSION"  #: how big is the table?
    TYPE = "TYPE"  #: what kind of thing is the whiteboard?
    DISTANCE = "DISTANCE"  #: how far is the lab? (not a FrameNet frame: see docs/language.md)
    ADJACENCY = "ADJACENCY"  #: which rooms are connected to the corridor?


#: Frames a wheeled base carries out (DESIGN.md's first language table).
ROBOT_FRAMES = frozenset({
    FrameName.MOTION, FrameName.COTHEME, FrameName.CHANGE_DIRECTION, FrameName.HOME,
    FrameName.STOP, FrameName.RESUME, FrameName.INSPECTING, FrameName.LOCATING,
    FrameName.ARRIVING, FrameName.CATEGORIZATION, FrameName.BEING_LOCATED,
    FrameName.CONFIRMATION,
})

#: Frames only a question or a statement of a fact gives (never a command).
QUESTION_FRAMES = frozenset({
    FrameName.EXISTENCE, FrameName.QUANTITY, FrameName.STATE_OF_ENTITY, FrameName.COLOR,
    FrameName.SUBSTANCE, FrameName.DIMENSION, FrameName.TYPE, FrameName.DISTANCE, FrameName.ADJACENCY,
})


@dataclass(frozen=True)
class Frame:
    """One frame of a command.

    Attributes:
        name: the frame.
        elements: ``(ELEMENT, span)`` pairs in the order they were said.
        lexical_unit: the word(s) that evoked the frame ("go", "pick up").
        text: the whole utterance the frame came from.
        proposed: True for a frame the fallback guessed (no grammar accepted
            the utterance): the robot asks the user to confirm it before acting.
        question: True for a frame the user asks about ("where is the printer?"):
            the robot answers it from the KB, never acts on it or takes it for a fact.
    """

    name: FrameName
    elements: tuple[tuple[str, str], ...] = ()
    lexical_unit: str = ""
    text: str = ""
    proposed: bool = False
    question: bool = False

    def __post_init__(self) -> None:
        if not isinstance(self.name, FrameName):
            object.__setattr__(self, "name", FrameName(self.name))
        if isinstance(self.elements, dict):
            object.__setattr__(self, "elements", tuple(self.elements.items()))
        else:
            object.__setattr__(self, "elements", tuple((str(k), str(v)) for k, v in self.elements))

    def get(self, element: str, default: str | None = None) -> str | None:
        """The span of ``element`` (first one if repeated), or ``default``."""
        for name, span in self.elements:
            if name == element:
                return span
        return default

    @property
    def element_names(self) -> tuple[str, ...]:
        return tuple(name for name, _ in self.elements)

    def to_json(self) -> dict[str, Any]:
        """The JSON form: ``{"frame", "lexical_unit", "elements"}``, plus ``"proposed": true``
        for a fallback proposal."""
        out: dict[str, Any] = {
            "frame": self.name.value,
            "lexical_unit": self.lexical_unit,
            "elements": dict(self.elements),
        }
        if self.proposed:
            out["proposed"] = True
        if self.question:
            out["question"] = True
        return out


class Frames(list):
    """The frames of an utterance (a list), and what it said that no frame covers.

    Attributes:
        unknown: the later commands whose verb no frame has, in the user's words
            ("go to the hall and clean the mirror" -> ``("clean the mirror",)``):
            they give no frame (HuRIC leaves them unannotated), and the robot says
            it does not know how to do them.
    """

    def __init__(self, frames: Iterable[Frame] = (), unknown: Iterable[str] = ()):
        super().__init__(frames)
        self.unknown: tuple[str, ...] = tuple(unknown)


# ----- the transformers ------------------------------------------------------

@dataclass
class _Element:
    name: str
    start: int
    end: int
    nested: list = field(default_factory=list)


@dataclass
class _Lu:
    start: int
    end: int


@dataclass
class _Unknown:
    start: int
    end: int


@dataclass
class _Copula:
    start: int
    end: int


#: rule name -> element name, where they differ from the upper-cased rule name
_ELEMENT_RULES = {
    "goal": "GOAL", "path": "PATH", "source": "SOURCE", "direction": "DIRECTION",
    "turn_direction": "DIRECTION", "manner": "MANNER", "distance": "DISTANCE",
    "cotheme_element": "COTHEME", "angle": "ANGLE", "ground": "GROUND",
    "desired_state": "DESIRED_STATE", "sought_entity": "SOUGHT_ENTITY", "theme": "THEME",
    "beneficiary": "BENEFICIARY", "area": "AREA", "closure_object": "CLOSURE_OBJECT",
    "operational_state": "OPERATIONAL_STATE", "device": "DEVICE", "recipient": "RECIPIENT",
    "phenomenon": "PHENOMENON", "location": "LOCATION", "subject": "SUBJECT",
    "category": "CATEGORY", "answer": "ANSWER", "state_word": "STATE_WORD",
    "rel_pron": "REL_PRON", "unwanted_entity": "UNWANTED_ENTITY", "reason": "REASON",
    "search_object": "SEARCH_OBJECT", "let_us": "LET_US",
    "entity": "ENTITY", "place": "PLACE", "individuals": "INDIVIDUALS", "item": "ITEM", "wh": "WH",
    "state": "STATE", "substance": "SUBSTANCE", "dimension": "DIMENSION", "figure": "FIGURE",
    "locus": "LOCUS",
}

#: head words of a CONTAINER_PORTAL (closed by closing it) rather than a CONTAINING_OBJECT
_PORTALS = frozenset(
    "door doors window windows curtain curtains blind blinds shutter shutters gate gates "
    "lid hatch shade shades drape drapes it".split()
)

#: words after which a noun phrase's head has been said: "the door | on the right"
_HEAD_END = frozenset(
    "in on at near inside behind under beside between above below beneath next close nearest "
    "outside opposite by with of that which who where to from for and or".split()
)

#: nouns naming a person: "to the person in the hall" is who receives, not where to
_PERSON_NOUNS = frozenset(
    "person people man men woman women guy guys lady ladies boy boys girl girls child children kid kids "
    "baby mother father mom mum dad mommy daddy sister brother son daughter wife husband friend friends "
    "guest guests visitor visitors grandma grandpa grandmother grandfather aunt uncle boss colleague "
    "customer owner doctor nurse teacher me us him her them".split()
)

_SPACE = re.compile(r"\s+")
#: a hesitation inside a span ("the uh kitchen"): the grammars ignore it (common.lark's FILLER)
_FILLER = re.compile(r"(?<![\w'-])(?:u+m+|u+h+m*|e+r+m*)(?![\w'-])", re.IGNORECASE)

#: places said with no determiner ("go to kitchen"): a bare word after "to" that is none of
#: these is taken for a person's name ("take the screwdriver to daniele")
_BARE_PLACES = frozenset(
    "kitchen bathroom bedroom hall hallway corridor office lab laboratory garage garden basement "
    "attic balcony upstairs downstairs lobby entrance studio library toilet pantry terrace cellar "
    "reception home bed work school class church town outside inside there here it them".split()
)


def _is_name(words: list[str]) -> bool:
    """True for one bare word that names no place: "daniele", not "kitchen" or "room"."""
    return (len(words) == 1 and words[0].isalpha() and words[0].lower() not in _BARE_PLACES
            and not words[0].lower().endswith("room"))


def head_word(phrase: str) -> str:
    """The head noun of a phrase: its last word before a modifier.

    Examples:
        >>> head_word("the door on the right")
        'door'
        >>> head_word("the person in the living room")
        'person'
    """
    head = ""
    for word in phrase.lower().split():
        if word in _HEAD_END and head:
            break
        head = word
    return head


def _norm(text: str) -> str:
    return _SPACE.sub(" ", text.strip())


class FrameBuilder(Transformer):
    """Shared part of the per-grammar Transformers: spans, lexical units, elements.

    Every element rule becomes its span in the original text (so the user's
    own words and casing are kept); the rules named ``*_lu`` give the lexical
    unit; a frame rule gathers the elements below it.  Subclasses add one
    method per frame of their grammar.
    """

    def __init__(self, text: str, offsets: list[int] | None = None):
        super().__init__(visit_tokens=False)
        self.text = text
        # positions in the parsed text -> positions in ``text`` (see grammars.parser.split_clitics)
        self.offsets = offsets

    # -- helpers
    def span(self, start: int, end: int) -> str:
        if self.offsets is not None:
            start, end = self.offsets[start], self.offsets[end]
        return _norm(_FILLER.sub("", self.text[start:end]))

    def __default__(self, data: str, children: list, meta: Any) -> Any:
        name = data.rsplit("__", 1)[-1]
        if name.endswith("_lu"):
            return _Lu(meta.start_pos, meta.end_pos)
        if name == "copula" or name == "there_be":
            return _Copula(meta.start_pos, meta.end_pos)
        if name in _ELEMENT_RULES:
            nested = [f for f in _flatten(children) if isinstance(f, Frame)]
            return _Element(_ELEMENT_RULES[name], meta.start_pos, meta.end_pos, nested)
        return Tree(data, children, meta)

    def copula_frame(self, name: FrameName, children: list, subject: str) -> list[Frame]:
        """A statement frame ("X is Y"): its SUBJECT renamed, the copula its lexical unit."""
        cop = next((p for p in _flatten(children) if isinstance(p, _Copula)), None)
        frames = self.frame(name, children, {"SUBJECT": subject})
        head = frames[0]
        frames[0] = Frame(head.name, head.elements,
                          self.span(cop.start, cop.end).lower() if cop else "", self.text)
        return frames

    def frame(self, name: FrameName, children: list, rename: dict | None = None) -> list[Frame]:
        """One frame from a rule's children, followed by the frames nested in its elements."""
        parts = list(_flatten(children))
        # the frame's own verb is said last: "go and check the window" is evoked by "check"
        lu = next((p for p in reversed(parts) if isinstance(p, _Lu)), None)
        elements = []
        nested: list[Frame] = []
        last: tuple[str, int] | None = None  # (element, start) of the element just added
        for p in parts:
            if isinstance(p, _Element):
                el = (rename or {}).get(p.name, p.name)
                if el and last is not None and last[0] == el and elements:
                    # "to the bathroom to the cupboard": one GOAL said in two phrases
                    elements[-1] = (el, self.span(last[1], p.end))
                elif el:
                    elements.append((el, self.span(p.start, p.end)))
                    last = (el, p.start)
                nested.extend(p.nested)
            elif isinstance(p, Frame):
                nested.append(p)
        lexical = self.span(lu.start, lu.end).lower() if lu else ""
        return [Frame(name, tuple(elements), lexical, self.text), *nested]

    def start(self, children: list) -> list[Frame]:
        return [f for f in _flatten(children) if isinstance(f, Frame)]

    # shared by every set: common.lark's frames
    def rel_located(self, children: list) -> Frame:
        parts = list(_flatten(children))
        cop = next(p for p in parts if isinstance(p, _Copula))
        theme = next(p for p in parts if isinstance(p, _Element) and p.name == "REL_PRON")
        loc = next(p for p in parts if isinstance(p, _Element) and p.name == "LOCATION")
        return Frame(FrameName.BEING_LOCATED,
                     (("THEME", self.span(theme.start, theme.end)),
                      ("LOCATION", self.span(loc.start, loc.end))),
                     self.span(cop.start, cop.end).lower(), self.text)

    def being_located(self, children: list) -> list[Frame]:
        return self.copula_frame(FrameName.BEING_LOCATED, children, "THEME")

    being_there = being_located


def _flatten(items: Iterable) -> Iterable:
    for item in items:
        if isinstance(item, (list, tuple)):
            yield from _flatten(item)
        elif isinstance(item, Tree):
            yield from _flatten(item.children)
        elif isinstance(item, Token):
            continue
        else:
            yield item


def _renamed(frame: Frame, name_of: Callable[[str, str], str], name: FrameName | None = None) -> Frame:
    """``frame`` with each element renamed by ``name_of(element, span)`` (and the frame by ``name``)."""
    return Frame(name or frame.name, tuple((name_of(n, span), span) for n, span in frame.elements),
                 frame.lexical_unit, frame.text)


#: a relative clause in a span: "the closet | that is in the bedroom"
_RELATIVE_CLAUSE = re.compile(r"\s+(?:that|which|who)\s+(?:is|are|'s|was|were)\b.*$", re.IGNORECASE)


def _cut_relative(frames: list[Frame], element: str) -> list[Frame]:
    """``frames`` whose head frame's ``element`` stops before its relative clause.

    HuRIC (and FrameNet) annotate the device of CHANGE_OPERATIONAL_STATE and the ground
    of INSPECTING without the clause ("inspect the closet | that is in the bedroom"),
    which is a BEING_LOCATED frame of its own; the themes of BRINGING, TAKING and
    LOCATING keep it.
    """
    head = frames[0]
    cut = tuple((n, _RELATIVE_CLAUSE.sub("", span) if n == element else span) for n, span in head.elements)
    frames[0] = Frame(head.name, cut, head.lexical_unit, head.text)
    return frames


#: where a noun phrase's place phrases begin: "the box | on the table | on the couch"
_PLACE_PHRASE = re.compile(r"\s+(?=(?:on|onto|near|next\s+to|in|at|inside|under|behind|beside|from)\s)",
                           re.IGNORECASE)
#: a place phrase that says where a thing goes once an "on" phrase has said where it lies
_GOAL_AFTER_ON = re.compile(r"^(?:on|onto|near|next\s+to)\s", re.IGNORECASE)


def _taken_somewhere(frames: list[Frame]) -> list[Frame]:
    """"take the box on the table on the couch": BRINGING, GOAL "on the couch".

    A thing lies on one surface, so a second place phrase after an "on" phrase
    ("on the couch", "near the wine glass") cannot say where it is: it says where
    it goes, and "take" is then BRINGING (as FrameNet and HuRIC annotate it).  The
    THEME stops before a relative clause ("the laptop | that is on the table"),
    whose BEING_LOCATED keeps only the first phrase.  "on the table in the living
    room" stays TAKING: a room holds the table.
    """
    head = frames[0]
    theme = head.get("THEME") or ""
    parts = _PLACE_PHRASE.split(theme)
    if head.lexical_unit != "take" or head.get("SOURCE") or len(parts) < 3 \
            or not parts[-2].lower().startswith("on ") or not _GOAL_AFTER_ON.match(parts[-1]):
        return frames
    goal = parts[-1]
    kept = _RELATIVE_CLAUSE.sub("", theme[: len(theme) - len(goal)].rstrip())
    nested = [Frame(f.name, tuple((n, sp[: -len(goal)].rstrip() if n == "LOCATION" and sp.endswith(" " + goal)
                                   else sp) for n, sp in f.elements), f.lexical_unit, f.text)
              if f.name is FrameName.BEING_LOCATED else f for f in frames[1:]]
    return [Frame(FrameName.BRINGING, (("THEME", kept), ("GOAL", goal)), head.lexical_unit, head.text), *nested]


def _frame_method(name: FrameName, rename: dict | None = None):
    def method(self: FrameBuilder, children: list) -> list[Frame]:
        return self.frame(name, children, rename)
    method.__name__ = name.value.lower()
    method.__doc__ = f"A {name.value} frame."
    return method


class MotionFrames(FrameBuilder):
    """Transformer of the motion grammar set (motion.lark + manipulation.lark)."""

    motion = _frame_method(FrameName.MOTION)
    motion_elided = _frame_method(FrameName.MOTION)
    home = _frame_method(FrameName.HOME)
    stop = _frame_method(FrameName.STOP)
    resume = _frame_method(FrameName.RESUME)
    cotheme = _frame_method(FrameName.COTHEME)
    change_direction = _frame_method(FrameName.CHANGE_DIRECTION)
    arriving = _frame_method(FrameName.ARRIVING)
    def bringing(self, children: list) -> list[Frame]:
        """A BRINGING frame; "to the person ..." is its BENEFICIARY, not its GOAL."""
        frames = self.frame(FrameName.BRINGING, children)
        has_beneficiary = "BENEFICIARY" in frames[0].element_names

        def name_of(n: str, span: str) -> str:
            words = span.split()
            if (n == "GOAL" and not has_beneficiary and len(words) > 1 and words[0].lower() == "to"
                    and (head_word(" ".join(words[1:])) in _PERSON_NOUNS or _is_name(words[1:]))):
                return "BENEFICIARY"
            return n
        frames[0] = _renamed(frames[0], name_of)
        return frames
    def taking(self, children: list) -> list[Frame]:
        """A TAKING frame, or BRINGING for "take X on Y on Z" (see :func:`_taken_somewhere`)."""
        return _taken_somewhere(self.frame(FrameName.TAKING, children))
    def placing(self, children: list) -> list[Frame]:
        """A PLACING frame, or CHANGE_OPERATIONAL_STATE for "put the tv on"."""
        frames = self.frame(FrameName.PLACING, children)
        head = frames[0]
        if "OPERATIONAL_STATE" in head.element_names:
            frames[0] = _renamed(head, lambda n, _: "DEVICE" if n == "THEME" else n,
                                 FrameName.CHANGE_OPERATIONAL_STATE)
        return frames

    def locating(self, children: list) -> list[Frame]:
        """A LOCATING frame; "search X for Y": X is the GROUND, "search X": X is sought."""
        frames = self.frame(FrameName.LOCATING, children)
        head = frames[0]
        if "SEARCH_OBJECT" in head.element_names:
            sought = "SOUGHT_ENTITY" in head.element_names

            def name_of(n: str, span: str) -> str:
                if n != "SEARCH_OBJECT":
                    return n
                return "GROUND" if sought or span.split()[0].lower() in _HEAD_END else "SOUGHT_ENTITY"
            frames[0] = _renamed(head, name_of)
        return frames
    def change_operational_state(self, children: list) -> list[Frame]:
        """A CHANGE_OPERATIONAL_STATE frame; its DEVICE stops before a relative clause."""
        return _cut_relative(self.frame(FrameName.CHANGE_OPERATIONAL_STATE, children), "DEVICE")

    giving = _frame_method(FrameName.GIVING)
    releasing = _frame_method(FrameName.RELEASING)
    attaching = _frame_method(FrameName.ATTACHING)
    perception_active = _frame_method(FrameName.PERCEPTION_ACTIVE)
    manipulation = _frame_method(FrameName.MANIPULATION)
    motion_manner = _frame_method(FrameName.MOTION)

    def inspecting(self, children: list) -> list[Frame]:
        """An INSPECTING frame; its GROUND stops before a relative clause."""
        return _cut_relative(self.frame(FrameName.INSPECTING, children), "GROUND")

    @v_args(meta=True)
    def ground_state(self, meta: Any, children: list) -> list[_Element]:
        """GROUND + DESIRED_STATE, or GROUND + a BEING_LOCATED frame."""
        parts = list(_flatten(children))
        cop = next(p for p in parts if isinstance(p, _Copula) and p.start > meta.start_pos)
        ground = _Element("GROUND", meta.start_pos, cop.start)
        loc = next((p for p in parts if isinstance(p, _Element) and p.name == "LOCATION"
                    and p.start >= cop.end), None)
        if loc is not None:
            ground.nested.append(Frame(
                FrameName.BEING_LOCATED,
                (("THEME", self.span(meta.start_pos, cop.start)), ("LOCATION", self.span(loc.start, loc.end))),
                self.span(cop.start, cop.end).lower(), self.text))
            return [ground]
        word = next((p for p in parts if isinstance(p, _Element) and p.name == "STATE_WORD"), None)
        # "are switched off" -> "off": the state, not the participle
        state = _Element("DESIRED_STATE", word.start, word.end) if word else \
            _Element("DESIRED_STATE", cop.start, meta.end_pos)
        return [ground, state]

    def closure(self, children: list) -> list[Frame]:
        frames = self.frame(FrameName.CLOSURE, children)
        head = frames[0]
        obj = head.get("CLOSURE_OBJECT", "")
        role = "CONTAINER_PORTAL" if head_word(obj) in _PORTALS else "CONTAINING_OBJECT"
        frames[0] = _renamed(head, lambda n, _: role if n == "CLOSURE_OBJECT" else n)
        return frames

    @v_args(meta=True)
    def unknown_action(self, meta: Any, children: list) -> _Unknown:
        """A command with a verb no frame has: its span only (frames inside it are dropped)."""
        return _Unknown(meta.start_pos, meta.end_pos)

    def start(self, children: list) -> Frames:
        # "let 's go", "can you go", "shall we go": who moves is the THEME of the motion that follows
        frames = []
        unknown: list[str] = []
        us: str | None = None
        for p in _flatten(children):
            if isinstance(p, _Unknown):
                unknown.append(self.span(p.start, p.end))
            elif isinstance(p, _Element) and p.name == "LET_US":
                us = self.span(p.start, p.end)
            elif isinstance(p, Frame):
                if us is not None and p.name is FrameName.MOTION and "THEME" not in p.element_names:
                    p = Frame(p.name, (("THEME", us), *p.elements), p.lexical_unit, p.text)
                us = None
                frames.append(p)
        # an elided verb ("... and then in the bathroom") repeats the last motion verb
        out: list[Frame] = []
        for f in frames:
            if f.name is FrameName.MOTION and not f.lexical_unit:
                prev = next((p.lexical_unit for p in reversed(out) if p.name is FrameName.MOTION), "go")
                f = Frame(f.name, f.elements, prev, f.text)
            out.append(f)
        return Frames(_closure_pronouns(out), unknown)


#: elements whose span names a thing a pronoun said next may stand for
_THING_ROLES = frozenset(
    "THEME GOAL SOURCE GROUND SOUGHT_ENTITY DEVICE CONTAINER_PORTAL CONTAINING_OBJECT PATH LOCATION "
    "ITEM ENTITY".split()
)
_THING_PRONOUNS = frozenset("it them this that these those".split())
#: the words a place phrase starts with before its noun phrase: "in front of | the door"
_PLACE_LEAD = frozenset(
    "to into onto towards toward in on at near next close nearest inside behind under beside between "
    "above below beneath by from out of away back straight over up down through along across past "
    "front top via".split()
)


def _antecedent_head(frame: Frame) -> str:
    """The head noun of the last thing ``frame`` names ("in front of the main door": "door"), or ""."""
    span = next((s for n, s in reversed(frame.elements) if n in _THING_ROLES), "")
    words = span.lower().split()
    while words and words[0] in _PLACE_LEAD:
        words.pop(0)
    head = head_word(" ".join(words))
    return "" if head in _THING_PRONOUNS or head in _PERSON_NOUNS else head


def _closure_pronouns(frames: list[Frame]) -> list[Frame]:
    """CLOSURE frames whose object is a pronoun, their role named by what the pronoun stands for:
    the last thing the command before named ("put the milk in the fridge and close it": the fridge,
    a CONTAINING_OBJECT; "go to the main door and open it": a CONTAINER_PORTAL)."""
    out = list(frames)
    for i in range(1, len(out)):
        f = out[i]
        role = next((n for n, _ in f.elements if n in ("CONTAINER_PORTAL", "CONTAINING_OBJECT")), None)
        if f.name is not FrameName.CLOSURE or role is None or f.get(role).lower() not in _THING_PRONOUNS:
            continue
        head = _antecedent_head(out[i - 1])
        if head:
            new = "CONTAINER_PORTAL" if head in _PORTALS else "CONTAINING_OBJECT"
            out[i] = _renamed(f, lambda n, _: new if n == role else n)
    return out


def fact_frame(frame: Frame, *, question: bool = False) -> Frame:
    """A frame of ENTITY + STATE (or SUBSTANCE) named by its word: COLOR for a colour,
    SUBSTANCE for a material, STATE_OF_ENTITY for a state; a statement whose word is none
    of these is a CATEGORIZATION ("this is kitchen"), a question keeps STATE_OF_ENTITY.

    Examples:
        >>> f = Frame(FrameName.STATE_OF_ENTITY, (("ENTITY", "the chair"), ("STATE", "green")), "is")
        >>> fact_frame(f).name.value, dict(fact_frame(f).elements)
        ('COLOR', {'ENTITY': 'the chair', 'COLOR': 'green'})
    """
    entity = frame.get("ENTITY") or ""
    if frame.get("SUBSTANCE") is not None:
        return Frame(FrameName.SUBSTANCE, (("ENTITY", entity), ("SUBSTANCE", frame.get("SUBSTANCE"))),
                     frame.lexical_unit, frame.text, question=question)
    word = frame.get("STATE") or ""
    low = word.lower()
    if low in COLOURS:
        return Frame(FrameName.COLOR, (("ENTITY", entity), ("COLOR", word)), frame.lexical_unit, frame.text,
                     question=question)
    if low in MATERIALS:
        return Frame(FrameName.SUBSTANCE, (("ENTITY", entity), ("SUBSTANCE", word)), frame.lexical_unit,
                     frame.text, question=question)
    if low in STATES or question:
        return Frame(FrameName.STATE_OF_ENTITY, (("ENTITY", entity), ("STATE", word)), frame.lexical_unit,
                     frame.text, question=question)
    return Frame(FrameName.CATEGORIZATION, (("ITEM", entity), ("CATEGORY", word)), frame.lexical_unit, frame.text)


class CategorizationFrames(FrameBuilder):
    """Transformer of the categorization grammar set."""

    def categorization(self, children: list) -> list[Frame]:
        return self.copula_frame(FrameName.CATEGORIZATION, children, "ITEM")

    def state_statement(self, children: list) -> list[Frame]:
        """A fact about a thing: "the heater is on" (STATE_OF_ENTITY), "the chair is green" (COLOR)."""
        frames = self.copula_frame(FrameName.STATE_OF_ENTITY, children, "ENTITY")
        frames[0] = fact_frame(frames[0])
        return frames


    @v_args(meta=True)
    def where_found(self, meta: Any, children: list) -> list[Frame]:
        """"where we can find a bed": BEING_LOCATED with LOCATION "where"."""
        where = _Element("LOCATION", meta.start_pos, meta.start_pos + len("where"))
        return self.frame(FrameName.BEING_LOCATED, [where, *children])


class ConfirmationFrames(FrameBuilder):
    """Transformer of the confirmation grammar set."""

    def confirmation(self, children: list) -> list[Frame]:
        frames = self.frame(FrameName.CONFIRMATION, children)
        head = frames[0]
        answer = head.get("ANSWER")
        lexical = answer.lower() if answer else ""
        elements = tuple((n, s.lower() if n == "ANSWER" else s) for n, s in head.elements)
        # the answer's polarity, normalised: "yeah" is yes, "nope" is no
        if answer is not None:
            elements = tuple((n, _polarity(s) if n == "ANSWER" else s) for n, s in elements)
        return [Frame(head.name, elements, lexical, self.text)]


_YES = {"yes", "yeah", "yep", "sure", "correct", "right", "exactly", "ok", "okay", "of course",
        "that is right", "that's right", "that 's right", "go ahead", "do it", "affirmative"}


def _polarity(answer: str) -> str:
    return "yes" if _norm(answer.lower()) in _YES else "no"
