"""The robot's behaviour as a Petri Net Plan: read from PNML, checked, and executed.

A plan is a Petri net in PNML, the format of Petri Net Plans and of their
editor Jarp, so the behaviour can be changed without touching Python:

* a **place** is named by the action the robot carries out while the place
  holds a token (``GoToPlace``, ``FollowPerson``, ``Turn_Left``, ...) or by a
  robot state (``CWelcome``, ``CTagging1``, ``CConfirm1``, ``CHelp``,
  ``CStopped``).  Several places may run the same action: the part after a dot
  only tells them apart (``Turn_Left.follow``, ``Turn_Left.wait``).
* a **transition** is named by the condition that fires it (``FollowMe``,
  ``ObjectTagged``, ``Done``, ...; Jarp's ``[FollowMe]`` is read too).
* **arcs** join places to transitions and transitions to places, with an
  optional weight (``<inscription>``); places start with the tokens of their
  ``<initialMarking>``.

Execution is the usual token game: a condition fires the first transition (in
file order) that it names and whose input places hold enough tokens.  An
action that ends (a turn, a go-to) reports :attr:`Condition.DONE` or
:attr:`Condition.FAILED` when it is over; waiting actions and states
(``Wait``, ``FollowPerson``, ``CTagging1``) hold their token until a user's
condition moves it.  The grammar set of the robot's state follows the marked
places: categorization in ``CTagging*``, confirmation in ``CConfirm*`` and
``CHelp``, motion commands otherwise.

The Petri Net Plans of paper 000 (Ziparo et al.'s PNP) have three more kinds of
element, read from the PNML too (:meth:`PlanRun.finish`, :meth:`PlanRun.interrupt`):

* **actions with start, exec and end**: the place ``GoToPlace.exec`` is the action
  executing; the transition ``GoToPlace.end`` ends it (it is a ``Done`` that only that
  action's places may take), ``GoToPlace.fail`` is its ``Failed``, and
  ``GoToPlace.start`` starts it: the executor fires a start transition by itself as
  soon as its input places hold their tokens;
* **sensing actions** (``LookForPerson``): their outcome, + or -, picks the branch: the
  transitions out of the place are ``[PersonSeen]`` (the + outcome) and
  ``[!PersonSeen]`` (the -), and the one of the sensed outcome fires;
* **interrupts**: a transition out of an executing action's place named by an
  interrupt condition (``PersonLost`` while following, ``NewCommand`` while driving)
  preempts the action when the event happens, and its output places are the recovery.

PNML is read with defusedxml: a DOCTYPE, an entity or an external reference is refused
in any encoding (a UTF-16 file's ``<!ENTITY`` is not visible to a byte search).

Examples:
    >>> net = default_plan()
    >>> run = PlanRun(net)
    >>> [p.name for p in run.marked()]
    ['CWelcome']
    >>> run.fire(Condition.DONE).name, [p.name for p in run.marked()]
    ('Done', ['Wait'])
    >>> run.fire(Condition.FOLLOW_ME) is not None, run.context().value
    (True, 'motion')
    >>> [p.name for p in run.marked()], run.interrupt(Condition.PERSON_LOST).name
    (['FollowPerson.exec'], 'PersonLost')
    >>> run.finish(run.marked()[0], False).name, [p.name for p in run.marked()]
    ('[!PersonSeen]', ['Say.lost'])
"""

from __future__ import annotations

import enum
import re
import xml.etree.ElementTree as ET

import defusedxml.ElementTree as SafeET
from defusedxml import DefusedXmlException
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from grammars.parser import Context
from kb.errors import SemmapError

__all__ = [
    "BehaviourError",
    "Condition",
    "Action",
    "State",
    "Place",
    "Transition",
    "Arc",
    "PetriNet",
    "PlanRun",
    "parse_pnml",
    "load_plan",
    "default_plan",
    "DEFAULT_PLAN",
    "MAX_PLAN_BYTES",
]

