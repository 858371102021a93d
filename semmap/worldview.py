"""The world as the web page sees it: what is drawn, the robot it drives, the Prolog box.

:class:`WorldView` is the logic behind every route of the web view
(:mod:`semmap.web` is the HTTP server around it): it reads one world folder
(a read-only :class:`~kb.store.WorldKB`, reloaded when the world files change),
turns it into the JSON the page draws, and drives the paper's plan on the
simulated robot through one :class:`semmap.robot.RobotSession`.

The server never holds the world's write lock between requests: the view keeps
a read-only KB and opens the world for writing only while a robot request runs
(the session is attached to each new handle and told when another process wrote
meanwhile), so ``semmap tag`` or ``semmap assert`` in another process still
work; the page sees their changes through the version counter, which follows
the world files' size and mtime.

Not thread-safe: the server makes every call from one worker thread (one
Prolog engine, one writer).
"""

from __future__ import annotations

import json
import math
import os
import re
from collections import deque
from pathlib import Path
from typing import Any, Callable

import cv2
import numpy as np

from kb.errors import AnswerTooLarge, GoalTimeout, KBError, SandboxError, SemmapError
from kb.store import JOURNAL, SNAPSHOT, WorldKB
from kb.terms import Compound, String, Var, term, to_json, to_text
from semmap.cli_common import finite_json

__all__ = ["WebError", "WorldView", "STATIC_DIR", "MAX_TEXT", "QUERY_LIMIT",
           "QUERY_SECONDS", "MAX_ANSWER_CHARS"]

STATIC_DIR = Path(__file__).resolve().parent / "web"
"""The page's assets (index.html, app.js, style.css)."""

MAX_TEXT = 500
"""Characters: the longest command, goal or target accepted."""

_WATCHED = (SNAPSHOT, JOURNAL, "tags.yaml", "map.yaml", "map.pgm", "rooms.png", "cellmap.json")
_MAP_FILES = ("map.yaml", "map.pgm", "tags.yaml")
QUERY_LIMIT = 50
"""Answers the Prolog box shows at most."""

QUERY_SECONDS = 2.0
"""Seconds a Prolog-box goal may run, writing its answers out included."""

MAX_ANSWER_CHARS = 100_000
"""Characters of answer text a Prolog-box goal may produce."""


