"""Grounding: a frame -> the action, its referents in the KB and the Prolog goal, or a question.

Contract (used by the dialogue and the behaviour part; keep it stable):
``ground(kb, frame) -> Grounding``.  The action follows the frame
(:class:`Action`); each element the action needs becomes a :class:`Referent`
through the KB's ``label/2`` facts:

1. exact label ("phd room");
2. normalised: case, plurals, determiners, "PhD room" / "phd room" /
   ``phdRoom``;
3. a relative phrase ("the window in the corridor") keeps the referents
   ``located_in/2`` the area;
4. an instance of the named class (``instance_of/2`` through ``isa/2``);
5. an area's name before a thing's ("the kitchen window", "the lab door"): as 3;

two or more referents -> a question naming them by their area; none -> the
nearest label offered ("Do you mean the phd room?") or a question with the
domain's hint (``class_property(C, typicalLocation, P)``: "printers are
usually in an office; which one?"); the taxonomy never stands in for a missing
world fact.  The CATEGORY of a categorization grounds to a *class* (its
``label/2`` or its name split into words: EmergencyDoor -> "emergency door").

Labels are read from the KB at each call, so a label asserted at run time
grounds at once: the grammar has an open lexicon and needs no rebuild.
"""

from __future__ import annotations

import difflib
import enum
import re
from dataclasses import dataclass, field
from typing import Any

from grammars.frames import Frame, FrameName
from kb.errors import SemmapError
from kb.terms import Compound, Var, term

__all__ = [
    "Action",
    "Referent",
    "Grounding",
    "GroundingError",
    "UnknownReferent",
    "AmbiguousReferent",
    "ground",
    "ground_phrase",
    "resolve",
    "class_of_phrase",
    "instances",
    "name_of",
    "domain_hint",
    "floor_m2",
    "leads_the_speaker",
    "says_nothing",
    "normalise_phrase",
    "class_phrase",
    "symbol_phrase",
]


class GroundingError(SemmapError):
    """A phrase that cannot be tied to the world."""


class UnknownReferent(GroundingError):
    """No symbol of the world answers to the phrase."""


class AmbiguousReferent(GroundingError):
    """More than one symbol answers to the phrase."""


class Action(enum.Enum):
    """What the robot does for a frame."""

    GO_TO = "GO_TO"  #: MOTION / ARRIVING with a GOAL: navigate to a pose
    MOVE = "MOVE"  #: MOTION with only a DIRECTION ("go forward")
    FOLLOW = "FOLLOW"  #: COTHEME: follow the person
    TURN = "TURN"  #: CHANGE_DIRECTION
    HOME = "HOME"  #: go to the home pose
    STOP = "STOP"  #: stop what it is doing
    RESUME = "RESUME"  #: carry on
    INSPECT = "INSPECT"  #: INSPECTING: go and look at the GROUND
    LOCATE = "LOCATE"  #: LOCATING: say where the SOUGHT_ENTITY is
    CATEGORIZE = "CATEGORIZE"  #: CATEGORIZATION: the CATEGORY as a class
    BEING_LOCATED = "BEING_LOCATED"  #: the user says where something is
    CONFIRM = "CONFIRM"  #: an answer to the robot's question
    UNSUPPORTED = "UNSUPPORTED"  #: a manipulation frame a wheeled base cannot carry out
    ANSWER = "ANSWER"  #: a question about the map, answered from the KB (semmap.questions)
    STATE = "STATE"  #: a fact the user states about a known thing ("the heater is on")


_ACTIONS = {
    FrameName.MOTION: Action.GO_TO, FrameName.ARRIVING: Action.GO_TO,
    FrameName.COTHEME: Action.FOLLOW, FrameName.CHANGE_DIRECTION: Action.TURN,
    FrameName.HOME: Action.HOME, FrameName.STOP: Action.STOP, FrameName.RESUME: Action.RESUME,
    FrameName.INSPECTING: Action.INSPECT, FrameName.LOCATING: Action.LOCATE,
    FrameName.CATEGORIZATION: Action.CATEGORIZE, FrameName.BEING_LOCATED: Action.BEING_LOCATED,
    FrameName.CONFIRMATION: Action.CONFIRM,
}


