"""The fleet's merge rules: what a pulled statement does to this world.

Every fact text is a last-writer-wins register (:class:`~semmap.sync_state.Register`):
a statement (present or retracted) replaces the agreed one when its
``(stamp, robot)`` is larger; stamps come from a hybrid clock (wall time, but
always past every stamp the robot has seen), so a change made after seeing
another is ordered after it on every machine.  On top of that, for *keyed*
predicates one name holds one fact:

* ``object/3`` by name: two robots moving one object -- the later
  observation wins, the other pose goes to ``object_history/3`` (with the
  time of its statement) on every world;
* ``approach/2``, ``in_area/2``, ``area_tag/2``, ``cell/5``, ``topo_node/4``
  by their first argument: the later statement wins;
* a name two robots MINTED (each pushed its first ``object/3`` of a name it
  had not seen) is two things: the earlier mint keeps the name, the later
  robot's facts of its mint batch are renamed ``Name_robot`` on every world
  (its own too, which then pushes the rename) and the clash is reported.

Every world that has pulled the same statements decides the same way, in
whatever order it pulled them (the rules compare stamps, never arrival).
"""

from __future__ import annotations

import re
from dataclasses import dataclass, field, replace
from typing import Any, Callable, Iterable

from kb.terms import Compound, to_text
from semmap.sync_state import Register, SyncState

__all__ = ["Pulled", "Decision", "fact_key", "decide", "KEYED", "mentions", "renamed"]

KEYED = {("object", 3), ("approach", 2), ("in_area", 2), ("area_tag", 2), ("cell", 5), ("topo_node", 4)}
"""Predicates holding one fact per first argument (a name's pose, area, ...)."""


def fact_key(fact: Any) -> str | None:
    """``functor/arity:first-argument`` for a keyed fact, else None."""
    if isinstance(fact, Compound) and (fact.functor, len(fact.args)) in KEYED:
        return f"{fact.functor}/{len(fact.args)}:{to_text(fact.args[0])}"
    return None


@dataclass(frozen=True)
class Pulled:
    """One statement read from another robot's graph."""

    robot: str
    text: str
    fact: Any
    present: bool
    seq: int
    stamp: int
    mint: bool

    @property
    def order(self) -> tuple[int, str]:
        return (self.stamp, self.robot)


@dataclass
class Decision:
    """What a pull does: the KB's target state per fact, the new registers, what to report."""

    ops: dict[str, tuple[Any, bool]] = field(default_factory=dict)   # text -> (fact, present)
    registers: dict[str, Register] = field(default_factory=dict)
    applied: int = 0
    superseded: int = 0
    moves: list[str] = field(default_factory=list)
    clashes: list[str] = field(default_factory=list)


def mentions(value: Any, name: str) -> bool:
    """True when the atom ``name`` occurs anywhere in ``value``."""
    if isinstance(value, str):
        return value == name
    if isinstance(value, Compound):
        return any(mentions(a, name) for a in value.args)
    if isinstance(value, list):
        return any(mentions(a, name) for a in value)
    return False


def renamed(value: Any, old: str, new: str) -> Any:
    """``value`` with every atom ``old`` replaced by ``new``."""
    if isinstance(value, str):
        return new if value == old else value
    if isinstance(value, Compound):
        return Compound(value.functor, tuple(renamed(a, old, new) for a in value.args))
    if isinstance(value, list):
        return [renamed(a, old, new) for a in value]
    return value


def _history(fact: Compound, stamp: int) -> Compound:
    return Compound("object_history", (fact.args[0], fact.args[1], round(stamp / 1e6, 3)))


def _clash_name(name: str, robot: str) -> str:
    return f"{name}_{re.sub(r'[^A-Za-z0-9_]', '_', robot)}"


