"""The robot's side of the Petri Net Plan's sensing actions and interrupts (paper 000).

:mod:`semmap.behaviour` reads them from the PNML; this module carries them out on the
simulated robot for :class:`semmap.robot.RobotSession`:

* the sensing action ``LookForPerson``: the robot turns around looking for the person in
  its laser scan; found (+) or not (-) picks the branch (``[PersonSeen]`` /
  ``[!PersonSeen]``);
* the interrupt ``PersonLost``: the person was lost while following; the plan's
  recovery runs (the bundled plan: look for them, then follow again or say so and wait);
* the interrupt ``NewCommand``: a command arrives while the robot drives.  In a script
  the stage direction ``[says "go home" after 2 m]`` makes the user say it once the robot
  has driven 2 m of its next drive.  When the plan has a ``NewCommand`` transition out of
  the executing action, the drive stops there, the token goes to the recovery and the new
  command is taken; without one (the action cannot be interrupted) the robot drives on to
  its goal and takes the command when the action has ended.
"""

from __future__ import annotations

import re
from typing import Any, Callable

from semmap.behaviour import Condition
from semmap.dialogue import Turn

__all__ = ["SAYS", "schedule", "look_for_person", "person_lost", "preempted", "after_action"]

SAYS = re.compile(r'^\[\s*says\s+"(?P<text>[^"\]]+)"\s+after\s+(?P<metres>\d+(?:\.\d+)?)\s*m\s*\]$', re.IGNORECASE)
"""The stage direction of a command said while the robot drives: ``[says "TEXT" after N m]``."""


def schedule(session: Any, stage: str, text: str, metres: float) -> Turn:
    """Let the user say ``text`` once the robot has driven ``metres`` of its next drive."""
    session.scheduled = text.strip()
    session.sim.halt_after = float(metres)
    return Turn(stage, action="STAGE", reply=f"(you will say \"{session.scheduled}\" after {float(metres):g} m of my next drive.)")


def look_for_person(session: Any) -> tuple[bool, str]:
    """The sensing action LookForPerson: (found, what the robot says)."""
    sim = session.sim
    if sim.person is not None and sim.look_for_person():
        session.following = True
        return True, "There you are: I follow you again."
    session.following = False
    return False, ""


def person_lost(session: Any, distance: float) -> str:
    """Fire the interrupt PersonLost and run the plan's recovery; what the robot says."""
    session._payload = {"say": "Come back in front of me, please: I wait here."}  # what Say.lost says
    t = session.run.interrupt(Condition.PERSON_LOST)
    lost = f"I lost you after {distance:.1f} m."
    if t is None:  # the plan does not handle it: the robot stays, following, and asks
        return f"{lost} Come back in front of me, please."
    said = [lost] + [session._enter(p) for p in session.run.entered(t)]
    if not session.run.is_marked("FollowPerson"):
        session.following = False
    return " ".join(s for s in said if s)


def preempted(session: Any, target: str, resume: Callable[[], tuple[bool, str]]) -> tuple[bool, str]:
    """The drive to ``target`` stopped because the user spoke: interrupt it, or drive on.

    With a ``NewCommand`` transition out of the executing action the token goes to its
    recovery and the new command is taken now; else ``resume()`` drives on, and the
    command waits until the action has ended (:func:`after_action`).
    """
    text, session.scheduled = session.scheduled, None
    t = session.run.interrupt(Condition.NEW_COMMAND)
    if t is None:
        session.queued = text
        ok, said = resume()
        return ok, said
    said = [f"(You said \"{text}\" while I was driving to {target}: I stop.)"]
    said += [session._enter(p) for p in session.run.entered(t)]
    said.append(session._handle(text).reply if text else "")
    return True, " ".join(s for s in said if s)


def after_action(session: Any) -> str:
    """Take the command the user gave while an action that cannot be interrupted ran."""
    text, session.queued = getattr(session, "queued", None), None
    if not text:
        return ""
    return f"(Now: \"{text}\".) " + session._handle(text).reply