DEFAULT_PLAN = Path(__file__).resolve().parent / "plans" / "acquisition.pnml"
"""The bundled plan: on-line knowledge acquisition (paper 000, Fig. 2)."""

MAX_PLAN_BYTES = 5_000_000
"""A larger PNML file is refused (a plan is a few kilobytes)."""


class BehaviourError(SemmapError):
    """A plan that cannot be read or run (bad PNML, unknown name, broken net)."""


class Condition(enum.Enum):
    """What fires a transition: a user's command, a perception, or an action's end."""

    FOLLOW_ME = "FollowMe"  #: "follow me"
    LOOK_LEFT = "LookLeft"  #: "turn left"
    LOOK_RIGHT = "LookRight"  #: "turn right"
    LOOK_BACK = "LookBack"  #: "turn around"
    GO_TO_PLACE = "GoToPlace"  #: a go-to command that grounds in the semantic map
    HOME = "Home"  #: "go home"
    STOP = "Stop"  #: "stop"
    RESUME = "Resume"  #: "go on"
    INSPECT = "Inspect"  #: "check whether the window in the corridor is open" (grounded)
    UNKNOWN = "Unknown"  #: a command whose place or object the robot does not know
    DOT_SEEN = "DotSeen"  #: the laser dot was detected on a surface
    OBJECT_TAGGED = "ObjectTagged"  #: the user named the category of the object with the dot on it
    YES = "Yes"  #: the user confirmed
    NO = "No"  #: the user refused (or moved on to another command)
    DONE = "Done"  #: the action of the place ended well
    FAILED = "Failed"  #: the action of the place could not be carried out
    START = "Start"  #: ``Action.start``: fired by the executor itself when enabled
    PERSON_SEEN = "PersonSeen"  #: sensed: the person is in front of the robot (``[PersonSeen]`` / ``[!PersonSeen]``)
    PERSON_LOST = "PersonLost"  #: interrupt: the person was lost while following
    NEW_COMMAND = "NewCommand"  #: interrupt: a new command arrived while an action was executing

    @property
    def sensing(self) -> bool:
        """Whether the robot senses this condition (its outcome picks a branch)."""
        return self in _SENSING

    @property
    def interrupt(self) -> bool:
        """Whether this condition preempts an executing action."""
        return self in (Condition.PERSON_LOST, Condition.NEW_COMMAND)


class Action(enum.Enum):
    """What the robot does while a place holds a token."""

    GO_HOME = "GoHome"  #: go to the home pose (ends)
    FOLLOW_PERSON = "FollowPerson"  #: follow the person in front (waits)
    TURN_LEFT = "Turn_Left"  #: turn 90 degrees left (ends)
    TURN_RIGHT = "Turn_Right"  #: turn 90 degrees right (ends)
    TURN_180 = "Turn_180"  #: turn around (ends)
    GO_TO_PLACE = "GoToPlace"  #: go to the grounded place or object (ends)
    INSPECT = "Inspect"  #: go to an object and answer about it from the KB (ends)
    ADD_OBJECT = "AddObject"  #: add the confirmed instance signature to the KB and cell map (ends)
    SAY = "Say"  #: speak the reply that came with the condition (ends)
    WAIT = "Wait"  #: stand still and wait for a command (waits)
    LOOK_FOR_PERSON = "LookForPerson"  #: sensing: turn around looking for the person (ends with + or -)

    @property
    def ends(self) -> bool:
        """Whether the action finishes by itself (and then reports Done or Failed)."""
        return self not in (Action.FOLLOW_PERSON, Action.WAIT)

    @property
    def senses(self) -> Condition | None:
        """The condition a sensing action senses, else None."""
        return Condition.PERSON_SEEN if self is Action.LOOK_FOR_PERSON else None