@dataclass(frozen=True)
class Referent:
    """What one frame element refers to.

    Attributes:
        element: the frame element ("GOAL").
        phrase: the user's words for it ("to the PhD room").
        symbol: the world symbol (``phdRoom``), or None (a class, a direction, the user).
        cls: the class, for a CATEGORY or an instance whose class is known.
        pose: ``pose(X, Y, Theta)`` from ``position/2``, when there is one.
        area: the area the symbol is in (``located_in/2``), when known.
    """

    element: str
    phrase: str
    symbol: str | None = None
    cls: str | None = None
    pose: Compound | None = None
    area: str | None = None

    def to_json(self) -> dict[str, Any]:
        pose = list(self.pose.args) if isinstance(self.pose, Compound) else None
        return {"element": self.element, "phrase": self.phrase, "symbol": self.symbol,
                "class": self.cls, "pose": pose, "area": self.area}


@dataclass(frozen=True)
class Grounding:
    """A frame tied to the world, or the question to ask when it cannot be.

    Attributes:
        frame: the frame grounded.
        action: what to do.
        referents: one per grounded element.
        goal: the Prolog goal used (``position(phdRoom, Pose)``), or None.
        question: the text to ask the user when it cannot ground, else None.
        candidates: the symbols the question offers (ambiguity, nearest label).
        element: the element the question is about.
    """

    frame: Frame
    action: Action
    referents: tuple[Referent, ...] = ()
    goal: Compound | None = None
    question: str | None = None
    candidates: tuple[str, ...] = ()
    element: str | None = None

    @property
    def grounded(self) -> bool:
        return self.question is None

    def referent(self, element: str) -> Referent | None:
        return next((r for r in self.referents if r.element == element), None)

    def to_json(self) -> dict[str, Any]:
        from kb.terms import to_text
        return {
            "frame": self.frame.to_json(), "action": self.action.value,
            "referents": [r.to_json() for r in self.referents],
            "goal": to_text(self.goal) if self.goal is not None else None,
            "question": self.question, "candidates": list(self.candidates),
        }


# ----- phrases ---------------------------------------------------------------

_PREPOSITIONS = [
    "in front of", "on top of", "next to", "close to", "nearest to", "over to", "up to",
    "away from", "out of", "by crossing", "to", "into", "towards", "toward", "onto", "in",
    "on", "at", "near", "inside", "behind", "under", "beside", "between", "through",
    "along", "across", "via", "past", "from", "for", "with", "straight to", "back to",
    "over", "up", "down", "around", "round", "by", "above", "below", "beneath", "opposite",
    "outside", "all the way to", "as far as", "straight", "back",
]
_DETERMINERS = {"the", "teh", "a", "an", "this", "that", "these", "those", "my", "your", "our", "his",
                "her", "their", "some", "any", "all", "both", "every", "each", "another"}
# relative phrases: "the window in the corridor", "the printer that is in the lab"
_RELATIVE = re.compile(
    r"^(?P<head>.+?)\s+(?:(?:that|which|who)\s+(?:is|are|'s)\s+)?"
    r"(?:in|inside|of|at|on|to|into)\s+(?P<area>.+)$")
_SIZED = re.compile(r"^(?P<how>biggest|largest|smallest|tiniest)\s+(?P<head>.+)$")
_NEAREST = re.compile(r"^(?:nearest|closest)\s+(?P<head>.+?)(?:\s+(?:to|from)\s+(?P<ref>.+))?$")
_CAMEL = re.compile(r"(?<=[a-z0-9])(?=[A-Z])")
_WORD = re.compile(r"[^\W_]+(?:-[^\W_]+)*")


def symbol_phrase(symbol: str) -> str:
    """A symbol's words: ``phdRoom`` -> "phd room", ``EmergencyDoor`` -> "emergency door"."""
    return " ".join(_CAMEL.sub(" ", symbol).replace("_", " ").lower().split())


