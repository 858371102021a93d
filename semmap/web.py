"""The web view of a world: a local HTTP server, a JSON API and one page.

``semmap serve -w W`` starts :class:`WebServer` (the standard library's
``ThreadingHTTPServer``) on 127.0.0.1.  The page (``semmap/web/``: HTML, JS,
CSS, no build step, no CDN) draws the metric map, rooms, cells, objects, doors,
the topological graph, the place graph when the world has one, the simulated
robot, the person with it and the path it last drove, a go-to button per area,
object and place, a command box, the simulated user's controls (walk to, point
the laser at) and, with ``--allow-prolog``, a Prolog query box.

The robot is one :class:`semmap.robot.RobotSession` per served world: the
paper's plan, dialogue and simulated robot.  Go-to buttons, commands and the
user's controls all go through it, so asking for help, following, tagging with
the laser dot and confirming work from the page as they do in ``semmap run``.

API (JSON in and out; every state-changing request is a POST carrying the
page's CSRF token in the ``X-CSRF-Token`` header):

==========================  ===================================================
``GET /``                   the page, with its token
``GET /api/world``          everything drawn (see :meth:`WorldView.world`)
``GET /api/version``        ``{"version": n}``: n grows when the world changes
``GET /api/map.png``        the occupancy map, row 0 at the top
``GET /api/rooms.png``      the areas, one translucent colour each
``POST /api/goto``          ``{"target": name}``: the robot drives there
``POST /api/command``       ``{"text": line}``: the turn (frames, grounding, reply)
``POST /api/walk``          ``{"target": name | [x, y]}``: the user walks there
``POST /api/point``         ``{"target": name}``: the user points the laser at it
``POST /api/query``         ``{"goal": text}``: only with ``--allow-prolog``
==========================  ===================================================

The server never holds the world's write lock between requests: it keeps a
read-only :class:`~kb.store.WorldKB` and opens the world for writing only
while a robot request runs (the session is attached to each new handle and
told when another process wrote meanwhile), so ``semmap tag`` or ``semmap
assert`` in another process still work; the page sees their changes through
the version counter, which follows the world files' size and mtime.  Every KB,
planning and simulator call runs on one worker thread (one Prolog engine, one
writer), whatever thread the request came in on.
"""

from __future__ import annotations

import concurrent.futures
import hmac
import http.server
import ipaddress
import json
import math
import os
import re
import secrets
import socket
from collections import deque
from pathlib import Path
from typing import Any, Callable
from urllib.parse import urlsplit

import cv2
import numpy as np

from kb.errors import KBError, SemmapError
from kb.store import JOURNAL, SNAPSHOT, WorldKB
from kb.terms import Compound, String, Var, term, to_json, to_text

__all__ = ["WebError", "WorldView", "WebServer", "make_server", "check_goal",
           "STATIC_DIR", "MAX_BODY", "MAX_TEXT"]

STATIC_DIR = Path(__file__).resolve().parent / "web"
"""The page's assets (index.html, app.js, style.css)."""

MAX_BODY = 8192
"""Bytes: the largest request body accepted."""

MAX_TEXT = 500
"""Characters: the longest command, goal or target accepted."""

_STATIC = {"app.js": "text/javascript; charset=utf-8", "style.css": "text/css; charset=utf-8"}
_WATCHED = (SNAPSHOT, JOURNAL, "tags.yaml", "map.yaml", "map.pgm", "rooms.png", "cellmap.json")
_MAP_FILES = ("map.yaml", "map.pgm", "tags.yaml")
_QUERY_LIMIT = 50
_QUERY_SECONDS = 2.0
_CSP = ("default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; "
        "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'")


class WebError(SemmapError):
    """A request the web view refuses; ``status`` is the HTTP status to answer with."""

    def __init__(self, message: str, status: int = 400):
        super().__init__(message)
        self.status = status


# ----- the Prolog query box: read-only goals only ---------------------------------

_CONTROL = {(",", 2), (";", 2), ("->", 2), ("*->", 2), ("\\+", 1)}
# meta predicates: argument positions that are goals
_META = {("findall", 3): (1,), ("forall", 2): (0, 1), ("aggregate_all", 3): (1,),
         ("bagof", 3): (1,), ("setof", 3): (1,), ("once", 1): (0,), ("ignore", 1): (0,)}
