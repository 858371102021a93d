"""The paper's loop on the simulated robot: the Petri Net Plan, the dialogue and the map update.

:class:`RobotSession` joins the parts (paper 000, section V):

* the plan (:mod:`semmap.behaviour`) decides what each user condition does in the
  current state and which grammar set is loaded;
* the language part's :class:`semmap.dialogue.Dialogue` parses and grounds
  commands; its :class:`~semmap.dialogue.Executor` is :class:`RobotExecutor`,
  which turns each grounded command into the plan's condition and carries the
  action out on :class:`sim.robot.SimRobot`;
* acquisition: a command whose place or object is unknown makes the robot ask
  for help ("I don't know where the printer is. Can you show me?"); the user
  leads it ("follow me"), points (``[points at printer1]``: the dot detector
  sees the dot), names the object ("this is the printer"); the robot builds the
  instance signature and asks "Is this the printer?"; on "yes" the object goes
  into the KB and, incrementally, into the cell map (:func:`mapping.build.add_object`)
  in one journaled transaction; "no" adds nothing;
* an object that moves ("the printer is now in the lab", or tagged again
  elsewhere) gets new facts and cells; its old pose stays as
  ``object_history(Name, pose(X, Y, Theta), Timestamp)``;
* the robot's pose is world knowledge: ``robot_pose/1`` is rewritten after each
  motion, so the next session starts where this one ended; ``home_pose/1`` is
  where "go home" leads.

Script lines in square brackets are stage directions for the simulated world
(see :data:`STAGE_HELP`): ``[walks to printer1]``, ``[points at printer1]``,
``[moves printer1 to laboratory]``.
"""

from __future__ import annotations

import math
import re
import time
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any, Callable, Iterable

from grammars.frames import Frame, FrameName, ParseError
from grammars.parser import Context, Parser, default_parser
from kb.errors import SemmapError
from kb.grounding import Action as GAction
from kb.grounding import ground, ground_phrase, leads_the_speaker, normalise_phrase, says_nothing, symbol_phrase
from kb.terms import Compound, Var, term
from mapping.build import SemanticMap, add_object, build_world_map
from mapping.occupancy import MapError
from mapping.planning import NoRouteError, plan_route
from mapping.tags import ObjectTag, Tags, words
from semmap.behaviour import Condition, PetriNet, Place, PlanRun, State, Action, default_plan
from semmap.dialogue import Dialogue, Turn, as_wish, with_unknown
from semmap.mentions import Mentions
from semmap.nearby import come_here, go_back, is_come_here, is_going_back, is_leaving, is_short_move, leave, move
from semmap.questions import about_the_map
from semmap.placego import drive_over_places, with_place_route
from semmap.pnpexec import SAYS, after_action, look_for_person, person_lost, preempted, schedule
from sim.robot import DotObservation, SimError, SimRobot, load_scene

__all__ = ["RobotError", "Signature", "RobotExecutor", "RobotSession", "world_semantic_map",
           "default_home", "STAGE_HELP", "GREETING"]

GREETING = "Hello! I am ready: tell me where to go, or say 'follow me' and show me something new."

STAGE_HELP = ("stage directions: [walks to TARGET] (the user walks there; a following robot "
              "follows), [points at OBJECT] (the user points the laser at a scene object), "
              "[moves OBJECT to TARGET] (someone carries a scene object elsewhere), [says \"TEXT\" after N m] "
              "(the user says TEXT once the robot has driven N m of its next drive); TARGET is an "
              "area, an object or X,Y")

_MOVED = re.compile(r"^(?P<theme>.+?)\s+(?:is|are|'s)\s+now\s+(?P<loc>(?:in|at|inside|into)\s+.+?)\s*[.!]?$",
                    re.IGNORECASE)
_STAGE = re.compile(r"^\[\s*(?P<verb>walks\s+to|points\s+at|moves)\s+(?P<rest>[^\]]+?)\s*\]$", re.IGNORECASE)
_TURNS = {Action.TURN_LEFT: (math.pi / 2, "Turning left."), Action.TURN_RIGHT: (-math.pi / 2, "Turning right."),
          Action.TURN_180: (math.pi, "Turning around.")}
_OPPOSITES = {"open": "closed", "closed": "open", "on": "off", "off": "on"}
_SAME_PLACE = 0.5  # metres: a re-tagged object nearer than this to its known pose has not moved


class RobotError(SemmapError):
    """The robot session cannot start (a world without a map, a bad start pose)."""


@dataclass(frozen=True)
class Signature:
    """An instance signature made from the dot, the robot pose and the user's words.

    Attributes:
        name: the object's symbol (new: the class's name + a number, ``printer1``).
        cls: its class.
        phrase: what the user called it ("printer").
        x, y, theta: its measured pose (map frame).
        size: (width, depth, height) of its class.
        known: it is an object the world already holds (tagged again).
        old_pose: its known pose, when ``known``.
        properties: its own properties (kept when it is tagged again).
    """

    name: str
    cls: str
    phrase: str
    x: float
    y: float
    theta: float
    size: tuple[float, float, float]
    known: bool = False
    old_pose: tuple[float, float, float] | None = None
    properties: tuple[tuple[str, Any], ...] = ()

    @property
    def moved(self) -> bool:
        return self.old_pose is not None and math.hypot(self.x - self.old_pose[0], self.y - self.old_pose[1]) >= _SAME_PLACE

    def tag(self) -> ObjectTag:
        label = self.phrase if self.phrase and self.phrase != words(self.cls) else None
        return ObjectTag(self.name, self.cls, round(self.x, 3), round(self.y, 3), round(self.theta, 4),
                         tuple(round(s, 3) for s in self.size), self.properties, label)