def class_phrase(cls: str) -> str:
    """A class's phrase from its name (see :func:`symbol_phrase`)."""
    return symbol_phrase(cls)


_PREPOSITIONS_LONGEST_FIRST = sorted(_PREPOSITIONS, key=len, reverse=True)


def _strip_preposition(text: str) -> str:
    """``text`` without its leading prepositions: "over into the kitchen" -> "the kitchen"."""
    stripped = True
    while stripped:
        stripped = False
        low = text.lower()
        for prep in _PREPOSITIONS_LONGEST_FIRST:
            if low.startswith(prep + " "):
                text = text[len(prep) + 1:].strip()
                stripped = True
                break
    return text


def normalise_phrase(text: str) -> str:
    """Lower case, no preposition, no determiner, single spaces.

    Examples:
        >>> normalise_phrase("to the PhD  Room")
        'phd room'
    """
    text = _strip_preposition(" ".join(text.split()))
    words = [w for w in _WORD.findall(text.lower())]
    while words and words[0] in _DETERMINERS:
        words = words[1:]
    return " ".join(words)


def _singular(phrase: str) -> str:
    words = phrase.split()
    if not words:
        return phrase
    w = words[-1]
    if w.endswith("ies") and len(w) > 4:
        w = w[:-3] + "y"
    elif w.endswith(("ches", "shes", "sses", "xes")):
        w = w[:-2]
    elif w.endswith("s") and not w.endswith("ss") and len(w) > 3:
        w = w[:-1]
    return " ".join(words[:-1] + [w])


#: everyday words for the labels the examples and the domain use (British and American)
_SYNONYMS = {"telly": "tv", "tele": "tv", "couch": "sofa", "settee": "sofa", "refrigerator": "fridge",
             "loo": "toilet", "lavatory": "toilet", "wc": "toilet", "cooker": "oven", "lift": "elevator",
             "rubbish bin": "trash bin", "garbage can": "trash bin", "trash can": "trash bin", "bin": "trash bin",
             "waste bin": "trash bin", "wastebasket": "trash bin", "dustbin": "trash bin",
             "cellphone": "phone", "mobile": "phone", "bookcase": "bookshelf", "book shelf": "bookshelf",
             "lounge": "living room", "sitting room": "living room", "faucet": "tap"}
#: the one-word synonyms, also said inside a longer phrase ("the kitchen telly")
_WORD_SYNONYMS = {k: v for k, v in _SYNONYMS.items() if " " not in k and " " not in v}


def _variants(phrase: str, synonyms: bool = True) -> list[str]:
    """Spellings a label may have for the phrase: "phd room", "phd rooms", "phdroom"
    (and, with ``synonyms``, everyday words for it: "the telly" -> "tv")."""
    base = normalise_phrase(phrase)
    # a symbol typed as a name: "phdRoom" -> "phd room"
    camel = normalise_phrase(symbol_phrase(_strip_preposition(" ".join(phrase.split()))))
    out = [base, _singular(base), base.replace(" ", ""), base.replace(" ", "_"), base.replace("-", " "), camel]
    # "the professor's office" -> "professor office"; "the telly" -> "tv", "the couch" -> "sofa"
    bare = " ".join(w for w in base.split() if w != "s")
    out += [bare, _singular(bare)]
    if synonyms:
        synonym = _SYNONYMS.get(bare) or " ".join(_WORD_SYNONYMS.get(w, w) for w in bare.split())
        out += [synonym, _singular(synonym)]
    seen: list[str] = []
    for v in out:
        if v and v not in seen:
            seen.append(v)
    return seen


def _camel(phrase: str) -> str:
    words = phrase.split()
    return words[0] + "".join(w[:1].upper() + w[1:] for w in words[1:]) if words else ""


# ----- KB look-ups -----------------------------------------------------------