class WebError(SemmapError):
    """A request the web view refuses; ``status`` is the HTTP status to answer with."""

    def __init__(self, message: str, status: int = 400):
        super().__init__(message)
        self.status = status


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

    Not thread-safe by itself: :class:`semmap.web.WebServer` calls it from one worker
    thread.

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
        self.kb, self._signature = self._open_settled(self._files_signature())
        self.version = 1
        self._sm: Any = None
        self._sm_signature: tuple = ()
        self.session: Any = None           # the RobotSession, from the first request that drives
        self._session_signature: tuple = ()  # the world files when the session last let go of them
        self.last_route: dict[str, Any] | None = None
        self.conversation: deque[dict[str, str]] = deque(maxlen=_CONVERSATION)
        self._images: dict[str, tuple[tuple, bytes]] = {}
        self.turns = 0  # robot turns taken: what world() shows changes with them too

    # -- files and reloading
    def _files_signature(self) -> tuple:
        return self._stat(_WATCHED)

    def _stat(self, names) -> tuple:
        sig = []
        folder = os.fspath(self.path)
        for name in names:
            try:
                st = os.stat(os.path.join(folder, name))  # not pathlib: every request of the page pays it
                sig.append((name, st.st_ino, st.st_mtime_ns, st.st_size))
            except FileNotFoundError:
                sig.append((name, None, None, None))
        return tuple(sig)

    def state_key(self) -> tuple:
        """What :meth:`world` depends on: the world files and the robot turns taken.

        Equal keys mean an equal :meth:`world` (the server caches its JSON by this
        key).  Reads only file metadata and a counter, so any thread may call it.
        """
        return self._files_signature(), self._stat(("scene.yaml", "rooms.json")), self.turns

    def stale(self) -> bool:
        """Whether a world file changed since the KB was (re)loaded (any thread may ask)."""
        return self._files_signature() != self._signature

    def refresh(self) -> int:
        """Reload the KB when a world file changed; return the version counter."""
        sig = self._files_signature()
        if sig != self._signature:
            old = self.kb
            self.kb, self._signature = self._open_settled(sig)
            old.close()
            self.version += 1
        return self.version

    def _open_settled(self, sig: tuple, tries: int = 10) -> tuple[WorldKB, tuple]:
        """The world opened read-only while no file changed, and the files' signature then.

        A save in the middle of the open (snapshot renamed, journal not yet emptied)
        shows as a changed signature: the open is done again."""
        for _ in range(tries):
            fresh = WorldKB.open(self.path, readonly=True)
            after = self._files_signature()
            if after == sig:
                return fresh, sig
            fresh.close()  # a writer saved meanwhile: this may hold half of it
            sig = after
        return WorldKB.open(self.path, readonly=True), ()  # () : reloaded again at the next refresh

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
            if route is not None and getattr(self.session, "place_route", None):
                route["places"] = self.session.place_route  # driven over the ANG (semmap/placego.py)
        finally:
            kb.close()
            self._session_signature = self._files_signature()
            self.turns += 1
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
            x, y = _point(target, field)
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
        """Run a typed Prolog goal in SWI-Prolog's sandbox (only with ``allow_prolog``).

        At most :data:`QUERY_LIMIT` answers within :data:`QUERY_SECONDS` (the limit
        covers writing the answers out) and :data:`MAX_ANSWER_CHARS` of answer text.

        Raises:
            WebError: (403) the box is off, or the sandbox refuses the goal (it
                could change the world, run a command, read a file, leave...);
                (400) not one goal, it raised an error or ran out of time or room.
        """
        if not self.allow_prolog:
            raise WebError("the Prolog query box is off: start the server with --allow-prolog", 403)
        text = _check_text(goal, "goal").strip().removesuffix(".")
        try:
            answers = _solve_in_sandbox(self.kb, text)
            more = len(answers) > QUERY_LIMIT
            shown = [({k: to_json(v) for k, v in values.items()}, texts) for values, texts in answers[:QUERY_LIMIT]]
        except KBError as e:
            raise _refusal(e) from None
        except RecursionError:
            raise WebError("an answer is nested too deeply to show: ask for a part of it") from None
        return {"goal": text, "answers": [finite_json(values) for values, _ in shown],
                "texts": [texts for _, texts in shown], "more": more}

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


def _solve_in_sandbox(kb: WorldKB, text: str) -> list:
    """The answers of ``text`` (at most QUERY_LIMIT + 1), each (values, texts).

    The KB checks the goal with SWI-Prolog's library(sandbox) before it runs, and
    stops it (answers written out included) after QUERY_SECONDS."""
    return kb.solve_text(text, limit=QUERY_LIMIT + 1, safe=True, timeout=QUERY_SECONDS,
                         max_answer_chars=MAX_ANSWER_CHARS)


def _refusal(e: KBError) -> WebError:
    """The web error for a KB error of a Prolog-box goal: 403 for the sandbox's refusals."""
    if isinstance(e, SandboxError):
        reason = str(e).removeprefix("refused: ").split("; semmap query --unsafe")[0]  # no --unsafe here
        return WebError(f"the Prolog box refused the goal: {reason}", 403)
    if isinstance(e, (GoalTimeout, AnswerTooLarge)):
        return WebError(f"the Prolog box stopped the goal: {e}", 400)
    return WebError(f"the query raised an error: {e.prolog_message or e}", 400)


_FAR = 1e9
"""Metres: a coordinate this far out is off any map (and safe to divide by a resolution)."""


def _point(value: list, field: str) -> tuple[float, float]:
    """``[x, y]`` in metres as two floats; a huge, infinite or non-number value is refused."""
    coords = []
    for v in value if len(value) == 2 else ():
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            try:
                f = float(v)
            except OverflowError:  # an integer of hundreds of digits
                f = math.inf
            if not -_FAR < f < _FAR:
                raise WebError(f"{field} ({_shown(value)}) is off the map")
            coords.append(f)
    if len(coords) != 2:
        raise WebError(f"{field} must be a name or [x, y] in metres, got {_shown(value)}")
    return coords[0], coords[1]


def _shown(value: Any, limit: int = 80) -> str:
    """A short text of a JSON value for a message (never fails, never long)."""
    try:
        text = json.dumps(value)
    except (ValueError, RecursionError):
        text = type(value).__name__
    return text if len(text) <= limit else text[:limit - 3] + "..."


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
