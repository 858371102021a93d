"""Short moves the robot makes on the spot: "move forward two metres", "come here", "go back",
"leave the lab".

A MOTION frame with a DIRECTION (and maybe a DISTANCE) but no GOAL ("go back 1 m", "move
left a bit") drives the simulated robot that far in that direction, in a straight line,
stopping short of anything in the way (never into a wall); "come here" / "come to me"
drives to the person the robot can see, stopping about :data:`BESIDE_M` from them. Both
report what was really driven; "go back" / "come back" (no distance) returns to where
the last drive started (the session writes the new ``robot_pose/1`` after the turn).

Examples:
    >>> metres("two meters"), metres("1.5 m"), metres("half a metre"), metres("a bit"), metres("")
    (2.0, 1.5, 0.5, 0.5, 1.0)
    >>> metres("one and a half metres"), metres("a couple of meters"), metres("50 cm"), metres("three steps")
    (1.5, 2.0, 0.5, 1.5)
"""

from __future__ import annotations

import math
import re
from typing import Any

from grammars.frames import Frame, FrameName
from kb.grounding import ground_phrase, name_of, normalise_phrase
from kb.terms import Compound, Var, term
from semmap.questions import neighbours
from mapping.planning import NoRouteError
from sim.robot import SimError

__all__ = ["BESIDE_M", "DEFAULT_M", "metres", "is_short_move", "is_come_here", "is_going_back", "is_leaving", "move",
           "come_here", "go_back", "leave"]

DEFAULT_M = 1.0
"""How far a move goes when no distance is said ("move forward")."""

BESIDE_M = 0.8
"""How far from the person "come here" stops."""

_STEP_M = 0.05
_WORDS = {"a": 1.0, "an": 1.0, "one": 1.0, "two": 2.0, "three": 3.0, "four": 4.0, "five": 5.0, "six": 6.0,
          "seven": 7.0, "eight": 8.0, "nine": 9.0, "ten": 10.0, "half": 0.5, "couple": 2.0, "few": 3.0}
_UNITS = {"m": 1.0, "meter": 1.0, "meters": 1.0, "metre": 1.0, "metres": 1.0, "cm": 0.01, "centimeters": 0.01,
          "centimetres": 0.01, "foot": 0.3048, "feet": 0.3048, "ft": 0.3048, "step": 0.5, "steps": 0.5,
          "yard": 0.9144, "yards": 0.9144}
_LITTLE = {"bit", "little", "tad", "touch"}
_HERE = {"here", "over here", "me", "to me", "closer", "nearer", "back here", "back to me"}
_WHERE_YOU_WERE = re.compile(r"(?:back\s+)?(?:to\s+)?(?:where\s+you\s+(?:were|came\s+from|started)|"
                             r"the\s+way\s+you\s+came|your\s+last\s+(?:place|position|spot))")


def metres(distance: str | None) -> float:
    """The length a DISTANCE element says, in metres (:data:`DEFAULT_M` when it says none)."""
    words = re.findall(r"\d+(?:\.\d+)?|[a-z]+", (distance or "").lower())
    if any(w in _LITTLE for w in words):
        return 0.5
    words = [w for w in words if w not in ("a", "an")] if {"couple", "few", "half"} & set(words) else words
    number, unit = None, 1.0
    for w in words:
        if re.fullmatch(r"\d+(?:\.\d+)?", w):
            number = float(w) if number is None else number
        elif w in _WORDS and number is None:
            number = _WORDS[w]
        elif w == "half" and number is not None:
            number += 0.5
        elif w in _UNITS:
            unit = _UNITS[w]
    return DEFAULT_M if number is None else number * unit


def is_short_move(frame: Frame) -> bool:
    """A MOTION with a direction or a distance and nowhere to go to ("move forward 2 m")."""
    return frame.name is FrameName.MOTION and frame.get("GOAL") is None and \
        bool(frame.get("DIRECTION") or frame.get("DISTANCE")) and not frame.question and not is_going_back(frame)


def is_going_back(frame: Frame) -> bool:
    """"go back", "come back", "go back to where you were": back to where the last drive
    started (with a distance, or "move back", it is a move backwards instead)."""
    if frame.name is not FrameName.MOTION or frame.question:
        return False
    goal = " ".join((frame.get("GOAL") or "").lower().split())
    if goal:
        return bool(_WHERE_YOU_WERE.fullmatch(goal))
    return (frame.get("DIRECTION") or "").lower().strip() == "back" and not frame.get("DISTANCE") and \
        (frame.lexical_unit or "").lower() in ("go", "come", "get back", "head", "return", "drive")


def is_leaving(frame: Frame) -> bool:
    """"leave the lab", "get out of the kitchen", "exit the room": a SOURCE and nowhere to go to."""
    return frame.name is FrameName.MOTION and not frame.question and frame.get("GOAL") is None and \
        bool(frame.get("SOURCE")) and not frame.get("DIRECTION")