def _labelled(kb: Any, phrase: str) -> list[str]:
    """Symbols whose label is one of the phrase's spellings (any case); a label the world
    gives ("the loo" for the bathroom) wins over an everyday synonym ("loo" -> toilet)."""
    own = _variants(phrase, synonyms=False)
    found = _labelled_as(kb, own, own)
    if found:
        return found
    every = _variants(phrase, synonyms=True)
    extra = [v for v in every if v not in own]  # the own spellings were looked up already
    return _labelled_as(kb, extra, every) if extra else []


def _labelled_as(kb: Any, variants: list[str], target: list[str]) -> list[str]:
    """The symbols labelled one of ``variants`` (or named by one), else those whose label,
    normalised, is one of ``target``."""
    found: list[str] = []
    for v in variants:
        for answer in kb.query(term("label", Var("S"), v)):
            if isinstance(answer["S"], str) and answer["S"] not in found:
                found.append(answer["S"])
        # a symbol typed as itself: "phdRoom", "phd room" -> phdRoom
        sym = _camel(v)
        if sym and sym not in found and (kb.ask(term("label", sym, Var("_"))) or kb.ask(term("area", sym))
                                         or kb.ask(term("object", sym, Var("_P"), Var("_Q")))):
            found.append(sym)
    if not found:
        # labels in another case ("PhD room"): compare normalised
        wanted = set(target)
        for answer in _all_labels(kb):
            if normalise_phrase(answer[1]) in wanted and answer[0] not in found:
                found.append(answer[0])
    return found


def _all_labels(kb: Any) -> list[tuple[str, str]]:
    out = []
    for a in kb.query(term("label", Var("S"), Var("P"))):
        s, p = a["S"], a["P"]
        p = getattr(p, "value", p)
        if isinstance(s, str) and isinstance(p, str):
            out.append((s, p))
    return out


def _classes(kb: Any) -> dict[str, str]:
    """Class -> phrase, from the domain facts (``subclass_of/2``) and ``label/2``."""
    classes: dict[str, str] = {}
    for a in kb.query(term("subclass_of", Var("C"), Var("S"))):
        for c in (a["C"], a["S"]):
            if isinstance(c, str) and c not in classes:
                classes[c] = class_phrase(c)
    for a in kb.query(term("instance_of", Var("_X"), Var("C"))):
        c = a["C"]
        if isinstance(c, str) and c not in classes:
            classes[c] = class_phrase(c)
    # one query for every label (not one a class): a class's own label wins over its name
    for s, p in _all_labels(kb):
        if s in classes:
            classes[s] = normalise_phrase(p)
    return classes


def _class_of_phrase(kb: Any, phrase: str) -> str | None:
    variants = set(_variants(phrase))
    for cls, cphrase in _classes(kb).items():
        if cphrase in variants or _singular(cphrase) in variants:
            return cls
    return None


def _instances(kb: Any, cls: str) -> list[str]:
    out = []
    for a in kb.query(term("isa", Var("X"), cls)):
        if isinstance(a["X"], str) and a["X"] not in out:
            out.append(a["X"])
    return out


def _pose(kb: Any, symbol: str) -> Compound | None:
    a = kb.query_one(term("position", symbol, Var("Pose")))
    return a["Pose"] if a else None


def _area(kb: Any, symbol: str) -> str | None:
    if kb.ask(term("area", symbol)):
        return None
    a = kb.query_one(term("located_in", symbol, Var("A")))
    return a["A"] if a else None


def _name(kb: Any, symbol: str) -> str:
    """How the robot names a symbol: its label, else its words."""
    a = kb.query_one(term("label", symbol, Var("P")))
    if a:
        p = getattr(a["P"], "value", a["P"])
        if isinstance(p, str):
            return p
    return symbol_phrase(symbol)


def _plural(phrase: str) -> str:
    if phrase.endswith(("s", "x", "ch", "sh")):
        return phrase + "es"
    if phrase.endswith("y") and phrase[-2:-1] not in "aeiou":
        return phrase[:-1] + "ies"
    return phrase + "s"


def _article(phrase: str) -> str:
    return ("an " if phrase[:1] in "aeiou" else "a ") + phrase