_BUILTINS = {
    ("true", 0), ("fail", 0), ("false", 0), ("=", 2), ("\\=", 2), ("==", 2), ("\\==", 2),
    ("@<", 2), ("@>", 2), ("@=<", 2), ("@>=", 2), ("is", 2), ("<", 2), (">", 2), ("=<", 2),
    (">=", 2), ("=:=", 2), ("=\\=", 2), ("member", 2), ("memberchk", 2), ("length", 2),
    ("nth0", 3), ("nth1", 3), ("last", 2), ("msort", 2), ("sort", 2), ("sort", 4),
    ("sum_list", 2), ("max_list", 2), ("min_list", 2), ("list_to_set", 2), ("between", 3),
    ("atom", 1), ("number", 1), ("integer", 1), ("float", 1), ("var", 1), ("nonvar", 1),
    ("compound", 1), ("is_list", 1), ("atom_length", 2), ("sub_atom", 5), ("atom_concat", 3),
    ("upcase_atom", 2), ("downcase_atom", 2), ("functor", 3), ("arg", 3), ("=..", 2),
    ("pairs_keys_values", 3), ("pairs_keys", 2), ("pairs_values", 2), ("exclude", 3),
}
_RULES = {("position", 2), ("isa", 2), ("property", 3), ("property_source", 4),
          ("located_in", 2), ("world_fact", 1), ("domain_fact", 1)}


def check_goal(goal: Any, facts: set[tuple[str, int]]) -> None:
    """Refuse a goal that could change or leave the world.

    A goal is accepted when it is built from control constructs (``,`` ``;``
    ``->`` ``\\+``), the read-only meta predicates (findall/3, forall/2,
    aggregate_all/3, bagof/3, setof/3, once/1, ignore/1), the world's facts and
    rules, and a short list of pure built-ins (comparison, arithmetic, lists).
    ``assertz``, ``halt``, ``shell``, ``call(G)`` and the like are refused.

    Args:
        goal: the parsed goal (kb.terms values).
        facts: (name, arity) of the world's fact predicates.

    Raises:
        WebError: (403) naming the first predicate not allowed.
    """
    if isinstance(goal, Var):
        raise WebError("a variable goal (call(G), G) is not allowed in the query box: write the predicate out", 403)
    if isinstance(goal, str):
        key = (goal, 0)
        args: tuple = ()
    elif isinstance(goal, Compound):
        key = (goal.functor, len(goal.args))
        args = goal.args
    else:
        raise WebError(f"not a goal: {to_text(goal)}", 400)
    if key in _CONTROL:
        for a in args:
            check_goal(a, facts)
        return
    if key in _META:
        for i in _META[key]:
            inner = args[i]
            # bagof/setof: Var^Goal
            while isinstance(inner, Compound) and inner.functor == "^" and len(inner.args) == 2:
                inner = inner.args[1]
            check_goal(inner, facts)
        return
    if key in _BUILTINS or key in _RULES or key in facts:
        return
    raise WebError(f"the query box only reads the world: {key[0]}/{key[1]} is not allowed "
                   "(use the world's facts and rules, e.g. position(phdRoom, P))", 403)


# ----- values --------------------------------------------------------------------

def _num(v: Any) -> float:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) else float("nan")


def _pose(p: Any) -> list[float] | None:
    if isinstance(p, Compound) and p.functor == "pose" and len(p.args) >= 2:
        vals = [_num(a) for a in p.args[:3]]
        if all(math.isfinite(v) for v in vals):
            return [round(v, 4) for v in vals] + [0.0] * (3 - len(vals))
    return None


def _atom(v: Any) -> str:
    return v if isinstance(v, str) else to_text(v)


def _text(v: Any) -> str:
    return v.value if isinstance(v, String) else _atom(v)


def _props(props: Any) -> tuple[dict[str, Any], list[float] | None]:
    out: dict[str, Any] = {}
    size = None
    for p in props if isinstance(props, list) else []:
        if isinstance(p, Compound) and p.functor == "-" and len(p.args) == 2:
            k, v = _atom(p.args[0]), p.args[1]
            if k == "size" and isinstance(v, Compound) and len(v.args) >= 2:
                size = [_num(a) for a in v.args]
            else:
                out[k] = to_json(v)
    return out, size


def _hex(bgr) -> str:
    b, g, r = (int(c) for c in bgr)
    return f"#{r:02x}{g:02x}{b:02x}"


# ----- the world, as the page sees it ---------------------------------------------

_NAME = re.compile(r"^[A-Za-z_][A-Za-z0-9_]*$")
_CONVERSATION = 40  # turns the page shows


def _stage_shown(line: str) -> str:
    """A stage direction as the page shows it: what the user did, not script syntax."""
    m = re.match(r"^\[\s*(walks to|points at)\s+(.+?)\s*\]$", line)
    if not m:
        return line
    what = m.group(2)
    xy = what.split(",")
    if len(xy) == 2:
        try:
            what = f"({float(xy[0]):.2f}, {float(xy[1]):.2f})"
        except ValueError:
            pass
    return f"(you walk to {what})" if m.group(1) == "walks to" else f"(you point the laser at {what})"