# ----- the world's map, reconciled with the KB -----------------------------------

def _num(v: Any) -> float:
    return float(v)


def _kb_objects(kb: Any) -> dict[str, ObjectTag]:
    """The objects the KB holds, as tags (the KB is the truth; tags.yaml is derived)."""
    out: dict[str, ObjectTag] = {}
    for a in kb.query(term("object", Var("O"), Var("P"), Var("Q"))):
        name, pose, props = a["O"], a["P"], a["Q"]
        if not isinstance(name, str) or not isinstance(pose, Compound):
            continue
        cls = kb.query_one(term("instance_of", name, Var("C")))
        if not cls:
            continue
        size = (0.5, 0.5, 0.5)
        own = []
        for p in props if isinstance(props, list) else []:
            if isinstance(p, Compound) and p.functor == "-" and p.arity == 2:
                k, v = p.args
                if k == "size" and isinstance(v, Compound):
                    size = tuple(_num(s) for s in v.args)
                elif isinstance(k, str) and isinstance(v, (str, int, float)):
                    own.append((k, {"true": True, "false": False}.get(v, v) if isinstance(v, str) else v))
        labels = [getattr(b["L"], "value", b["L"]) for b in kb.query(term("label", name, Var("L")))]
        phrase = words(cls["C"])
        extra = next((lab for lab in labels if isinstance(lab, str) and lab != phrase), None)
        x, y, th = (_num(v) for v in pose.args)
        out[name] = ObjectTag(name, cls["C"], x, y, th, size, tuple(own), extra)
    return out


def world_semantic_map(kb: Any) -> SemanticMap:
    """The semantic map of an open, built world, its objects as the KB holds them.

    If a crash left ``tags.yaml`` behind the journal (the facts are committed first,
    the derived files after), the map is rebuilt from the KB's objects and the
    derived files are written again.

    Raises:
        RobotError: the world has no metric map.
    """
    from semmap.cli_mapping import load_world_map, update_world_map
    from mapping.build import Update
    world = Path(kb.path)
    if not (world / "map.yaml").is_file() or not (world / "tags.yaml").is_file():
        raise RobotError(f"{world} has no map: build it first (`semmap build -w {world} MAP.yaml TAGS.yaml` "
                         f"or `semmap init -w {world} --example office`)")
    sm = load_world_map(world)
    objects = _kb_objects(kb)
    by_file = {o.name: o for o in sm.tags.objects}
    if all(by_file.get(n) is not None and _same(by_file[n], o) for n, o in objects.items()) \
            and set(by_file) <= set(objects):
        return sm
    order = [o.name for o in sm.tags.objects if o.name in objects] + \
        [n for n in objects if n not in by_file]
    tags = Tags(sm.tags.areas, tuple(objects[n] for n in order), sm.tags.source)
    sm = build_world_map(sm.map, tags, robot_radius=sm.robot_radius, grid=sm.grid)
    if not kb.readonly:
        update_world_map(kb, Update(sm, (), (), ()))
    return sm


def _same(a: ObjectTag, b: ObjectTag) -> bool:
    return a.type == b.type and abs(a.x - b.x) < 1e-3 and abs(a.y - b.y) < 1e-3 and abs(a.theta - b.theta) < 1e-3


def default_home(kb: Any, sm: SemanticMap) -> tuple[float, float, float]:
    """Where a world without ``home_pose/1`` has the robot's home: the hub.

    The hub is the dynamic node of the area with the most doors (the office
    corridor; ties: the first area of the tags), or its tag when it has no node.

    Raises:
        RobotError: the world has no areas.
    """
    doors: dict[str, int] = {}
    for a in kb.query(term("door_between", Var("D"), Var("A"), Var("B"))):
        for k in ("A", "B"):
            doors[a[k]] = doors.get(a[k], 0) + 1
    areas = [a.name for a in sm.tags.areas]
    if not areas:
        raise RobotError(f"{kb.path} has no areas: the robot has no place to call home")
    hub = max(areas, key=lambda n: (doors.get(n, 0), -areas.index(n)))
    node = sm.dynamic_node(hub)
    if node is not None:
        n = sm.topology.nodes[node]
        return (float(n["x"]), float(n["y"]), float(n["theta"]))
    tag = sm.tags.area(hub)
    return (tag.x, tag.y, tag.theta)


# ----- the executor the dialogue drives ------------------------------------------

class RobotExecutor:
    """The language part's Executor, backed by the plan and the simulated robot."""

    def __init__(self, session: "RobotSession"):
        self.session = session

    def go_to(self, target: str, pose: Compound | None) -> str:
        return self.session.command(Condition.GO_TO_PLACE, target=target, pose=pose)

    def inspect(self, symbol: str, pose: Compound | None, state: str | None) -> str:
        """Drive to ``symbol`` and answer whether it is in ``state`` from the KB (the plan's Inspect)."""
        s = self.session
        return s.command(Condition.INSPECT, target=s._name(symbol), pose=pose, symbol=symbol, state=state)

    def status(self) -> str:
        """What the robot is doing, for "what are you doing?"."""
        s = self.session
        area = s.sm.area_of(s.sim.x, s.sim.y)
        where = f" in {s._name(area)}" if area else ""
        if s.following:
            return f"I am following you{where}."
        if s.run.in_state(State.TAGGING):
            return f"I am waiting{where} for you to tell me what you are pointing at."
        if s.run.in_state(State.CONFIRM) or s.run.in_state(State.HELP):
            return f"I am waiting{where} for your answer to my question."
        if s.run.in_state(State.STOPPED):
            return f"I am stopped{where}: say 'go on' to go on."
        return f"I am standing{where}, waiting for a command."

    def carry_out(self, frame: Frame) -> tuple[str, str] | None:
        """(action, reply) for a frame the robot drives itself (semmap/nearby.py): a short move,
        "come here", "go back"; None for any other frame."""
        if is_come_here(frame):
            return "GO_TO", come_here(self.session)
        if is_going_back(frame):
            return "GO_TO", go_back(self.session)
        if is_short_move(frame):
            return "MOVE", move(self.session, frame)
        if is_leaving(frame):
            return "GO_TO", leave(self.session, frame)
        return None

    def follow(self) -> str:
        return self.session.command(Condition.FOLLOW_ME)

    def turn(self, direction: str) -> str:
        d = normalise_phrase(direction or "")
        cond = Condition.LOOK_RIGHT if "right" in d else Condition.LOOK_BACK if \
            any(w in d for w in ("around", "back", "180")) else Condition.LOOK_LEFT
        return self.session.command(cond)

    def home(self) -> str:
        return self.session.command(Condition.HOME)

    def stop(self) -> str:
        return self.session.command(Condition.STOP)

    def resume(self) -> str:
        return self.session.command(Condition.RESUME)