@dataclass
class _Found:
    symbols: list[str] = field(default_factory=list)
    cls: str | None = None
    area: str | None = None  # the relative phrase's area, when given


def _xy_of(kb: Any, symbol: str | None) -> tuple[float, float] | None:
    """Where ``symbol`` is (``position/2``), or the robot (``robot_pose/1``) for None."""
    a = kb.query_one(term("robot_pose", Var("Pose")) if symbol is None else term("position", symbol, Var("Pose")))
    pose = a["Pose"] if a else None
    if isinstance(pose, Compound) and pose.arity >= 2:
        return float(pose.args[0]), float(pose.args[1])
    return None


def _nearest(kb: Any, head: str, ref: str | None) -> _Found:
    """"the nearest door", "the closest chair to the kitchen": of the things ``head`` names,
    the one nearest the robot (or the one place ``ref`` names), as the crow flies."""
    found = ground_phrase(kb, head)
    if len(found.symbols) < 2:
        return found
    refs = ground_phrase(kb, ref).symbols if ref and ref not in ("you", "me", "us", "here") else [None]
    origin = _xy_of(kb, refs[0]) if len(refs) == 1 else None
    placed = [(s, _xy_of(kb, s)) for s in found.symbols if s != refs[0]]
    placed = [(s, xy) for s, xy in placed if xy is not None]
    if origin is None or not placed:
        return found
    best = min(placed, key=lambda p: (p[1][0] - origin[0]) ** 2 + (p[1][1] - origin[1]) ** 2)[0]
    return _Found([best], found.cls, found.area)


def _one_of(kb: Any, symbol: str) -> str:
    """How a clarification question names one candidate: "the one in the lab", "the one between
    the corridor and the lab" (a door), else "the <its name>"."""
    door = kb.query_one(term("door_between", symbol, Var("A"), Var("B")))
    if door:
        return f"the one between the {_name(kb, door['A'])} and the {_name(kb, door['B'])}"
    area = _area(kb, symbol)
    if area:
        return f"the one in the {_name(kb, area)}"
    return f"the {_name(kb, symbol)}"


def floor_m2(kb: Any, area: str) -> float:
    """The floor of ``area`` in m², summed over its cells of the cell map (``cell/5``); 0 without cells."""
    total = 0.0
    for a in kb.query(term("cell", Var("_C"), term("box", Var("X0"), Var("Y0"), Var("X1"), Var("Y1")), area,
                           Var("_O"), Var("_D"))):
        total += (float(a["X1"]) - float(a["X0"])) * (float(a["Y1"]) - float(a["Y0"]))
    return total


def _by_floor(kb: Any, head: str, biggest: bool) -> _Found:
    """"the biggest room", "the smallest area": of the areas ``head`` names, the one of most
    (or least) floor in the cell map."""
    found = ground_phrase(kb, head)
    sized = [(floor_m2(kb, s), s) for s in found.symbols if kb.ask(term("area", s))]
    sized = [(m2, s) for m2, s in sized if m2 > 0]
    if len(found.symbols) < 2 or not sized:
        return found
    best = (max if biggest else min)(sized)[1]
    return _Found([best], found.cls, found.area)


def _in_areas(kb: Any, head: str, areas: list[str]) -> _Found:
    """The things ``head`` names that are in one of ``areas`` (or are a door of one)."""
    heads = _labelled(kb, head)
    cls = None
    if not heads:
        cls = _class_of_phrase(kb, head)
        heads = _instances(kb, cls) if cls else []
    inside = [s for s in heads if any(kb.ask(term("located_in", s, a)) for a in areas)]
    if not inside:
        # "the door of the lab": a door is in the corridor, but it is the lab's door
        inside = [s for s in heads if any(kb.ask(term("door_between", s, a, Var("_B"))) or
                                          kb.ask(term("door_between", s, Var("_A"), a)) for a in areas)]
    return _Found(inside, cls, areas[0])