class WorldView:
    """One world folder seen by the web page: read, draw, drive the simulated robot, talk.

    The robot is a :class:`semmap.robot.RobotSession` (the plan, the dialogue, the
    simulated robot), made at the first request that needs it and kept for the
    server's life; the world is opened for writing only while such a request runs
    (:meth:`_session_turn`), so other commands can write between requests.

    Not thread-safe by itself: :class:`WebServer` calls it from one worker thread.

    Args:
        world: the world folder (built: it has ``map.yaml`` and ``tags.yaml``).
        allow_prolog: whether the Prolog query box answers.
        seed: seeds the simulated robot's sensors.

    Raises:
        KBError: no world there, or it is damaged.
        MapError: the world has not been built.
    """

    def __init__(self, world: str | os.PathLike, allow_prolog: bool = False, seed: int = 0):
        self.path = Path(world)
        self.allow_prolog = allow_prolog
        self.seed = seed
        if not self.path.is_dir():
            raise KBError(f"no world at {self.path}: create one with `semmap init -w {self.path}`")
        if not (self.path / SNAPSHOT).exists() and not (self.path / JOURNAL).exists():
            raise KBError(f"{self.path} is not a world (no {SNAPSHOT} or {JOURNAL}): "
                          f"create one with `semmap init -w {self.path}`")
        from mapping.occupancy import MapError
        for name in ("map.yaml", "tags.yaml"):
            if not (self.path / name).is_file():
                raise MapError(f"{self.path} has no {name}: build it first with "
                               f"`semmap build -w {self.path} MAP.yaml TAGS.yaml` "
                               f"(or `semmap init -w DIR --example office`)")
        self.kb: WorldKB = WorldKB.open(self.path, readonly=True)
        self.version = 1
        self._signature = self._files_signature()
        self._sm: Any = None
        self._sm_signature: tuple = ()
        self.session: Any = None           # the RobotSession, from the first request that drives
        self._session_signature: tuple = ()  # the world files when the session last let go of them
        self.last_route: dict[str, Any] | None = None
        self.conversation: deque[dict[str, str]] = deque(maxlen=_CONVERSATION)
        self._images: dict[str, tuple[tuple, bytes]] = {}
        self._facts = {(a["N"], a["A"]) for a in
                       self.kb.query(term("schema_predicate", Var("N"), Var("A"), Var("_")))}

    # -- files and reloading
    def _files_signature(self) -> tuple:
        return self._stat(_WATCHED)

    def _stat(self, names) -> tuple:
        sig = []
        for name in names:
            try:
                st = (self.path / name).stat()
                sig.append((name, st.st_mtime_ns, st.st_size))
            except FileNotFoundError:
                sig.append((name, None, None))
        return tuple(sig)

    def refresh(self) -> int:
        """Reload the KB when a world file changed; return the version counter."""
        sig = self._files_signature()
        if sig != self._signature:
            fresh = WorldKB.open(self.path, readonly=True)
            old, self.kb = self.kb, fresh
            old.close()
            self._signature = sig
            self.version += 1
        return self.version

    def close(self) -> None:
        """Release the KB."""
        self.kb.close()

    def semantic_map(self):
        """The world's :class:`mapping.build.SemanticMap`, rebuilt when its map or tags change."""
        sig = self._stat(_MAP_FILES)
        if self._sm is None or sig != self._sm_signature:
            from semmap.cli_mapping import load_world_map
            self._sm = load_world_map(self.path)
            self._sm_signature = sig
        return self._sm

    # -- the robot
    def robot_pose(self) -> tuple[tuple[float, float, float], bool]:
        """Where the robot is, and whether that is assumed.

        The KB's robot_pose/1 (the session journals it after every motion); without
        one, where a robot session starts: home_pose/1, or else the hub
        (:func:`semmap.robot.default_home`), and the pose is "assumed"."""
        a = self.kb.query_one(term("robot_pose", Var("P")))
        p = _pose(a["P"]) if a else None
        if p is not None:
            return (p[0], p[1], p[2]), False
        home = self.home_pose()
        if home is None:
            from semmap.robot import default_home
            try:
                home = default_home(self.kb, self.semantic_map())
            except SemmapError:
                home = (0.0, 0.0, 0.0)
        return home, True

    def home_pose(self) -> tuple[float, float, float] | None:
        """The world's home_pose/1, or None."""
        a = self.kb.query_one(term("home_pose", Var("P")))
        p = _pose(a["P"]) if a else None
        return (p[0], p[1], p[2]) if p else None

    def scene(self) -> dict[str, Any]:
        """The objects present in the building (the world's ``scene.yaml``), by name."""
        if self.session is not None:
            return dict(self.session.sim.scene)
        from sim.robot import load_scene
        try:
            return {o.name: o for o in load_scene(self.path / "scene.yaml")}
        except SemmapError:
            return {}

    def _session_turn(self, act: Callable[[Any], Any], target: str) -> dict[str, Any]:
        """Open the world for writing, let the robot session do ``act``, let the world go.

        The session is made at the first call; at later calls it is attached to the
        new handle, and told when another process wrote meanwhile.  What the robot
        drove (its trail and the routes' waypoints) becomes the route drawn.

        Raises:
            WebError: (409) the world is open for writing elsewhere, or the robot
                cannot start on this world; nothing changed then.
        """
        from semmap.robot import RobotSession
        try:
            kb = WorldKB.open(self.path)
        except KBError as e:
            raise WebError(f"the robot cannot act now: {e}", 409) from None
        try:
            if self.session is None:
                try:
                    self.session = RobotSession(kb, seed=self.seed, record_start=False)
                except SemmapError as e:
                    raise WebError(f"the robot cannot start on this world: {e}", 409) from None
                greeting = self.session.start()
                self.conversation.append({"user": "", "robot": greeting, "action": "WELCOME"})
            else:
                self.session.attach(kb, changed=self._files_signature() != self._session_signature)
            sim = self.session.sim
            sim.trail[:] = [(sim.x, sim.y)]
            sim.routes.clear()
            odometer = sim.odometer
            turn = act(self.session)
            sim = self.session.sim
            driven = sim.odometer - odometer
            route = self._driven(sim, target, driven) if driven > 1e-6 else None
        finally:
            kb.close()
            self._session_signature = self._files_signature()
        if route is not None:
            self.last_route = route
        out = turn.to_json()
        out["utterance"] = _stage_shown(out["utterance"])
        out["question"] = bool(turn.question) or self._asking()
        self.conversation.append({"user": out["utterance"], "robot": out["reply"], "action": out["action"]})
        self.refresh()
        out.update(route=route, robot=self._robot_json(), person=self._person_json(), version=self.version)
        return out

    def _driven(self, sim: Any, target: str, length: float) -> dict[str, Any]:
        """The route drawn: the trail the simulated robot drove and its routes' waypoints."""
        trail = list(sim.trail)
        if math.dist(trail[-1], (sim.x, sim.y)) > 1e-6:
            trail.append((sim.x, sim.y))
        waypoints: list[dict[str, Any]] = []
        for r in sim.routes:
            for i, w in enumerate(r.waypoints):
                if i == 0 and waypoints:
                    continue  # a leg starts where the previous one ended
                waypoints.append({"name": "robot" if not waypoints else w.name,
                                  "pose": [round(v, 4) for v in w.pose], "behaviour": w.behaviour})
        return {"target": target, "kind": "drive" if waypoints else "follow",
                "path": [[round(x, 4), round(y, 4)] for x, y in trail],
                "waypoints": waypoints, "length": round(length, 3)}

    def _asking(self) -> bool:
        """Whether the robot waits for an answer to its question."""
        s = self.session
        if s is None:
            return False
        from semmap.behaviour import State
        return s.run.in_state(State.CONFIRM) or s.run.in_state(State.HELP) or s.dialogue.pending is not None

    def targets(self) -> dict[str, str]:
        """Every go-to target: name -> kind (area, object, place)."""
        out: dict[str, str] = {}
        for kind, goal in (("area", term("area", Var("N"))),
                           ("object", term("object", Var("N"), Var("_"), Var("_"))),
                           ("place", term("place", Var("N"), Var("_")))):
            for a in self.kb.query(goal):
                if isinstance(a["N"], str):
                    out.setdefault(a["N"], kind)
        return out

    def go_to(self, target: Any) -> dict[str, Any]:
        """Send the robot to a named area, object or place (the plan's GoToPlace).

        Returns:
            The turn (action, reply), the route it drove, the robot, the version.

        Raises:
            WebError: (400) not a name; (404) no such target; (409) the world is open
                for writing elsewhere.
        """
        name = _check_text(target, "target")
        if name not in self.targets():
            raise WebError(f"unknown target {name!r}: choose an area, object or place of this world", 404)
        return self._session_turn(lambda s: s.go_to(name), name)

    # -- language
    def command(self, text: Any) -> dict[str, Any]:
        """Answer one plain-language line on the robot: frames, grounding, action, reply, route.

        Raises:
            WebError: (400) a stage direction or a Prolog goal (they have their own
                controls); (409) the world is open for writing elsewhere.
        """
        line = _check_text(text, "text", allow_empty=True)
        if line.startswith("["):
            raise WebError("stage directions are not typed here: use the buttons under "
                           "'You' (walk to, point at) or click the map to walk there")
        if line.startswith("?-"):
            raise WebError("Prolog goals go in the Prolog box (start the server with --allow-prolog), "
                           "not in the command box")
        return self._session_turn(lambda s: s.handle(line), line)

    # -- the simulated user: what a script's stage directions do
    def _spot(self, target: Any, field: str) -> str:
        if isinstance(target, list):
            if len(target) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool)
                                           and math.isfinite(v) for v in target):
                raise WebError(f"{field} must be a name or [x, y] in metres, got {json.dumps(target)[:80]}")
            x, y = float(target[0]), float(target[1])
            if not self.semantic_map().map.contains(x, y):
                raise WebError(f"({x:.2f}, {y:.2f}) is off the map")
            return f"{x:.3f},{y:.3f}"
        name = _check_text(target, field)
        if not _NAME.match(name):
            raise WebError(f"{field} {name!r} is not a name of this world")
        return name

    def walk(self, target: Any) -> dict[str, Any]:
        """The user walks to an area, an object or [x, y]; a following robot follows.

        Raises:
            WebError: (400) not a name or point; (404) no such area or object.
        """
        spot = self._spot(target, "target")
        if "," not in spot and self.targets().get(spot) not in ("area", "object") and spot not in self.scene():
            raise WebError(f"unknown target {spot!r}: walk to an area or an object of this world", 404)
        return self._session_turn(lambda s: s.handle(f"[walks to {spot}]"), spot)

    def point(self, target: Any) -> dict[str, Any]:
        """The user points the laser at an object in the building; the robot looks for the dot.

        Raises:
            WebError: (400) not a name; (404) no such object.
        """
        name = _check_text(target, "target")
        known = {n for n, k in self.targets().items() if k == "object"}
        if not _NAME.match(name) or (name not in self.scene() and name not in known):
            raise WebError(f"unknown object {name!r}: point at an object of the building", 404)
        return self._session_turn(lambda s: s.handle(f"[points at {name}]"), name)

    def query(self, goal: Any) -> dict[str, Any]:
        """Run a read-only Prolog goal (only with ``allow_prolog``): at most 50 answers, 2 s."""
        if not self.allow_prolog:
            raise WebError("the Prolog query box is off: start the server with --allow-prolog", 403)
        text = _check_text(goal, "goal").strip().removesuffix(".")
        parsed = self.kb.parse_term(text)
        check_goal(parsed, self._facts)
        # `text` parsed as one term, so wrapping it in brackets is the same term
        timed = f"call_with_time_limit({_QUERY_SECONDS}, ({text}\n))"
        try:
            answers = self.kb.solve_text(timed, limit=_QUERY_LIMIT + 1)
        except KBError as e:
            raise WebError(f"the query raised an error: {e.prolog_message or e}", 400) from None
        more = len(answers) > _QUERY_LIMIT
        return {"goal": text,
                "answers": [{k: to_json(v) for k, v in values.items()} for values, _ in answers[:_QUERY_LIMIT]],
                "texts": [shown for _, shown in answers[:_QUERY_LIMIT]], "more": more}

    # -- what the page draws
    def _robot_json(self) -> dict[str, Any]:
        (x, y, th), assumed = self.robot_pose()
        area = None
        try:
            area = self.semantic_map().area_of(x, y)
        except SemmapError:
            pass
        place = None
        best = math.inf
        for a in self.kb.query(term("place_vertex", Var("N"), Var("_"), Var("P"))):
            p = _pose(a["P"])
            if p is not None and math.dist(p[:2], (x, y)) < best:
                best, place = math.dist(p[:2], (x, y)), a["N"]
        s = self.session
        return {"pose": [round(x, 4), round(y, 4), round(th, 4)], "area": area, "place": place,
                "assumed": assumed, "state": [p.name for p in s.run.marked()] if s else [],
                "following": bool(s and s.following), "asking": self._asking()}

    def _person_json(self) -> dict[str, Any] | None:
        """The simulated user, once the robot has met them (they walk where the page says)."""
        p = self.session.sim.person if self.session is not None else None
        if p is None:
            return None
        return {"pose": [round(p.x, 4), round(p.y, 4), round(p.heading, 4)]}

    def _scene_json(self, known: set[str]) -> list[dict[str, Any]]:
        out = []
        for o in self.scene().values():
            out.append({"name": o.name, "class": o.type, "pose": [round(o.x, 4), round(o.y, 4), round(o.theta, 4)],
                        "size": [float(v) for v in o.size], "known": o.name in known})
        return out

    def _labels(self) -> dict[str, list[str]]:
        out: dict[str, list[str]] = {}
        for a in self.kb.query(term("label", Var("N"), Var("L"))):
            if isinstance(a["N"], str):
                out.setdefault(a["N"], []).append(_text(a["L"]))
        return out

    def world(self) -> dict[str, Any]:
        """Everything the page draws, as one JSON-able dict."""
        from mapping.occupancy import load_map
        from mapping.render import area_colours
        kb = self.kb
        m = load_map(self.path / "map.yaml")
        labels = self._labels()
        names = self._room_names()
        colours = {n: _hex(c) for n, c in zip(names, area_colours(len(names)))}
        areas = []
        tags = {a["A"]: _pose(a["P"]) for a in kb.query(term("area_tag", Var("A"), Var("P")))}
        nodes = [{"id": _atom(a["N"]), "kind": _atom(a["K"]), "pose": _pose(a["P"]), "area": _atom(a["A"])}
                 for a in kb.query(term("topo_node", Var("N"), Var("K"), Var("P"), Var("A")))]
        dyn = {n["area"]: n["pose"] for n in nodes if n["kind"] == "dynamic"}
        for a in kb.query(term("area", Var("A"))):
            n = _atom(a["A"])
            areas.append({"name": n, "labels": labels.get(n, []), "tag": tags.get(n), "node": dyn.get(n),
                          "colour": colours.get(n, "#cccccc")})
        classes = {}
        for a in kb.query(term("instance_of", Var("N"), Var("C"))):
            classes.setdefault(_atom(a["N"]), _atom(a["C"]))
        in_area = {_atom(a["N"]): _atom(a["A"]) for a in kb.query(term("in_area", Var("N"), Var("A")))}
        approach = {_atom(a["N"]): _pose(a["P"]) for a in kb.query(term("approach", Var("N"), Var("P")))}
        objects = []
        for a in kb.query(term("object", Var("N"), Var("P"), Var("Props"))):
            n = _atom(a["N"])
            props, size = _props(a["Props"])
            objects.append({"name": n, "class": classes.get(n), "labels": labels.get(n, []),
                            "pose": _pose(a["P"]), "size": size, "props": props,
                            "area": in_area.get(n), "approach": approach.get(n)})
        cells = []
        for a in kb.query(term("cell", Var("I"), Var("B"), Var("A"), Var("O"), Var("D"))):
            b, d = a["B"], a["D"]
            if not (isinstance(b, Compound) and len(b.args) == 4):
                continue
            cells.append({"id": _atom(a["I"]), "box": [_num(v) for v in b.args],
                          "area": a["A"] if isinstance(a["A"], str) else None,
                          "objects": [_atom(o) for o in a["O"]] if isinstance(a["O"], list) else [],
                          "doors": [v == "true" for v in d.args] if isinstance(d, Compound) else []})
        doors = [{"name": _atom(a["D"]), "areas": [_atom(a["A"]), _atom(a["B"])]}
                 for a in kb.query(term("door_between", Var("D"), Var("A"), Var("B")))]
        edges = [{"a": _atom(a["A"]), "b": _atom(a["B"]), "behaviour": _atom(a["K"])}
                 for a in kb.query(term("topo_edge", Var("A"), Var("B"), Var("K")))]
        return {
            "world": self.path.name, "version": self.version,
            "map": {"width": m.width, "height": m.height, "resolution": m.resolution,
                    "origin": [m.origin[0], m.origin[1]]},
            "areas": areas, "objects": objects, "cells": cells, "doors": doors,
            "topology": {"nodes": nodes, "edges": edges},
            "places": self._places(labels),
            "robot": self._robot_json(), "route": self.last_route,
            "person": self._person_json(), "scene": self._scene_json({o["name"] for o in objects}),
            "conversation": list(self.conversation),
            "prolog": self.allow_prolog,
        }

    def _places(self, labels: dict[str, list[str]]) -> dict[str, Any]:
        kb = self.kb
        places: dict[str, dict[str, Any]] = {}
        for a in kb.query(term("place", Var("N"), Var("L"))):
            n = _atom(a["N"])
            places[n] = {"name": n, "category": _atom(a["L"]), "labels": labels.get(n, []),
                         "vertices": [], "pose": None}
        for a in kb.query(term("place_vertex", Var("N"), Var("I"), Var("P"))):
            p = _pose(a["P"])
            if a["N"] in places and p is not None:
                places[a["N"]]["vertices"].append({"index": a["I"], "pose": p})
        for n, pl in places.items():
            pos = kb.query_one(term("position", n, Var("P")))
            pl["pose"] = _pose(pos["P"]) if pos else (pl["vertices"][0]["pose"] if pl["vertices"] else None)
        trans = [{"a": _atom(a["A"]), "b": _atom(a["B"]), "p": _num(a["E"])}
                 for a in kb.query(term("place_transition", Var("A"), Var("B"), Var("E")))]
        return {"places": list(places.values()), "transitions": trans}

    def _room_names(self) -> list[str]:
        try:
            doc = json.loads((self.path / "rooms.json").read_text(encoding="utf-8"))
            return [doc[k] for k in sorted(doc, key=int)]
        except (OSError, ValueError, KeyError):
            return []

    def image(self, name: str) -> bytes:
        """``map.png`` or ``rooms.png`` as PNG bytes (cached until the files change)."""
        files = ("map.yaml", "map.pgm") if name == "map.png" else ("rooms.png", "rooms.json")
        sig = self._stat(files)
        cached = self._images.get(name)
        if cached and cached[0] == sig:
            return cached[1]
        if name == "map.png":
            from mapping.occupancy import load_map
            m = load_map(self.path / "map.yaml")
            img = np.full(m.free.shape, 205, np.uint8)
            img[m.free] = 254
            img[m.occupied] = 40
        else:
            from mapping.render import area_colours
            labels = cv2.imread(str(self.path / "rooms.png"), cv2.IMREAD_UNCHANGED)
            if labels is None:
                raise WebError("this world has no rooms.png: rebuild it with `semmap build`", 404)
            n = len(self._room_names())
            lut = np.zeros((max(int(labels.max()), n) + 1, 4), np.uint8)
            if n:
                lut[1:n + 1, :3] = area_colours(n)
                lut[1:n + 1, 3] = 150
            img = lut[labels.astype(np.int64)]
        ok, buf = cv2.imencode(".png", img)
        if not ok:  # pragma: no cover - cv2 failing to encode a plain array
            raise WebError(f"cannot encode {name}", 500)
        self._images[name] = (sig, buf.tobytes())
        return self._images[name][1]