class _StateParser:
    """The parser, with the robot state's grammar set first for commands."""

    def __init__(self, parser: Parser, session: "RobotSession"):
        self.parser, self.session = parser, session

    def parse(self, text: str, context: Context | str | None = None) -> list[Frame]:
        ctx = Context.of(context)
        if ctx is None or ctx is Context.MOTION:
            ctx = self.session.context()
        return self.parser.parse(text, ctx)


_REFUSALS = {
    Condition.STOP: "I am standing still already.",
    Condition.RESUME: "There is nothing to go on with: I am not following anyone.",
    Condition.DOT_SEEN: "I see the dot, but first answer my question.",
    Condition.OBJECT_TAGGED: "Point at it with the laser first, so that I can see where it is; "
                             "then tell me what it is.",
}


# ----- the session -------------------------------------------------------------------

class RobotSession:
    """The robot's side of a session over one open, built world.

    Args:
        kb: the open (writable) world.
        plan: the Petri Net Plan (default: the bundled acquisition plan).
        scene: the objects present in the building (default: the world's ``scene.yaml``).
        seed: seeds the simulated sensors.
        parser: the grammar sets (default: the process-wide parser).
        record_start: write ``home_pose/1`` (when the world has none) and ``robot_pose/1``
            at once; False writes nothing until the robot first moves (a web view that
            only looks must leave the world as it was).
    """

    def __init__(self, kb: Any, *, plan: PetriNet | None = None, scene: Iterable[ObjectTag] | None = None,
                 seed: int = 0, parser: Parser | None = None, record_start: bool = True):
        self.kb = kb
        self.world = Path(kb.path)
        self.sm = world_semantic_map(kb)
        # every file read (a bad one is an error) before anything is written
        objs = list(scene) if scene is not None else list(load_scene(self.world / "scene.yaml"))
        self.home = self._home_pose(record=record_start)
        start = self._pose_fact("robot_pose") or self.home
        try:
            self.sim = SimRobot(self.sm, start, objs, seed=seed)
        except SimError:
            self.sim = SimRobot(self.sm, self.home, objs, seed=seed)
        self._saved_pose = self._pose_fact("robot_pose")
        if record_start:
            self._save_pose()
        elif self._saved_pose is None:
            # nothing to write until the robot moves: it stands where a new session starts
            self._saved_pose = (round(self.sim.x, 3), round(self.sim.y, 3), round(self.sim.theta, 4))
        self.run = PlanRun(plan or default_plan())
        self.parser = _StateParser(parser or default_parser(), self)
        self.dialogue = Dialogue(kb, RobotExecutor(self), self.parser)  # type: ignore[arg-type]
        self.dialogue.routes = self._question_route  # "how far is the lab?", "how do I get to ...?"
        self.mentions = Mentions(kb)  # what "it", "that", "there" in a question refer to
        self.observation: DotObservation | None = None
        self.signature: Signature | None = None
        self.following = False
        self._payload: dict[str, Any] = {}
        self.log: list[Turn] = []
        self._started = False
        self.place_route: dict | None = None  # the ANG route of the last go-to (semmap/placego.py)
        self.scheduled: str | None = None  # said while the next drive runs (semmap/pnpexec.py)
        self.queued: str | None = None  # said while an action that cannot be interrupted ran
        self.on_goal: Callable[[tuple[float, ...]], None] | None = None
        """Called with each go-to goal (x, y, theta, map frame) the route reaches."""

    # -- poses in the KB
    def _pose_fact(self, name: str) -> tuple[float, float, float] | None:
        a = self.kb.query_one(term(name, Var("P")))
        p = a["P"] if a else None
        if isinstance(p, Compound) and p.functor == "pose" and p.arity == 3:
            return tuple(float(v) for v in p.args)  # type: ignore[return-value]
        return None

    def _home_pose(self, record: bool = True) -> tuple[float, float, float]:
        home = self._pose_fact("home_pose")
        if home is not None:
            return home
        home = default_home(self.kb, self.sm)
        if record and not self.kb.readonly:
            self.kb.assert_(term("home_pose", term("pose", *home)))
        return home

    def _save_pose(self) -> None:
        """Write robot_pose/1 when the robot has moved (one journaled transaction)."""
        p = (round(self.sim.x, 3), round(self.sim.y, 3), round(self.sim.theta, 4))
        if self._saved_pose is not None and all(abs(a - b) < 1e-3 for a, b in zip(p, self._saved_pose)):
            return
        with self.kb.transaction():
            self.kb.retract_all(term("robot_pose", Var("_")))
            self.kb.assert_(term("robot_pose", term("pose", *p)))
        self._saved_pose = p

    # -- a server's hooks: another handle of the world, a go-to without words
    def attach(self, kb: Any, *, changed: bool = True) -> None:
        """Go on over ``kb``, another open handle of the same world.

        A server that opens the world for writing only while it answers a request
        (so that other commands can write between requests) calls this with each new
        handle.  The plan's marking, the dialogue's open question, the person and
        the observation stay.  With ``changed`` (another process wrote meanwhile)
        the semantic map is taken again from the KB (the simulator restarts at the
        robot's pose when the metric map itself changed), and the robot is put where
        ``robot_pose/1`` now says, when that is free space.
        """
        self.kb = kb
        self.dialogue.kb = kb
        if not changed:
            return
        import numpy as np
        self.sm = world_semantic_map(kb)
        self.home = self._home_pose(record=False)
        pose = (self.sim.x, self.sim.y, self.sim.theta)
        fact = self._pose_fact("robot_pose")
        if fact is not None and (self._saved_pose is None or
                                 any(abs(a - b) > 1e-3 for a, b in zip(fact, self._saved_pose))):
            pose = fact
        if self.sm.map.free.shape != self.sim.map.free.shape or not np.array_equal(self.sm.map.free, self.sim.map.free):
            scene = list(self.sim.scene.values())
            try:
                self.sim = SimRobot(self.sm, pose, scene, seed=self.sim.seed)
            except SimError:
                self.sim = SimRobot(self.sm, self.home, scene, seed=self.sim.seed)
            self.following = False
        else:
            self.sim.set_map(self.sm)
            if pose is fact and self.sim.free(fact[0], fact[1]):
                self.sim.x, self.sim.y = float(fact[0]), float(fact[1])
                self.sim.theta = math.atan2(math.sin(fact[2]), math.cos(fact[2]))
                self.sim.trail.append((self.sim.x, self.sim.y))
        if fact is not None:
            self._saved_pose = tuple(fact)  # type: ignore[assignment]

    def go_to(self, symbol: str) -> Turn:
        """Send the robot to a known area, object or place, as a go-to button does.

        The same as saying "go to ..." with the referent already chosen: an open
        question is dropped first, as a new command drops it, then the plan's
        ``GoToPlace`` fires (or the robot says why it cannot).
        """
        if not self._started:
            self.start()
        lead = ""
        if self.run.in_state(State.CONFIRM) or self.run.in_state(State.HELP):
            dropped = self.signature
            self.command(Condition.NO)
            self.signature = None
            lead = f"(I forget {self._the_phrase(dropped.phrase)}.) " if dropped else ""
        elif self.run.in_state(State.TAGGING):
            self.command(Condition.NO)
            lead = "(I stop tagging.) "
        self.dialogue.pending = None
        self.place_route = None
        name = self._name(symbol)
        a = self.kb.query_one(term("position", symbol, Var("P")))
        if a is None:
            reply = f"I do not know where {name} is."
        else:
            reply = self.command(Condition.GO_TO_PLACE, target=name, pose=a["P"], symbol=symbol)
        turn = with_place_route(self, Turn(f"go to {name}", action=GAction.GO_TO.value, reply=lead + reply))
        self._save_pose()
        self.log.append(turn)
        return turn

    # -- the plan
    def context(self) -> Context:
        """The grammar set of the robot's state."""
        return self.run.context()

    def start(self) -> str:
        """Run the plan's first places (CWelcome greets); returns what the robot said."""
        said = []
        self._started = True
        for place in self.run.marked():
            said.append(self._enter(place))
        return " ".join(s for s in said if s)

    def command(self, cond: Condition, **payload: Any) -> str:
        """Fire ``cond`` and carry out the places it marks; the robot's reply."""
        t = self.run.fire(cond)
        if t is None:
            return self._refusal(cond)
        self._payload = payload
        said = []
        for place in self.run.entered(t):
            said.append(self._enter(place))
        said.append(after_action(self))
        self._save_pose()
        return " ".join(s for s in said if s)

    def _refusal(self, cond: Condition) -> str:
        if cond in (Condition.FOLLOW_ME, Condition.RESUME) and self.run.is_marked("FollowPerson"):
            return "I am following you already."
        if cond in _REFUSALS:
            return _REFUSALS[cond]
        states = ", ".join(p.name for p in self.run.marked()) or "no state"
        return f"I cannot do that now ({cond.value} in {states})."

    def _enter(self, place: Place) -> str:
        """Carry out a marked place; an ending one then fires Done (or Failed) onwards."""
        steps = 0
        said = []
        todo = [place]
        while todo:
            p = todo.pop(0)
            steps += 1
            if steps > 100:
                from semmap.behaviour import BehaviourError
                raise BehaviourError(f"{self.run.net.source}: the plan runs in a loop without waiting "
                                     f"(last place {p.name})")
            if not self.run.marking.get(p.id):
                continue  # an interrupt took its token meanwhile
            ok, text = self._perform(p)
            if text:
                said.append(text)
            if p.ends:  # Done / A.end, Failed / A.fail, or a sensing action's + / - branch
                t = self.run.finish(p, ok)
                if t is not None:
                    todo.extend(self.run.entered(t))
            for t in self.run.starts():  # A.start transitions the executor fires itself
                todo.extend(self.run.entered(t))
        return " ".join(said)

    def _perform(self, p: Place) -> tuple[bool, str]:
        pay = self._payload
        if p.state is State.WELCOME:
            return True, GREETING
        if p.state is State.TAGGING:
            self.following = False
            obs = self.observation
            return True, (f"I see the laser dot, {obs.distance:.1f} m away. What is it?" if obs else "")
        if p.state is State.CONFIRM:
            s = self.signature
            if s is None:
                return True, ""
            q = f"Is this {self._the_phrase(s.phrase)}?"
            if s.known and s.moved:
                q += f" I knew it {self._where(s.old_pose)}: I will move it here."
            return True, q
        if p.state is State.STOPPED:
            self.following = False
            return True, "Stopped."
        if p.state is State.HELP:
            return True, ""
        a = p.action
        if a is Action.WAIT:
            self.following = False
            return True, ""
        if a is Action.FOLLOW_PERSON:
            return True, self._start_following()
        if a is Action.LOOK_FOR_PERSON:
            return look_for_person(self)
        if a in _TURNS:
            angle, text = _TURNS[a]
            self.sim.turn(angle)
            return True, text
        if a is Action.SAY:
            return True, str(pay.get("say", ""))
        if a is Action.GO_TO_PLACE:
            return self._drive(pay.get("pose"), str(pay.get("target") or "there"))
        if a is Action.GO_HOME:
            ok, text = self._drive(term("pose", *self.home), "home")
            return ok, "I am home." if ok else text
        if a is Action.INSPECT:
            ok, text = self._drive(pay.get("pose"), str(pay.get("target") or "there"))
            if not ok:
                return ok, text
            return True, text + " " + self._inspect_answer(pay)
        if a is Action.ADD_OBJECT:
            return self._commit()
        return True, ""

    # -- actions
    def _start_following(self) -> str:
        was = self.following
        self.following = True
        person = self.sim.person
        if person is None or math.hypot(person.x - self.sim.x, person.y - self.sim.y) > 3.0 \
                or not self.sim.line_free((self.sim.x, self.sim.y), (person.x, person.y)):
            try:
                self.sim.spawn_person()
            except SimError as exc:
                return f"I cannot see you: {exc}."
        if was:
            return ""
        return "I am following you."

    def _drive(self, pose: Any, target: str) -> tuple[bool, str]:
        if not (isinstance(pose, Compound) and pose.arity >= 2):
            return False, f"I do not know where {target} is."
        over_places = drive_over_places(self, pose, target, self._payload.get("symbol") or self._symbol_of(target))
        if over_places is not None:  # the world's place graph holds the target: paper 001's go-to
            self._save_pose()
            return over_places
        goal = tuple(float(v) for v in pose.args[:3])
        try:
            route = self.sim.go_to(goal)
        except (NoRouteError, SimError) as exc:
            return False, f"I cannot get to {target}: {exc}."
        if self.sim.halted:  # the user spoke while the robot drove
            return preempted(self, target, lambda: self._drive(pose, target))
        if self.on_goal is not None:  # a real robot's navigation takes the goal (semmap ros)
            self.on_goal(goal)
        self._save_pose()
        syms = ground_phrase(self.kb, target).symbols if target.startswith("the ") else []
        prep = "in" if len(syms) == 1 and self.sm.tags.area(syms[0]) is not None else "at"
        return True, f"I am {prep} {target} ({route.length:.1f} m)."

    def _symbol_of(self, phrase: str) -> str | None:
        """The one symbol ``phrase`` (as :meth:`_name` says it) grounds to, or None."""
        syms = ground_phrase(self.kb, phrase).symbols if phrase and phrase != "home" else []
        return syms[0] if len(syms) == 1 else None

    def _inspect_answer(self, pay: dict) -> str:
        sym, state, name = pay.get("symbol"), str(pay.get("state") or ""), str(pay.get("target") or "it")
        key = normalise_phrase(state).split()[-1] if normalise_phrase(state) else ""
        key = {"is": "", "are": ""}.get(key, key)
        if not sym or not key:
            return f"I am looking at {name}."
        a = self.kb.query_one(term("property", sym, key, Var("V")))
        if a is None and key in _OPPOSITES:
            # "is it closed?" answered from open-false
            b = self.kb.query_one(term("property", sym, _OPPOSITES[key], Var("V")))
            if b is not None and b["V"] in ("true", "false", True, False):
                a = {"V": "false" if b["V"] in ("true", True) else "true"}
        if a is None:
            return f"I cannot tell whether {name} is {key}: the map has no {key!r} for it."
        v = a["V"]
        cap = name[:1].upper() + name[1:]
        if v in ("true", True):
            return f"{cap} is {key}."
        if v in ("false", False):
            opposite = _OPPOSITES.get(key)
            return f"{cap} is {opposite}." if opposite else f"{cap} is not {key}."
        return f"{cap}'s {key} is {v}."

    # -- knowledge
    def _the_phrase(self, phrase: str) -> str:
        return f"the {phrase}" if phrase else "it"

    def _where(self, pose: tuple[float, float, float] | None) -> str:
        if pose is None:
            return "somewhere else"
        area = self.sm.area_of(pose[0], pose[1])
        return f"in {self._name(area)}" if area else f"at ({pose[0]:.1f}, {pose[1]:.1f})"

    def _name(self, symbol: str | None) -> str:
        if not symbol:
            return "nowhere"
        a = self.kb.query_one(term("label", symbol, Var("L")))
        lab = getattr(a["L"], "value", a["L"]) if a else None
        return f"the {lab}" if isinstance(lab, str) else f"the {symbol_phrase(symbol)}"

    def _class_size(self, cls: str) -> tuple[float, float, float] | None:
        a = self.kb.query_one(term("property", cls, "size", Var("S")))
        s = a["S"] if a else None
        if isinstance(s, Compound) and s.functor == "size" and s.arity == 3:
            try:
                return tuple(float(v) for v in s.args)  # type: ignore[return-value]
            except (TypeError, ValueError):
                return None
        return None

    def _new_name(self, cls: str) -> str:
        base = cls[:1].lower() + cls[1:]
        used = {a["O"] for a in self.kb.query(term("object", Var("O"), Var("_P"), Var("_Q")))}
        used |= {a["A"] for a in self.kb.query(term("area", Var("A")))}
        used |= {a["S"] for a in self.kb.query(term("label", Var("S"), Var("_L")))}
        n = 1
        while f"{base}{n}" in used:
            n += 1
        return f"{base}{n}"

    def _signature(self, cls: str, phrase: str, obs: DotObservation) -> Signature:
        words_ = normalise_phrase(phrase)
        size = self._class_size(cls)
        op = obs.object_pose(size)
        definite = phrase.strip().lower().startswith(("the ", "my ", "our "))
        found = [s for s in ground_phrase(self.kb, phrase).symbols
                 if self.kb.ask(term("object", s, Var("_P"), Var("_Q")))]
        if definite and len(found) == 1:
            name = found[0]
            old = self.sm.tags.object(name)
            old_pose = (old.x, old.y, old.theta) if old else self._object_pose(name)
            if old is not None:
                size = size or old.size
            return Signature(name, old.type if old else cls, words_, op.x, op.y, op.theta,
                             tuple(size or (0.5, 0.5, 0.5)), True, old_pose, old.properties if old else ())
        return Signature(self._new_name(cls), cls, words_, op.x, op.y, op.theta, tuple(size or (0.5, 0.5, 0.5)))

    def _object_pose(self, name: str) -> tuple[float, float, float] | None:
        a = self.kb.query_one(term("object", name, Var("P"), Var("_Q")))
        p = a["P"] if a else None
        return tuple(float(v) for v in p.args) if isinstance(p, Compound) else None  # type: ignore[return-value]

    def _put(self, tag: ObjectTag, old_pose: tuple[float, float, float] | None) -> None:
        """Add or move one object: the KB facts, its cells and the history in one transaction,
        then the derived files (tags.yaml, cellmap.json, ...)."""
        from semmap.cli_mapping import update_world_map
        update = add_object(self.sm, tag)
        with self.kb.transaction():
            if old_pose is not None:
                self.kb.assert_(term("object_history", tag.name, term("pose", *(float(v) for v in old_pose)),
                                     round(time.time(), 3)))
            update_world_map(self.kb, update)
        self.sm = update.map
        self.sim.set_map(self.sm)

    def _commit(self) -> tuple[bool, str]:
        s = self.signature
        self.signature = None
        self.observation = None
        if s is None:
            return False, "There is nothing to add."
        if s.known and not s.moved:
            return True, f"Thank you: {self._the_phrase(s.phrase)} is where I knew it."
        try:
            self._put(s.tag(), s.old_pose if s.known else None)
        except (MapError, SemmapError) as exc:
            return False, f"I could not add it to the map: {exc}"
        area = self.sm.object_areas.get(s.name)
        where = f" in {self._name(area)}" if area else ""
        if s.known:
            return True, f"Thank you: I moved {self._the_phrase(s.phrase)}{where} and keep where it was before."
        return True, f"Thank you: I added {self._the_phrase(s.phrase)} ({s.name}){where} to my map."

    # -- the entry point
    def handle(self, line: str) -> Turn:
        """Answer one script line (a command, an answer, a query or a stage direction).

        The plan is started first (see :meth:`start`) if it has not been."""
        if not self._started:
            self.start()
        self.place_route = None
        turn = with_place_route(self, self._handle((line or "").strip()))
        self._save_pose()
        self.mentions.note(turn)
        self.log.append(turn)
        return turn

    def _handle(self, text: str) -> Turn:
        if text.startswith("["):
            return self._stage(text)
        if text.startswith("?-"):
            return self._query(text)
        if not text:
            return self.dialogue.handle(text)
        if self.dialogue.proposal is not None:
            if self._yes_no(text) == "yes":
                # the user confirmed the fallback's reading: act on it as on a parsed command
                return self._act(text, self.dialogue.accept_proposal(), "", confirmed=True)
            return self.dialogue.handle(text)  # "no", or a new command instead
        lead = ""
        if self.run.in_state(State.CONFIRM) or self.run.in_state(State.HELP):
            answer = self._yes_no(text)
            if answer is not None:
                return self._answered(text, answer)
            asked = self._asked_meanwhile(text)
            if asked is not None:
                return asked  # a question about the map: answered, the robot's own question stays open
            # not an answer but a new command: the question is dropped
            dropped = self.signature
            self.command(Condition.NO)
            self.signature = None
            lead = f"(I forget {self._the_phrase(dropped.phrase)}.) " if dropped else ""
        elif self.run.in_state(State.TAGGING):
            pass
        if self.dialogue.pending is not None:
            if not self.dialogue.is_new_command(text):
                return self._prefixed(lead, self.dialogue.handle(text))
            self.dialogue.pending = None  # a new command instead of the answer: the question is dropped
        status = self.dialogue.status_turn(text, self.mentions)
        if status is not None:
            return self._prefixed(lead, status)
        m = _MOVED.match(text)
        if m:
            return self._prefixed(lead, self._moved(text, m.group("theme"), m.group("loc")))
        try:
            frames = self.parser.parse(as_wish(text) or text)  # "i want to go to the lab": take me there
        except ParseError:
            return self._prefixed(lead, self.dialogue.handle(text))
        return self._act(text, frames, lead)

    def _act(self, text: str, frames: list[Frame], lead: str, confirmed: bool = False) -> Turn:
        """Carry out parsed frames (or, ``confirmed``, the fallback's frames the user said yes to)."""
        if any(about_the_map(f) for f in frames):
            # a question answered from the KB, or a fact noted: the plan's state stays as it is
            return self._prefixed(lead, with_unknown(self.dialogue.act(text, self.mentions.resolve(frames)), frames))
        turn = self._act_on_the_robot(text, frames[0]) if len(frames) == 1 else None
        if turn is not None:
            return self._prefixed(lead, with_unknown(turn, frames))
        if self.run.in_state(State.TAGGING):
            self.command(Condition.NO)
            lead += "(I stop tagging.) "
        return self._prefixed(lead, self.dialogue.act(text, frames) if confirmed else self.dialogue.handle(text))

    def _act_on_the_robot(self, text: str, f: Frame) -> Turn | None:
        """A lone frame the robot itself handles (tagging, asking for help, inspecting), or None
        for one the dialogue handles."""
        if f.name is FrameName.CATEGORIZATION:
            return self._categorize(text, f)
        done = self.dialogue.executor.carry_out(f)
        if done is not None:  # "move forward two metres", "come here", "go back": driven, not just said
            return Turn(text, (f,), (), done[0], done[1])
        if f.name in (FrameName.MOTION, FrameName.ARRIVING, FrameName.INSPECTING) or leads_the_speaker(f):
            g = ground(self.kb, f)
            if not g.grounded and not g.candidates and g.action in (GAction.GO_TO, GAction.INSPECT) \
                    and not says_nothing(f.get(g.element or "GOAL")):
                return self._ask_help(text, f, g)
            if g.grounded and g.action is GAction.INSPECT:
                r = g.referents[0]
                reply = self.dialogue.executor.inspect(r.symbol, r.pose, f.get("DESIRED_STATE"))
                return Turn(text, (f,), (g,), g.action.value, reply)
        return None

    def _asked_meanwhile(self, text: str) -> Turn | None:
        """The answer to a question about the map said while the robot waits for a yes or no, or None."""
        try:
            frames = self.parser.parse(text, Context.QUESTION)
        except ParseError:
            return None
        if not frames or not all(f.question for f in frames):
            return None
        return self.dialogue.act(text, self.mentions.resolve(frames))

    def _question_route(self, source: Any, target: Any) -> Any:
        """The route a question asks about: from the robot (``source`` None) or from a named place."""
        return self.sim.plan(target) if source is None else plan_route(self.sm, source, target)

    def _prefixed(self, lead: str, turn: Turn) -> Turn:
        return replace(turn, reply=lead + turn.reply) if lead else turn

    def _yes_no(self, text: str) -> str | None:
        try:
            frames = self.parser.parse(text, Context.CONFIRMATION)
        except ParseError:
            return None
        if len(frames) == 1 and frames[0].name is FrameName.CONFIRMATION and not frames[0].get("LOCATION") \
                and not frames[0].get("THEME"):
            ans = (frames[0].get("ANSWER") or "").lower()
            if ans in ("yes", "no"):
                return ans
        return None

    def _answered(self, text: str, answer: str) -> Turn:
        if self.run.in_state(State.CONFIRM):
            if answer == "yes":
                reply = self.command(Condition.YES)
                return Turn(text, action="CONFIRM", reply=reply)
            dropped = self.signature
            self.command(Condition.NO)
            self.signature = None
            self.observation = None
            what = self._the_phrase(dropped.phrase) if dropped else "it"
            return Turn(text, action="CANCEL", reply=f"All right: I do not add {what}.")
        if answer == "yes":
            return Turn(text, action="FOLLOW", reply=self.command(Condition.YES))
        self.command(Condition.NO)
        return Turn(text, action="CANCEL", reply="All right.")

    def _ask_help(self, text: str, frame: Frame, g) -> Turn:
        element = g.element or ("GROUND" if frame.name is FrameName.INSPECTING else "GOAL")
        words_ = normalise_phrase(frame.get(element) or "") or "place"
        say = f"I don't know where the {words_} is. Can you show me?"
        hint = _domain_hint(self.kb, words_)
        if hint:
            say += f" ({hint}.)"
        if self.run.enabled(Condition.UNKNOWN) is None:
            return Turn(text, (frame,), (g,), "ASK", say, True)
        reply = self.command(Condition.UNKNOWN, say=say)
        return Turn(text, (frame,), (g,), "ASK", reply, True)

    def _categorize(self, text: str, frame: Frame) -> Turn:
        g = ground(self.kb, frame)
        if not self.run.in_state(State.TAGGING) or self.observation is None:
            return Turn(text, (frame,), (g,), "CATEGORIZE", _REFUSALS[Condition.OBJECT_TAGGED])
        if not g.grounded or not g.referents or not g.referents[0].cls:
            return Turn(text, (frame,), (g,), "ASK", g.question or "What kind of thing is it?", True)
        cls = g.referents[0].cls
        try:
            self.signature = self._signature(cls, frame.get("CATEGORY") or words(cls), self.observation)
        except SimError as exc:
            return Turn(text, (frame,), (g,), "ERROR", f"{exc}.")
        reply = self.command(Condition.OBJECT_TAGGED)
        return Turn(text, (frame,), (g,), "CATEGORIZE", reply, True)

    def _moved(self, text: str, theme: str, loc: str) -> Turn:
        objs = [s for s in ground_phrase(self.kb, theme).symbols if self.sm.tags.object(s) is not None]
        areas = [s for s in ground_phrase(self.kb, loc).symbols if self.sm.tags.area(s) is not None]
        if len(objs) != 1:
            what = normalise_phrase(theme)
            reply = (f"I don't know the {what}." if not objs else
                     f"Which {what}? I know {len(objs)} of them.")
            return Turn(text, action="BEING_LOCATED", reply=reply)
        if len(areas) != 1:
            return Turn(text, action="BEING_LOCATED", reply=f"I don't know {normalise_phrase(loc) or 'that place'}: "
                                                            "which room is it?")
        name, area = objs[0], areas[0]
        old = self.sm.tags.object(name)
        the = self._name(name)
        if self.sm.object_areas.get(name) == area:
            return Turn(text, action="BEING_LOCATED", reply=f"I know: {the} is in {self._name(area)}.")
        node = self.sm.dynamic_node(area)
        if node is not None:
            n = self.sm.topology.nodes[node]
            x, y = float(n["x"]), float(n["y"])
        else:
            t = self.sm.tags.area(area)
            x, y = t.x, t.y
        try:
            self._put(replace(old, x=round(x, 3), y=round(y, 3)), (old.x, old.y, old.theta))
        except (MapError, SemmapError) as exc:
            return Turn(text, action="BEING_LOCATED", reply=f"I could not move it: {exc}")
        return Turn(text, action="BEING_LOCATED",
                    reply=f"Thanks: {the} is now in {self._name(area)}. I put it in the middle of the room until "
                          "you show me where, and I keep where it was before.")

    query_timeout: float | None = None  # seconds a `?-` line may run (None: cli_common's default)

    def _query(self, text: str) -> Turn:
        from semmap.cli_common import script_query  # sandboxed, with a time and answer limit
        return Turn(text, action="QUERY", reply=script_query(self.kb, text, self.query_timeout))

    # -- stage directions
    def _stage(self, text: str) -> Turn:
        said = SAYS.match(text)
        if said:
            return schedule(self, text, said.group("text"), float(said.group("metres")))
        m = _STAGE.match(text)
        if not m:
            return Turn(text, action="STAGE", reply=f"(I do not understand the stage direction {text}: {STAGE_HELP}.)")
        verb = " ".join(m.group("verb").lower().split())
        rest = m.group("rest").strip()
        try:
            if verb == "walks to":
                return Turn(text, action="STAGE", reply=self._walk(rest))
            if verb == "points at":
                return Turn(text, action="STAGE", reply=self._point(rest))
            parts = re.split(r"\s+to\s+", rest, maxsplit=1)
            if len(parts) != 2:
                return Turn(text, action="STAGE", reply=f"(write it as [moves OBJECT to TARGET]: {STAGE_HELP}.)")
            obj = self.sim.scene_object(parts[0].strip())
            x, y = self._spot(parts[1].strip())
            moved = self.sim.move_scene_object(obj.name, x, y)
            return Turn(text, action="STAGE", reply=f"({moved.name} now stands at ({moved.x:.2f}, {moved.y:.2f}).)")
        except (SimError, NoRouteError, MapError) as exc:
            return Turn(text, action="STAGE", reply=f"({exc}.)")

    def _spot(self, target: str) -> tuple[float, float]:
        """A floor point for a stage direction's TARGET (area, object or X,Y)."""
        parts = [p.strip() for p in target.split(",")]
        if len(parts) == 2:
            try:
                return float(parts[0]), float(parts[1])
            except ValueError:
                pass
        obj = self.sim.scene.get(target) or self.sm.tags.object(target)
        if obj is not None:
            return self._beside(obj)
        syms = ground_phrase(self.kb, target).symbols
        sym = target if self.sm.tags.area(target) else (syms[0] if len(syms) == 1 else None)
        if sym is not None:
            a = self.kb.query_one(term("position", sym, Var("P")))
            if a:
                return float(a["P"].args[0]), float(a["P"].args[1])
        raise SimError(f"unknown target {target!r}: give an area, an object or X,Y")

    def _beside(self, obj: ObjectTag) -> tuple[float, float]:
        """Where a person stands to show an object: about a metre in front of it, to one side."""
        fx = obj.x + math.cos(obj.theta) * obj.size[1] / 2
        fy = obj.y + math.sin(obj.theta) * obj.size[1] / 2
        for d in (0.9, 1.2, 0.7, 1.5):
            for side in (0.6, -0.6, 0.9, -0.9, 0.3, -0.3):
                x = fx + d * math.cos(obj.theta) - side * math.sin(obj.theta)
                y = fy + d * math.sin(obj.theta) + side * math.cos(obj.theta)
                if self.sim.navigable(x, y):
                    return x, y
        return fx + math.cos(obj.theta), fy + math.sin(obj.theta)

    def _walk(self, target: str) -> str:
        goal = self._spot(target)
        if self.sim.person is None:
            self.sim.spawn_person()
        self.sim.walk_person(goal)
        if not self.following:
            p = self.sim.person
            p.x, p.y = goal
            p.path = []
            return "(you walk away; I stay here.)"
        r = self.sim.follow()
        area = self.sm.area_of(self.sim.x, self.sim.y)
        if r.lost:
            return person_lost(self, r.distance)
        return f"I followed you {r.distance:.1f} m" + (f", into {self._name(area)}." if area else ".")

    def _point(self, name: str) -> str:
        if self.run.enabled(Condition.DOT_SEEN) is None:
            return self._refusal(Condition.DOT_SEEN)
        try:
            obs = self.sim.look_at_dot(name)
        except SimError as exc:
            return f"{exc}."
        self.observation = obs
        self.following = False
        return self.command(Condition.DOT_SEEN)


def _domain_hint(kb: Any, phrase: str) -> str:
    """The domain's hint for an unknown thing: "printers are usually in an office"."""
    from kb.grounding import domain_hint  # the language part's own hint
    try:
        return domain_hint(kb, phrase)
    except SemmapError:
        return ""