def leave(session: Any, frame: Frame) -> str:
    """Out of the area ``frame``'s SOURCE names (or the robot's own, for "the room", "here"),
    into the neighbour whose door is nearest the robot (or, through an opening with no door
    tag, the neighbour nearest it)."""
    kb, sim = session.kb, session.sim
    here = session.sm.area_of(sim.x, sim.y)
    words = normalise_phrase(frame.get("SOURCE") or "")
    if words in ("", "here", "room", "this room", "area", "this place", "place") or words.startswith("out"):
        area = here
    else:
        found = ground_phrase(kb, words).symbols
        areas = [a for a in found if kb.ask(term("area", a))]
        if len(areas) != 1:
            return f"I don't know which room {frame.get('SOURCE')} is." if not areas else \
                f"Which one do you mean: {', '.join(name_of(kb, a) for a in areas)}?"
        area = areas[0]
    if area is None:
        return "I am in no room I know, so there is none to leave."
    if area != here:
        return f"I am not in the {name_of(kb, area)}: I am in {'the ' + name_of(kb, here) if here else 'no room I know'}."
    placed = []
    for room, door in neighbours(kb, area):  # a door, or an opening with no door tag (then the room's place)
        p = kb.query_one(term("position", door or room, Var("P")))
        if p is not None and isinstance(p["P"], Compound):
            placed.append((math.hypot(float(p["P"].args[0]) - sim.x, float(p["P"].args[1]) - sim.y), room))
    if not placed:
        return f"I know no way out of the {name_of(kb, area)}."
    room = min(placed)[1]
    return session.go_to(room).reply


def go_back(session: Any) -> str:
    """Drive back to where the last drive started."""
    sim = session.sim
    last = sim.routes[-1] if sim.routes else None
    if last is None or not last.waypoints:
        return "I have not driven anywhere yet: tell me where to go."
    x, y, theta = last.waypoints[0].pose
    if math.hypot(x - sim.x, y - sim.y) < 0.1:
        return "I am where I was already."
    try:
        route = sim.go_to((x, y, theta))
    except (NoRouteError, SimError) as exc:
        return f"I cannot go back: {exc}."
    return f"I am back where I was ({route.length:.1f} m)."


def is_come_here(frame: Frame) -> bool:
    """"come here", "come to me", "come closer": to the person who speaks."""
    return frame.name in (FrameName.MOTION, FrameName.ARRIVING) and \
        " ".join((frame.get("GOAL") or frame.get("DIRECTION") or "").lower().split()) in _HERE and \
        (frame.lexical_unit or "").lower() in ("come", "get", "move", "go")


def _heading(sim: Any, direction: str) -> tuple[float, str] | None:
    d = normalise_phrase(direction or "forward")
    if any(w in d.split() for w in ("back", "backward", "backwards", "behind")):
        return sim.theta + math.pi, "back"
    if "left" in d.split():
        return sim.theta + math.pi / 2, "left"
    if "right" in d.split():
        return sim.theta - math.pi / 2, "right"
    if not d or any(w in d.split() for w in ("forward", "forwards", "ahead", "straight", "on", "front")):
        return sim.theta, "forward"
    return None


def move(session: Any, frame: Frame) -> str:
    """Drive ``frame``'s DIRECTION for its DISTANCE in a straight line; the reply says how far it went."""
    sim = session.sim
    head = _heading(sim, frame.get("DIRECTION") or "")
    if head is None:
        return f"I can move forward, back, left or right, not {frame.get('DIRECTION')}."
    angle, said = head
    want = metres(frame.get("DISTANCE"))
    start = (sim.x, sim.y)
    reach = 0.0
    while reach + _STEP_M <= want + 1e-9:
        x, y = start[0] + (reach + _STEP_M) * math.cos(angle), start[1] + (reach + _STEP_M) * math.sin(angle)
        if not sim.navigable(x, y) or not sim.line_free(start, (x, y), navigable=True):
            break
        reach += _STEP_M
    if reach < _STEP_M:
        return f"I cannot move {said}: something is in the way."
    theta = sim.theta  # backwards and sideways moves keep the heading the robot had for "forward"/"back"
    goal = (start[0] + reach * math.cos(angle), start[1] + reach * math.sin(angle),
            theta if said in ("forward", "back") else angle)
    try:
        sim.go_to(goal)
    except (NoRouteError, SimError) as exc:
        return f"I cannot move {said}: {exc}."
    short = "" if reach >= want - 1e-6 else f": something is in the way after {reach:.1f} m"
    return f"I moved {said} {reach:.1f} m{short}."


def come_here(session: Any) -> str:
    """Drive to about :data:`BESIDE_M` from the person the robot sees."""
    sim = session.sim
    p = sim.person
    if p is None:
        return "I cannot see where you are: tell me the place ('go to the kitchen') or say 'follow me'."
    d = math.hypot(p.x - sim.x, p.y - sim.y)
    if d <= BESIDE_M + 0.2:
        return "I am here, next to you."
    spot = None
    for a in [math.atan2(sim.y - p.y, sim.x - p.x) + k * math.pi / 8 for k in (0, 1, -1, 2, -2, 3, -3, 4)]:
        x, y = p.x + BESIDE_M * math.cos(a), p.y + BESIDE_M * math.sin(a)
        if sim.navigable(x, y):
            spot = (x, y, math.atan2(p.y - y, p.x - x))
            break
    if spot is None:
        return "I cannot get next to you: there is no room around you."
    try:
        route = sim.go_to(spot)
    except (NoRouteError, SimError) as exc:
        return f"I cannot get to you: {exc}."
    return f"I am here, next to you ({route.length:.1f} m)."