class State(enum.Enum):
    """Robot states that name places (the paper's ``C...`` places)."""

    WELCOME = "CWelcome"  #: greet the person, say it is ready (ends)
    TAGGING = "CTagging"  #: tagging mode: the categorization grammar is loaded (waits)
    CONFIRM = "CConfirm"  #: asked "Is this the printer?": the confirmation grammar (waits)
    HELP = "CHelp"  #: asked "Can you show me?": the confirmation grammar (waits)
    STOPPED = "CStopped"  #: stopped by the user, resumes on "go on" (waits)

    @property
    def ends(self) -> bool:
        return self is State.WELCOME

    @property
    def context(self) -> Context:
        """The grammar set loaded in this state."""
        if self is State.TAGGING:
            return Context.CATEGORIZATION
        if self in (State.CONFIRM, State.HELP):
            return Context.CONFIRMATION
        return Context.MOTION


_SENSING = frozenset({Condition.PERSON_SEEN})
_ACTIONS = {a.value: a for a in Action}
_CONDITIONS = {c.value: c for c in Condition if c is not Condition.START}
_PHASES = {"start": Condition.START, "end": Condition.DONE, "fail": Condition.FAILED}
_STATE_RE = re.compile(r"^(CWelcome|CTagging|CConfirm|CHelp|CStopped)(\d*)$")
_PLACE_RE = re.compile(r"^(?P<base>[A-Za-z][A-Za-z0-9_]*)(?:\.(?P<tag>[A-Za-z0-9_]+))?$")


@dataclass(frozen=True)
class Place:
    """A place of the net.

    Attributes:
        id: the PNML id.
        name: its name as written (``Turn_Left.follow``, ``CTagging1``).
        action: the action it runs, or None for a state.
        state: the state it is, or None for an action.
        initial: tokens in the initial marking.
    """

    id: str
    name: str
    action: Action | None
    state: State | None
    initial: int = 0

    @property
    def ends(self) -> bool:
        """Whether what the place does finishes by itself."""
        return self.action.ends if self.action is not None else bool(self.state and self.state.ends)

    @property
    def context(self) -> Context:
        return self.state.context if self.state is not None else Context.MOTION


@dataclass(frozen=True)
class Transition:
    """A transition, named by its condition.

    Attributes:
        outcome: for a sensing condition, True for ``[C]`` (the + branch), False for
            ``[!C]`` (the -); None otherwise.
        action: for ``A.start``, ``A.end`` and ``A.fail``, the action A (it may only
            leave places of A, or lead into them for a start).
    """

    id: str
    name: str
    condition: Condition
    outcome: bool | None = None
    action: Action | None = None


@dataclass(frozen=True)
class Arc:
    """An arc from a place to a transition or from a transition to a place."""

    id: str
    source: str
    target: str
    weight: int = 1


@dataclass(frozen=True)
class PetriNet:
    """A checked plan: places, transitions (in file order) and arcs."""

    name: str
    places: dict[str, Place]
    transitions: tuple[Transition, ...]
    arcs: tuple[Arc, ...]
    source: str = "plan"

    def inputs(self, t: Transition) -> list[tuple[Place, int]]:
        """The input places of ``t`` and the tokens it takes from each."""
        return [(self.places[a.source], a.weight) for a in self.arcs if a.target == t.id]

    def outputs(self, t: Transition) -> list[tuple[Place, int]]:
        """The output places of ``t`` and the tokens it puts in each."""
        return [(self.places[a.target], a.weight) for a in self.arcs if a.source == t.id]

    def place_named(self, name: str) -> Place:
        """The place called ``name``.

        Raises:
            BehaviourError: there is none.
        """
        for p in self.places.values():
            if p.name == name:
                return p
        raise BehaviourError(f"{self.source}: no place named {name!r}")

    def initial_marking(self) -> Counter:
        return Counter({p.id: p.initial for p in self.places.values() if p.initial})


# ----- reading PNML ------------------------------------------------------------

def _local(tag: str) -> str:
    return tag.rsplit("}", 1)[-1]


def _child(el: ET.Element, name: str) -> ET.Element | None:
    for c in el:
        if _local(c.tag) == name:
            return c
    return None