def _area_modified(kb: Any, base: str) -> _Found | None:
    """"the kitchen window", "the lab door": an area's name before a thing's, when the
    whole is no label (the longest area name first); None when no area starts it."""
    words = base.split()
    for cut in range(len(words) - 1, 0, -1):
        areas = [s for s in _labelled(kb, " ".join(words[:cut])) if kb.ask(term("area", s))]
        if areas:
            found = _in_areas(kb, " ".join(words[cut:]), areas)
            if found.symbols or found.cls:
                return found
    return None


def ground_phrase(kb: Any, phrase: str) -> _Found:
    """The symbols a phrase may refer to (see the module doc for the order)."""
    base = normalise_phrase(phrase)
    found = _Found(_labelled(kb, phrase))
    if found.symbols:
        return found
    m = _NEAREST.match(base)
    if m:
        return _nearest(kb, m.group("head"), m.group("ref"))
    m = _SIZED.match(base)
    if m:
        return _by_floor(kb, m.group("head"), m.group("how") in ("biggest", "largest"))
    m = _RELATIVE.match(base)
    if m:
        areas = [s for s in _labelled(kb, m.group("area"))]
        if areas:
            return _in_areas(kb, m.group("head"), areas)
    cls = _class_of_phrase(kb, base)
    if cls:
        return _Found(_instances(kb, cls), cls)
    return _area_modified(kb, base) or found


def class_of_phrase(kb: Any, phrase: str) -> str | None:
    """The class a phrase names ("desks", "a coffee machine" -> Desk, CoffeeMachine), or None."""
    return _class_of_phrase(kb, phrase)


def instances(kb: Any, cls: str) -> list[str]:
    """The world's objects and areas that are ``cls`` (through ``isa/2``), not its subclasses."""
    return [s for s in _instances(kb, cls) if kb.ask(term("instance_of", s, Var("_C")))]


def name_of(kb: Any, symbol: str) -> str:
    """How the robot names a symbol: its label, else its words ("phd room", "desk")."""
    return _name(kb, symbol)


def resolve(kb: Any, frame: Frame, element: str, action: Action = Action.ANSWER, *,
            need_pose: bool = False) -> Referent | Grounding:
    """One element of ``frame`` -> its Referent, or the Grounding whose question asks about it.

    The clarification dialogue of every command: several candidates -> "Which window:
    ...?", none -> the nearest label or the domain's hint.
    """
    return _resolve(kb, frame, action, element, need_pose=need_pose)


def singular(phrase: str) -> str:
    """The phrase with its last word in the singular: "pieces of furnitures" -> "... furniture"."""
    return _singular(phrase)


def plural(phrase: str) -> str:
    """The plural of a (one-word-headed) phrase: "desk" -> "desks", "box" -> "boxes"."""
    return _plural(phrase)


def _referent(kb: Any, element: str, phrase: str, symbol: str, cls: str | None = None) -> Referent:
    return Referent(element, phrase, symbol, cls, _pose(kb, symbol), _area(kb, symbol))


def domain_hint(kb: Any, phrase: str, cls: str | None = None) -> str:
    """The domain's hint for a thing the world does not hold, or "".

    Read from the nearest class with a ``typicalLocation`` (the domain only
    hints; it never stands in for a world fact).

    Examples: "printers are usually in an office or a printer area".
    """
    cls = cls or _class_of_phrase(kb, phrase)
    if not cls:
        return ""
    seen = {cls}
    todo = [cls]
    while todo:
        c = todo.pop(0)
        places = [a["P"] for a in kb.query(term("class_property", c, "typicalLocation", Var("P")))]
        if places:
            names = [class_phrase(p) if isinstance(p, str) else str(getattr(p, "value", p)) for p in places]
            where = " or ".join(_article(n) for n in names)
            return f"{_plural(class_phrase(cls))} are usually in {where}"
        for s in kb.query(term("subclass_of", c, Var("S"))):
            if isinstance(s["S"], str) and s["S"] not in seen:
                seen.add(s["S"])
                todo.append(s["S"])
    return ""