_CONTROL_CHARS = re.compile(r"[\x00-\x08\x0b-\x1f\x7f]")


def _check_text(v: Any, field: str, allow_empty: bool = False) -> str:
    if not isinstance(v, str):
        raise WebError(f"{field} must be a string, got {type(v).__name__}")
    if not allow_empty and not v.strip():
        raise WebError(f"{field} is empty")
    if len(v) > MAX_TEXT:
        raise WebError(f"{field} is {len(v)} characters long; at most {MAX_TEXT}")
    if _CONTROL_CHARS.search(v):
        raise WebError(f"{field} holds control characters")
    return v.strip()


# ----- HTTP ------------------------------------------------------------------------

class _Handler(http.server.BaseHTTPRequestHandler):
    server: "WebServer"
    protocol_version = "HTTP/1.1"
    disable_nagle_algorithm = True  # headers and body go out as two writes: no 40 ms delayed-ACK wait
    server_version = "semmap-web"
    sys_version = ""

    def log_message(self, format: str, *args: Any) -> None:  # noqa: A002 - http.server's name
        if self.server.log:
            self.server.log(f"{self.address_string()} {format % args}")

    # -- answers
    def _send(self, status: int, body: bytes, ctype: str, cache: bool = False) -> None:
        self.send_response(status)
        self.send_header("Content-Type", ctype)
        self.send_header("Content-Length", str(len(body)))
        self.send_header("X-Content-Type-Options", "nosniff")
        self.send_header("Referrer-Policy", "no-referrer")
        self.send_header("Cross-Origin-Resource-Policy", "same-origin")
        self.send_header("Content-Security-Policy", _CSP)
        self.send_header("X-Frame-Options", "DENY")
        self.send_header("Cache-Control", "max-age=60" if cache else "no-store")
        self.end_headers()
        if self.command != "HEAD":
            self.wfile.write(body)

    def _json(self, status: int, value: Any) -> None:
        self._send(status, json.dumps(value, ensure_ascii=False, allow_nan=False).encode("utf-8"),
                   "application/json; charset=utf-8")

    def _error(self, status: int, message: str) -> None:
        self._json(status, {"error": " ".join(str(message).split()), "status": status})

    # -- checks
    def _host_ok(self) -> bool:
        allowed = self.server.allowed_hosts
        if allowed is None:
            return True
        return (self.headers.get("Host") or "").lower() in allowed

    def _origin_ok(self) -> bool:
        origin = self.headers.get("Origin")
        if origin is None:
            return True
        host = (self.headers.get("Host") or "").lower()
        parts = urlsplit(origin)
        return parts.scheme == "http" and parts.netloc.lower() == host

    def _run(self, fn: Callable[[], Any]) -> Any:
        return self.server.call(fn)

    # -- GET
    def do_HEAD(self) -> None:  # noqa: N802 - http.server's name
        self.do_GET()

    def do_GET(self) -> None:  # noqa: N802
        if not self._host_ok():
            return self._error(421, f"unexpected Host header {self.headers.get('Host')!r}")
        path = urlsplit(self.path).path
        try:
            if path in ("/", "/index.html"):
                page = (STATIC_DIR / "index.html").read_text(encoding="utf-8")
                page = page.replace("{{CSRF_TOKEN}}", self.server.token)
                return self._send(200, page.encode("utf-8"), "text/html; charset=utf-8")
            if path.startswith("/static/") and path[8:] in _STATIC:
                return self._send(200, (STATIC_DIR / path[8:]).read_bytes(), _STATIC[path[8:]])
            if path == "/api/version":
                return self._json(200, {"version": self._run(self.server.view.refresh)})
            if path == "/api/world":
                view = self.server.view
                return self._json(200, self._run(lambda: (view.refresh(), view.world())[1]))
            if path in ("/api/map.png", "/api/rooms.png"):
                name = path.rsplit("/", 1)[1]
                return self._send(200, self._run(lambda: self.server.view.image(name)), "image/png")
            if path == "/favicon.ico":
                return self._send(204, b"", "image/x-icon", cache=True)
        except WebError as e:
            return self._error(e.status, str(e))
        except SemmapError as e:
            return self._error(500, str(e))
        return self._error(404, f"no page {path!r}: open / for the map")

    # -- POST
    def do_POST(self) -> None:  # noqa: N802
        if not self._host_ok():
            return self._error(421, f"unexpected Host header {self.headers.get('Host')!r}")
        path = urlsplit(self.path).path
        routes = {"/api/goto": ("target", "go_to"), "/api/command": ("text", "command"),
                  "/api/walk": ("target", "walk"), "/api/point": ("target", "point"),
                  "/api/query": ("goal", "query")}
        try:
            length = int(self.headers.get("Content-Length") or "")
        except ValueError:
            self.close_connection = True
            return self._error(411, "a POST needs a Content-Length")
        if length < 0 or length > MAX_BODY:
            self.close_connection = True
            return self._error(413, f"the request body is {length} bytes; at most {MAX_BODY}")
        body = self.rfile.read(length)
        if path not in routes:
            return self._error(404, f"no API {path!r}")
        if not self._origin_ok():
            return self._error(403, f"cross-origin request from {self.headers.get('Origin')!r} refused")
        token = self.headers.get("X-CSRF-Token") or ""
        if not hmac.compare_digest(token.encode("utf-8", "replace"), self.server.token.encode("ascii")):
            return self._error(403, "missing or wrong X-CSRF-Token: reload the page")
        ctype = (self.headers.get("Content-Type") or "").split(";")[0].strip().lower()
        if ctype != "application/json":
            return self._error(415, f"Content-Type must be application/json, got {ctype or 'none'!r}")
        try:
            doc = json.loads(body.decode("utf-8"))
        except (UnicodeDecodeError, ValueError) as e:
            return self._error(400, f"the body is not JSON: {e}")
        key, method = routes[path]
        if not isinstance(doc, dict) or set(doc) != {key}:
            got = sorted(doc) if isinstance(doc, dict) else type(doc).__name__
            return self._error(400, f"the body must be an object with exactly the key {key!r}, got {got}")
        view = self.server.view
        try:
            result = self._run(lambda: getattr(view, method)(doc[key]))
        except WebError as e:
            return self._error(e.status, str(e))
        except SemmapError as e:
            return self._error(400, str(e))
        return self._json(200, result)