class _View:
    """The agreed registers with this pull's decisions laid over them."""

    def __init__(self, state: SyncState, decision: Decision, texts: list[str]):
        self.state = state
        self.d = decision
        self.base = state.registers(texts)
        self.by_key: dict[str, dict[str, Register]] = {}  # this pull's registers of keyed facts
        self.agreed_keys: dict[str, list[Register]] = {}    # the agreed present facts of those keys

    def prefetch(self, keys: Iterable[str]) -> None:
        """Load the agreed holders of ``keys`` in a few queries (not one a pulled fact)."""
        found = self.state.present_with_keys(keys)
        self.agreed_keys.update({k: found.get(k, []) for k in keys})

    def get(self, text: str) -> Register | None:
        return self.d.registers.get(text) or self.base.get(text) or self._load(text)

    def _load(self, text: str) -> Register | None:
        reg = self.state.register(text)
        if reg is not None:
            self.base[text] = reg
        return reg

    def holders(self, key: str, text: str) -> list[Register]:
        agreed = self.agreed_keys.get(key)
        if agreed is None:
            agreed = self.agreed_keys[key] = self.state.present_with_key(key)
        regs = {r.text: r for r in agreed}
        regs.update(self.by_key.get(key, {}))
        return [r for t, r in regs.items() if r.present and t != text]

    def set(self, reg: Register, fact: Any) -> None:
        self.d.registers[reg.text] = reg
        self.d.ops[reg.text] = (fact, reg.present)
        if reg.key is not None:
            self.by_key.setdefault(reg.key, {})[reg.text] = reg


def decide(state: SyncState, me: str, pulled: list[Pulled], parse: Callable[[str], Any]) -> Decision:
    """Decide what the ``pulled`` statements do to this world (nothing is changed here).

    ``parse`` turns an agreed fact's text back into its term (for renames and history).
    """
    d = Decision()
    view = _View(state, d, [p.text for p in pulled])
    view.prefetch({k for p in pulled if (k := fact_key(p.fact)) is not None})
    renames = _clashes(view, me, pulled, parse, d)
    for p in sorted(pulled, key=lambda p: (p.stamp, p.robot, p.seq, p.text)):
        for old, new in renames.get((p.robot, p.seq), ()):
            if mentions(p.fact, old):
                fact = renamed(p.fact, old, new)
                p = replace(p, fact=fact, text=to_text(fact), mint=False)
        _decide_one(view, p, d, parse)
    return d


def _decide_one(view: _View, p: Pulled, d: Decision, parse: Callable[[str], Any]) -> None:
    reg = view.get(p.text)
    if reg is not None and reg.order >= p.order:
        d.superseded += 1
        return
    key = fact_key(p.fact)
    new = Register(p.text, p.present, p.stamp, p.robot, p.seq, p.mint, key)
    if p.present and key:
        for holder in view.holders(key, p.text):
            new = _resolve_key(view, holder, new, p, d, parse)
    view.set(new, p.fact)
    d.applied += 1


def _resolve_key(view: _View, holder: Register, new: Register, p: Pulled, d: Decision,
                 parse: Callable[[str], Any]) -> Register:
    """Two facts for one key: the later statement stays; an object's other pose becomes history."""
    if holder.order > new.order:
        loser, loser_stamp, winner, lost = p.fact, p.stamp, holder.origin, p.robot
        new = replace(new, present=False)
    else:
        loser, loser_stamp, winner, lost = parse(holder.text), holder.stamp, p.robot, holder.origin
        view.set(replace(holder, present=False), loser)
    if p.fact.functor == "object":
        hist = _history(loser, loser_stamp)
        text = to_text(hist)
        order = max(holder.order, new.order)
        old = view.get(text)
        if old is None or old.order < order:
            view.set(Register(text, True, order[0], order[1], 0, False, None), hist)
        d.moves.append(f"{to_text(p.fact.args[0])}: {winner}'s observation kept, {lost}'s pose "
                       "moved to object_history/3")
    return new