def _resolve(kb: Any, frame: Frame, action: Action, element: str, *, need_pose: bool) -> Referent | Grounding:
    """One element -> a Referent, or the Grounding that asks about it."""
    phrase = frame.get(element) or ""
    words = normalise_phrase(phrase)
    if says_nothing(phrase):
        # "go to" and nothing after it: ask for the place rather than for "to"
        return Grounding(frame, action, question=_ASK_EMPTY.get(element, "Which one?"), element=element)
    if words in {"here", "there", "over here", "over there"}:
        return Grounding(frame, action, question=f"Where is {words}? Tell me the place's name.",
                         element=element)
    if words in {"it", "them", "this", "that", "these", "those", "one", "they"}:
        return Grounding(frame, action, question=f"What do you mean by '{words}'? Tell me its name.",
                         element=element)
    found = ground_phrase(kb, phrase)
    if len(found.symbols) == 1:
        ref = _referent(kb, element, phrase, found.symbols[0], found.cls)
        if need_pose and ref.pose is None:
            return Grounding(frame, action, (ref,), question=(
                f"I know {_name(kb, ref.symbol)} but not where it is: where is it?"),
                candidates=(ref.symbol,), element=element)
        return ref
    if len(found.symbols) > 1:
        options = [_one_of(kb, s) for s in found.symbols]
        if len(set(options)) < len(options):
            options = [f"the {_name(kb, s)}" + (f" in the {_name(kb, _area(kb, s))}" if _area(kb, s) else "")
                       if options.count(o) > 1 else o for s, o in zip(found.symbols, options)]
        if len(set(options)) < len(options):
            # alike in name and room ("the chair in the living room", four times): where each stands
            xy = [_xy_of(kb, s) for s in found.symbols]
            options = [f"{o} at ({p[0]:.1f}, {p[1]:.1f})" if p and options.count(o) > 1 else o
                       for o, p in zip(options, xy)]
        if len(set(options)) < len(options):
            options = list(found.symbols)
        listed = ", ".join(options[:-1]) + " or " + options[-1]
        return Grounding(frame, action, question=f"Which {words}: {listed}?",
                         candidates=tuple(found.symbols), element=element)
    # nothing: the nearest label, else the domain's hint
    labels = _all_labels(kb)
    by_phrase: dict[str, str] = {}
    for s, p in labels:
        by_phrase.setdefault(normalise_phrase(p), s)
    near = difflib.get_close_matches(words, list(by_phrase), n=1, cutoff=0.75) if words else []
    if near:
        s = by_phrase[near[0]]
        return Grounding(frame, action, question=f"Do you mean the {near[0]}?", candidates=(s,),
                         element=element)
    hint = domain_hint(kb, words, found.cls)
    where = "where" if not found.area else f"where in {_name(kb, found.area)}"
    if hint:
        question = f"I don't know any {words} here; {hint}: which one?"
    else:
        question = f"I don't know the {words}: {where} {'are they' if _singular(words) != words else 'is it'}?"
    return Grounding(frame, action, question=question, element=element)


_BARE_PREPOSITIONS = {"to", "into", "in", "towards", "toward", "at", "the", "a", "an", "up", "over", "onto", "inside"}
_ASK_EMPTY = {"GOAL": "Where should I go? Tell me the place's name.", "SOUGHT_ENTITY": "What should I look for?",
              "GROUND": "What should I check?"}
_SPEAKER = {"me", "us", "myself", "ourselves"}
# FrameNet's Cotheme: with these the robot goes ahead and the person comes along ("guide me to the lab");
# with "follow", "come with", "chase" the person leads
_LEADING = {"lead", "guide", "escort", "walk", "show", "usher", "accompany", "take"}


def says_nothing(phrase: str | None) -> bool:
    """Whether an element's words name nothing: empty, or only prepositions and articles ("to the")."""
    return set(normalise_phrase(phrase or "").split() or [""]) <= _BARE_PREPOSITIONS | {""}