class WebServer(http.server.ThreadingHTTPServer):
    """The web view's HTTP server over one :class:`WorldView`.

    Requests are read on their own threads; every view call runs on one worker
    thread (:meth:`call`).  Stop with :meth:`close` (after ``shutdown()`` when
    ``serve_forever`` runs on another thread).
    """

    daemon_threads = True
    allow_reuse_address = True

    def __init__(self, address: tuple[str, int], view: WorldView, log: Callable[[str], None] | None = None):
        self._worker = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="semmap-web-kb")
        self.view = view
        self.token = secrets.token_urlsafe(32)
        self.log = log
        if ":" in address[0]:
            self.address_family = socket.AF_INET6
        super().__init__(address, _Handler)
        host, port = self.server_address[:2]
        self.allowed_hosts = _allowed_hosts(address[0], port)
        shown = f"[{host}]" if ":" in host else host
        self.url = f"http://{shown}:{port}/"

    def call(self, fn: Callable[[], Any]) -> Any:
        """Run ``fn`` on the KB worker thread and return its result (or raise its error)."""
        return self._worker.submit(fn).result()

    def close(self) -> None:
        """Stop accepting, release the socket and the world."""
        self.server_close()
        try:
            self.call(self.view.close)
        finally:
            self._worker.shutdown(wait=True)