def _text_of(el: ET.Element | None) -> str | None:
    """The value of a PNML label: ``<text>`` (PNML 2009) or ``<value>`` (old Jarp)."""
    if el is None:
        return None
    for name in ("text", "value"):
        c = _child(el, name)
        if c is not None and c.text is not None:
            return c.text.strip()
    return el.text.strip() if el.text and el.text.strip() else None


def _count(text: str | None, what: str, where: str, minimum: int) -> int:
    if text is None or text == "":
        return minimum if minimum > 0 else 0
    # Jarp writes a marking as "1"; PNML tools may write "Default,1"
    value = text.rsplit(",", 1)[-1].strip()
    try:
        n = int(value)
    except ValueError:
        raise BehaviourError(f"{where}: {what} must be a whole number, got {text!r}") from None
    if n < minimum:
        raise BehaviourError(f"{where}: {what} must be at least {minimum}, got {n}")
    return n


def _place(pid: str, name: str, initial: int, where: str) -> Place:
    m = _PLACE_RE.match(name)
    if not m:
        raise BehaviourError(f"{where}: place name {name!r} is not an action or state "
                             "(like GoToPlace, Turn_Left.follow or CTagging1)")
    base = m.group("base")
    if base in _ACTIONS:
        return Place(pid, name, _ACTIONS[base], None, initial)
    s = _STATE_RE.match(base)
    if s:
        return Place(pid, name, None, State(s.group(1)), initial)
    known = ", ".join(list(_ACTIONS) + [f"{st.value}*" for st in State])
    raise BehaviourError(f"{where}: unknown action or state {base!r} in place {name!r} (known: {known})")


def _transition(tid: str, name: str, where: str) -> Transition:
    """A transition from its name: ``Cond``, ``[Cond]``, ``[!Cond]`` / ``[not Cond]``, or ``Action.start|end|fail``."""
    bare = name.strip()
    if bare.startswith("[") and bare.endswith("]"):
        bare = bare[1:-1].strip()
    negated = bare.startswith("!") or bare.startswith("not ")
    if negated:
        bare = bare[1:].strip() if bare.startswith("!") else bare[4:].strip()
    if "." in bare:
        base, _, phase = bare.partition(".")
        if base in _ACTIONS and phase in _PHASES and not negated:
            return Transition(tid, name, _PHASES[phase], None, _ACTIONS[base])
    c = _CONDITIONS.get(bare)
    if c is None:
        raise BehaviourError(f"{where}: unknown condition {name!r} (known: {', '.join(_CONDITIONS)}, "
                             "[!Cond] for a sensed condition's - outcome, Action.start/.end/.fail)")
    if negated and not c.sensing:
        raise BehaviourError(f"{where}: {name!r}: only a sensed condition ({', '.join(x.value for x in _SENSING)}) has a - outcome")
    return Transition(tid, name, c, (not negated) if c.sensing else None)