def leads_the_speaker(frame: Frame) -> bool:
    """Whether ``frame`` asks the robot to go somewhere with the speaker coming along: "take me to
    the lab" (BRINGING whose THEME is the speaker), "guide me to the lab" (COTHEME of a leading verb);
    both need a GOAL.  Such a frame is carried out as going to the GOAL."""
    if frame.get("GOAL") is None:
        return False
    if frame.name is FrameName.BRINGING:
        return normalise_phrase(frame.get("THEME") or "") in _SPEAKER
    verb = (frame.lexical_unit or "").lower().split()
    return frame.name is FrameName.COTHEME and bool(verb) and verb[0] in _LEADING


def ground(kb: Any, frame: Frame) -> Grounding:
    """Ground one frame in the world KB (see the module doc)."""
    action = _ACTIONS.get(frame.name, Action.UNSUPPORTED)
    if leads_the_speaker(frame):
        action = Action.GO_TO
    if action is Action.GO_TO:
        if frame.get("GOAL") is None:
            return Grounding(frame, Action.MOVE)
        r = _resolve(kb, frame, action, "GOAL", need_pose=True)
        if isinstance(r, Grounding):
            return r
        return Grounding(frame, action, (r,), term("position", r.symbol, Var("Pose")))
    if action in (Action.INSPECT, Action.LOCATE):
        element = "GROUND" if action is Action.INSPECT else "SOUGHT_ENTITY"
        if frame.get(element) is None:
            return Grounding(frame, action, question="What should I look for?", element=element)
        phrase = frame.get(element) or ""
        words = normalise_phrase(phrase)
        if action is Action.LOCATE and not frame.get("GROUND") and words and _singular(words) != words:
            found = ground_phrase(kb, phrase)  # "find the stools": every one of them, not "which stools?"
            if len(found.symbols) > 1:
                refs = tuple(_referent(kb, element, phrase, s, found.cls) for s in found.symbols)
                return Grounding(frame, action, refs, term("position", Var("X"), Var("Pose")))
        if action is Action.LOCATE and frame.get("GROUND"):
            # "find the printer in the lab": the ground is a relative area
            frame_for = Frame(frame.name, ((element, f"{phrase} {frame.get('GROUND')}"),), frame.lexical_unit,
                              frame.text)
            r = _resolve(kb, frame_for, action, element, need_pose=action is Action.INSPECT)
        else:
            r = _resolve(kb, frame, action, element, need_pose=action is Action.INSPECT)
        if isinstance(r, Grounding):
            return Grounding(frame, action, r.referents, r.goal, r.question, r.candidates, r.element)
        return Grounding(frame, action, (r,), term("position", r.symbol, Var("Pose")))
    if action is Action.CATEGORIZE:
        phrase = frame.get("CATEGORY") or ""
        cls = _class_of_phrase(kb, phrase)
        if cls is None:
            return Grounding(frame, action, question=(
                f"I don't know what {_article(normalise_phrase(phrase) or 'thing')} is: "
                "what kind of thing is it?"), element="CATEGORY")
        ref = Referent("CATEGORY", phrase, None, cls)
        return Grounding(frame, action, (ref,), term("subclass_of", cls, Var("Super")))
    if action is Action.BEING_LOCATED:
        refs = []
        for element in ("THEME", "LOCATION"):
            phrase = frame.get(element)
            if phrase is None:
                continue
            found = ground_phrase(kb, phrase)
            sym = found.symbols[0] if len(found.symbols) == 1 else None
            refs.append(_referent(kb, element, phrase, sym, found.cls) if sym else
                        Referent(element, phrase, None, found.cls))
        theme = next((r for r in refs if r.element == "THEME" and r.symbol), None)
        goal = term("located_in", theme.symbol, Var("Area")) if theme else None
        return Grounding(frame, action, tuple(refs), goal)
    if action is Action.FOLLOW:
        return Grounding(frame, action, (Referent("COTHEME", frame.get("COTHEME") or "me"),))
    if action is Action.TURN:
        return Grounding(frame, action, (Referent("DIRECTION", frame.get("DIRECTION") or frame.get("ANGLE") or ""),))
    if action is Action.HOME:
        return Grounding(frame, action, goal=term("home_pose", Var("Pose")))
    return Grounding(frame, action)