def _allowed_hosts(host: str, port: int) -> set[str] | None:
    """Host headers accepted (against DNS rebinding); None when bound to every address."""
    try:
        ip = ipaddress.ip_address(host)
    except ValueError:
        return {f"{host.lower()}:{port}"}
    if ip.is_unspecified:
        return None
    names = {f"[{host}]:{port}" if ip.version == 6 else f"{host}:{port}"}
    if ip.is_loopback:
        names |= {f"localhost:{port}", f"127.0.0.1:{port}", f"[::1]:{port}"}
    return names


def make_server(world: str | os.PathLike, *, host: str = "127.0.0.1", port: int = 8000,
                allow_prolog: bool = False, log: Callable[[str], None] | None = None,
                seed: int = 0) -> WebServer:
    """Open ``world`` and bind its web view to ``host:port`` (port 0: any free port).

    ``seed`` seeds the simulated robot's sensors.

    Raises:
        WebError: a port out of range, or one that cannot be bound.
        KBError, MapError: no built world at ``world``.
    """
    if not isinstance(port, int) or not 0 <= port <= 65535:
        raise WebError(f"--port must be 0..65535, got {port}")
    view = WorldView(world, allow_prolog=allow_prolog, seed=seed)
    try:
        return WebServer((host, port), view, log=log)
    except socket.gaierror as e:
        view.close()
        raise WebError(f"cannot listen on {host}:{port}: {e.strerror or e}; "
                       "give --host an address of this machine, such as 127.0.0.1") from None
    except OSError as e:
        view.close()
        raise WebError(f"cannot listen on {host}:{port}: {e.strerror or e}; "
                       "choose another --port (0 picks a free one)") from None
    except BaseException:
        view.close()
        raise