def _clashes(view: _View, me: str, pulled: list[Pulled], parse: Callable[[str], Any],
             d: Decision) -> dict[tuple[str, int], list[tuple[str, str]]]:
    """Names minted twice: which pulled mint batches are renamed; local ones are renamed at once."""
    mints: dict[str, list[tuple[tuple[int, str], str, int, bool, Any]]] = {}
    for p in pulled:
        if p.present and p.mint and p.fact.functor == "object" and len(p.fact.args) == 3:
            mints.setdefault(str(p.fact.args[0]), []).append((p.order, p.robot, p.seq, False, p.fact))
    renames: dict[tuple[str, int], list[tuple[str, str]]] = {}
    if not mints:
        return renames
    batches: dict[tuple[str, int], set[str]] = {}
    for q in pulled:
        batches.setdefault((q.robot, q.seq), set()).add(q.text)
    for name, incoming in mints.items():
        robots = {m[1] for m in incoming}
        local = [(h.order, h.origin, h.seq, True, _parsed(parse, h.text))
                 for h in view.holders(f"object/3:{to_text(name)}", "") if h.mint and h.origin not in robots]
        everyone = sorted(incoming + local, key=lambda m: m[:4])
        keeper = everyone[0]
        keep_texts = batches.get((keeper[1], keeper[2]), set())
        for _order, robot, seq, is_local, fact in everyone[1:]:
            if robot == keeper[1] or same_thing(keeper[4], fact):
                continue
            new_name = _clash_name(name, robot)
            d.clashes.append(f"{name} was minted by {keeper[1]} and by {robot} for different things; "
                             f"{robot}'s is now {new_name}")
            if is_local:
                _rename_local(view, me, robot, seq, name, new_name, keep_texts, parse)
            else:
                renames.setdefault((robot, seq), []).append((name, new_name))
    return renames


SAME_THING_RADIUS = 1.0
"""Metres: two robots that mint one name for objects this close (and of one kind) mean one thing."""


def _parsed(parse: Callable[[str], Any], text: str) -> Any:
    try:
        return parse(text)
    except Exception:  # noqa: BLE001 - an unreadable register is no evidence of one thing
        return None


def same_thing(a: Any, b: Any) -> bool:
    """Whether two minted ``object/3`` facts of one name describe one thing: their poses
    lie within :data:`SAME_THING_RADIUS` and their ``type`` properties (when given) agree.
    Two robots started from one building's map mint every object of it alike.

    Examples:
        >>> from kb.terms import term
        >>> def obj(x, y):
        ...     return term("object", "door1", term("pose", x, y, 0.0), [])
        >>> same_thing(obj(1.0, 2.0), obj(1.2, 2.1))
        True
        >>> same_thing(obj(1.0, 2.0), obj(9.0, 2.0))
        False
    """
    try:
        pa, pb = a.args[1], b.args[1]
        dx, dy = float(pa.args[0]) - float(pb.args[0]), float(pa.args[1]) - float(pb.args[1])
    except (AttributeError, IndexError, TypeError, ValueError):
        return False
    return dx * dx + dy * dy <= SAME_THING_RADIUS ** 2 and _kind(a) == _kind(b)


def _kind(fact: Any) -> str | None:
    props = fact.args[2] if isinstance(fact.args[2], (list, tuple)) else ()
    for item in props:
        if getattr(item, "functor", None) == "-" and len(item.args) == 2 and str(item.args[0]) == "type":
            return str(item.args[1])
    return None


def _rename_local(view: _View, me: str, robot: str, seq: int, name: str, new_name: str,
                  keep: set[str], parse: Callable[[str], Any]) -> None:
    """Rename, in this world, the facts of ``robot``'s mint batch that mention ``name``."""
    for reg in view.state.said_by(robot):
        if reg.seq != seq or not reg.present:
            continue
        fact = parse(reg.text)
        if not mentions(fact, name):
            continue
        new_fact = renamed(fact, name, new_name)
        new_text = to_text(new_fact)
        if robot == me:
            view.d.ops[new_text] = (new_fact, True)  # no register: the next push states it
        else:
            view.set(Register(new_text, True, reg.stamp, robot, seq, False, fact_key(new_fact)), new_fact)
        if reg.text not in keep:
            view.set(replace(reg, present=False), fact)