def parse_pnml(text: str | bytes, source: str = "plan") -> PetriNet:
    """Read and check a plan from PNML text.

    Raises:
        BehaviourError: not XML, a DOCTYPE or entity, no net, a place or transition
            with no name or an unknown one, a duplicate id, an arc to a missing node or
            between two nodes of one kind, no initial marking, or a place whose action
            ends with no ``Done`` transition out of it.
    """
    raw = text.encode("utf-8") if isinstance(text, str) else bytes(text)
    if len(raw) > MAX_PLAN_BYTES:
        raise BehaviourError(f"{source}: {len(raw)} bytes is too large for a plan (at most {MAX_PLAN_BYTES})")
    try:
        # defusedxml refuses a DOCTYPE (and so any entity) whatever the file's encoding
        root = SafeET.fromstring(raw, forbid_dtd=True, forbid_entities=True, forbid_external=True)
    except DefusedXmlException:
        raise BehaviourError(f"{source}: DOCTYPE and entity declarations are not allowed in a plan") from None
    except ET.ParseError as exc:
        raise BehaviourError(f"{source}: not well-formed PNML XML ({exc})") from None
    nets = [root] if _local(root.tag) == "net" else [e for e in root.iter() if _local(e.tag) == "net"]
    if not nets:
        raise BehaviourError(f"{source}: no <net> element: a PNML file is <pnml><net>...</net></pnml>")
    net = nets[0]
    name = _text_of(_child(net, "name")) or net.get("id") or "plan"
    places: dict[str, Place] = {}
    transitions: list[Transition] = []
    arcs: list[Arc] = []
    ids: set[str] = set()
    for el in net.iter():
        kind = _local(el.tag)
        if kind not in ("place", "transition", "arc"):
            continue
        eid = el.get("id")
        if not eid:
            raise BehaviourError(f"{source}: a <{kind}> has no id")
        if eid in ids:
            raise BehaviourError(f"{source}: id {eid!r} is used twice")
        ids.add(eid)
        where = f"{source}: {kind} {eid!r}"
        if kind == "arc":
            src, tgt = el.get("source"), el.get("target")
            if not src or not tgt:
                raise BehaviourError(f"{where}: an arc needs a source and a target")
            weight = _count(_text_of(_child(el, "inscription")), "arc weight", where, 1)
            arcs.append(Arc(eid, src, tgt, weight))
            continue
        label = _text_of(_child(el, "name"))
        if not label:
            raise BehaviourError(f"{where} has no name: name it by its "
                                 f"{'action or state' if kind == 'place' else 'condition'}")
        if kind == "place":
            initial = _count(_text_of(_child(el, "initialMarking")), "initial marking", where, 0)
            places[eid] = _place(eid, label, initial, where)
        else:
            transitions.append(_transition(eid, label, where))
    tids = {t.id for t in transitions}
    for a in arcs:
        for end in (a.source, a.target):
            if end not in places and end not in tids:
                raise BehaviourError(f"{source}: arc {a.id!r} refers to {end!r}, which is no place or transition")
        if (a.source in places) == (a.target in places):
            raise BehaviourError(f"{source}: arc {a.id!r} joins two "
                                 f"{'places' if a.source in places else 'transitions'}; "
                                 "an arc goes from a place to a transition or back")
    pn = PetriNet(name, places, tuple(transitions), tuple(arcs), source)
    if not places:
        raise BehaviourError(f"{source}: the net has no places")
    if not any(p.initial for p in places.values()):
        raise BehaviourError(f"{source}: no initial marking: give a place a token "
                             "(<initialMarking><text>1</text></initialMarking>)")
    for t in transitions:
        if not pn.inputs(t):
            raise BehaviourError(f"{source}: transition {t.id!r} ({t.name}) has no input place")
    for t in transitions:
        if t.action is not None and t.condition is not Condition.START and any(ip.action is not t.action for ip, _ in pn.inputs(t)):
            raise BehaviourError(f"{source}: transition {t.id!r} ({t.name}) may only leave places of {t.action.value}")
    for p in places.values():
        outs = [tr for tr in transitions if any(ip.id == p.id for ip, _ in pn.inputs(tr))]
        sensed = p.action.senses if p.action is not None else None
        if sensed is not None:
            got = {tr.outcome for tr in outs if tr.condition is sensed}
            if got != {True, False}:
                raise BehaviourError(f"{source}: sensing place {p.name!r} needs both outcomes out of it: "
                                     f"[{sensed.value}] and [!{sensed.value}]")
        elif p.ends and not any(tr.condition is Condition.DONE for tr in outs):
            raise BehaviourError(f"{source}: place {p.name!r} ends by itself but no Done "
                                 "transition leaves it: its token would be stuck")
    return pn


def load_plan(path: str | Path) -> PetriNet:
    """Read and check the plan in a PNML file (see :func:`parse_pnml`)."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise BehaviourError(f"cannot read plan {p}: {exc.strerror or exc}") from None
    return parse_pnml(data, str(p))


_default: PetriNet | None = None


def default_plan() -> PetriNet:
    """The bundled acquisition plan (read once)."""
    global _default
    if _default is None:
        _default = load_plan(DEFAULT_PLAN)
    return _default


# ----- running -----------------------------------------------------------------

class PlanRun:
    """The token game of one plan: the marking, and firing by condition."""

    def __init__(self, net: PetriNet):
        self.net = net
        self.marking: Counter = net.initial_marking()
        self.fired: list[Transition] = []

    def marked(self) -> list[Place]:
        """The places holding a token, in file order."""
        return [p for pid, p in self.net.places.items() if self.marking.get(pid, 0) > 0]

    def is_marked(self, name: str) -> bool:
        """Whether some place whose name (or whose name before the dot) is ``name`` holds a token."""
        return any(p.name == name or p.name.split(".")[0] == name for p in self.marked())

    def in_state(self, state: State) -> bool:
        return any(p.state is state for p in self.marked())

    def enabled(self, condition: Condition, place: Place | None = None) -> Transition | None:
        """The transition ``condition`` would fire now (one leaving ``place``, if given), or None."""
        for t in self.net.transitions:
            if t.condition is not condition:
                continue
            ins = self.net.inputs(t)
            if place is not None and all(p.id != place.id for p, _ in ins):
                continue
            if all(self.marking.get(p.id, 0) >= w for p, w in ins):
                return t
        return None

    def fire(self, condition: Condition, place: Place | None = None) -> Transition | None:
        """Fire the first enabled transition named ``condition`` (leaving ``place``, if
        given); None when none is enabled."""
        t = self.enabled(condition, place)
        if t is None:
            return None
        return self._fire(t)

    def _enabled(self, t: Transition) -> bool:
        return all(self.marking.get(p.id, 0) >= w for p, w in self.net.inputs(t))

    def _fire(self, t: Transition) -> Transition:
        for p, w in self.net.inputs(t):
            self.marking[p.id] -= w
            if self.marking[p.id] <= 0:
                del self.marking[p.id]
        for p, w in self.net.outputs(t):
            self.marking[p.id] += w
        self.fired.append(t)
        return t

    def finish(self, place: Place, ok: bool) -> Transition | None:
        """End the action of ``place``: a sensing action fires the branch of its outcome
        ``ok`` (+ or -), another fires Done (``A.end``), or Failed when ``ok`` is false and
        the plan has a Failed out of it.  None when nothing could fire."""
        sensed = place.action.senses if place.action is not None else None
        if sensed is not None:
            t = next((t for t in self.net.transitions if t.condition is sensed and t.outcome is ok
                      and any(p.id == place.id for p, _ in self.net.inputs(t))), None)
            return self._fire(t) if t is not None and self._enabled(t) else None
        cond = Condition.DONE if ok or self.enabled(Condition.FAILED, place) is None else Condition.FAILED
        return self.fire(cond, place)

    def interrupt(self, condition: Condition) -> Transition | None:
        """Preempt the executing action an interrupt ``condition`` leaves from; None if none."""
        return self.fire(condition)

    def starts(self) -> list[Transition]:
        """Fire every enabled start transition (``A.start``), in file order, until none is."""
        fired = []
        while self.enabled(Condition.START) is not None and len(fired) < 100:
            fired.append(self.fire(Condition.START))
        return [t for t in fired if t is not None]

    def entered(self, t: Transition) -> list[Place]:
        """The output places of a fired transition."""
        return [p for p, _ in self.net.outputs(t)]

    def context(self) -> Context:
        """The grammar set of the current state: confirmation before categorization before motion."""
        contexts = {p.context for p in self.marked()}
        for c in (Context.CONFIRMATION, Context.CATEGORIZATION):
            if c in contexts:
                return c
        return Context.MOTION

    def reset(self) -> None:
        self.marking = self.net.initial_marking()
        self.fired.clear()

