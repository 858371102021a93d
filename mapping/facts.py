"""A semantic map as world facts (DESIGN.md's schema), and storing them in a world KB.

All poses are ``pose(X, Y, Theta)`` in metres / radians in the map frame.

===============================================  =========================================
fact                                             from
===============================================  =========================================
``area(A)``, ``area_tag(A, pose(X,Y,Th))``       each area tag
``label(S, Phrase)``                             areas: the tag's label, else the words of
                                                 the name; objects: the class phrase
                                                 (``label(door1, door)``) and the tag's
                                                 label when given
``object(O, pose(X,Y,Th), Props)``               Props ``[size-size(W,D,H), color-brown,
                                                 open-false, ...]`` (atoms and numbers)
``instance_of(O, Class)``                        the tag's ``type``
``in_area(O, A)``                                the area the object is in
``approach(O, pose(X,Y,Th))``                    the free pose in front of it, facing it
``cell(Id, box(X0,Y0,X1,Y1), A, Objs,            each cell; ``A`` is ``''`` for an empty
doors(N,E,S,W))``                                cell, N/E/S/W are ``true``/``false``
``door_between(D, A, B)``                        a door with areas on both sides (A: the
                                                 side it faces)
``topo_node(Id, static|dynamic, pose, A)``       each topological node
``topo_edge(N1, N2, navigate|cross_door(D))``    each edge, in both directions
===============================================  =========================================
"""

from __future__ import annotations

from typing import Any

from kb.terms import Compound, Var, pair, term

from mapping.cellmap import Cell, sorted_cells

__all__ = ["world_facts", "object_facts", "area_facts", "cell_fact", "topology_facts",
           "MAPPING_PATTERNS", "store_world_map", "apply_update"]


def _pose(x: float, y: float, th: float) -> Compound:
    return term("pose", float(x), float(y), float(th))


def _value(v: Any) -> Any:
    if isinstance(v, bool):
        return "true" if v else "false"
    return v


def _behaviour(text: str) -> Any:
    if text.startswith("cross_door(") and text.endswith(")"):
        return term("cross_door", text[len("cross_door("):-1])
    return text


def area_facts(sm) -> list[Compound]:
    """area/1, area_tag/2 and label/2 of every area."""
    out: list[Compound] = []
    for a in sm.tags.areas:
        out.append(term("area", a.name))
        out.append(term("area_tag", a.name, _pose(a.x, a.y, a.theta)))
        out.append(term("label", a.name, a.phrase))
    return out


def object_facts(sm, name: str) -> list[Compound]:
    """object/3, instance_of/2, label/2, in_area/2 and approach/2 of one object."""
    o = sm.tags.object(name)
    if o is None:
        return []
    props = [pair("size", term("size", *(float(s) for s in o.size)))]
    props.extend(pair(k, _value(v)) for k, v in o.properties)
    out = [term("object", o.name, _pose(o.x, o.y, o.theta), props),
           term("instance_of", o.name, o.type),
           term("label", o.name, o.class_phrase)]
    if o.label and o.label != o.class_phrase:
        out.append(term("label", o.name, o.label))
    area = sm.object_areas.get(o.name)
    if area:
        out.append(term("in_area", o.name, area))
    pose = sm.approaches.get(o.name)
    if pose is not None:
        out.append(term("approach", o.name, _pose(*pose)))
    return out


def cell_fact(c: Cell) -> Compound:
    """``cell(Id, box(X0,Y0,X1,Y1), Area, Objects, doors(N,E,S,W))``."""
    return term("cell", c.id, term("box", *(float(v) for v in c.box)), c.area, list(c.objects),
                term("doors", *("true" if d else "false" for d in c.doors)))


def topology_facts(sm) -> list[Compound]:
    """door_between/3, topo_node/4 and topo_edge/3 (both directions)."""
    out: list[Compound] = []
    for door, ds in sm.door_sides.items():
        if ds.areas:
            out.append(term("door_between", door, *ds.areas))
    g = sm.topology
    for nid, a in g.nodes(data=True):
        out.append(term("topo_node", nid, a["kind"], _pose(a["x"], a["y"], a["theta"]), a["area"]))
    for u, v, a in g.edges(data=True):
        beh = _behaviour(a["behaviour"])
        out.append(term("topo_edge", u, v, beh))
        out.append(term("topo_edge", v, u, beh))
    return out


def world_facts(sm) -> list[Compound]:
    """Every mapping-derived world fact of a semantic map, in a stable order."""
    out = area_facts(sm)
    for o in sm.tags.objects:
        out.extend(object_facts(sm, o.name))
    out.extend(cell_fact(c) for c in sorted_cells(sm.cells))
    out.extend(topology_facts(sm))
    return out


def _v(name: str) -> Var:
    return Var(name)


MAPPING_PATTERNS: tuple[Compound, ...] = (
    term("area", _v("_")),
    term("area_tag", _v("_"), _v("_")),
    term("object", _v("_"), _v("_"), _v("_")),
    term("instance_of", _v("_"), _v("_")),
    term("in_area", _v("_"), _v("_")),
    term("approach", _v("_"), _v("_")),
    term("cell", _v("_"), _v("_"), _v("_"), _v("_"), _v("_")),
    term("door_between", _v("_"), _v("_"), _v("_")),
    term("topo_node", _v("_"), _v("_"), _v("_"), _v("_")),
    term("topo_edge", _v("_"), _v("_"), _v("_")),
)
"""The world facts a build replaces wholesale (labels are retracted per symbol: those of the
areas and objects the world held, so labels of other symbols survive a rebuild)."""


def store_world_map(kb, sm) -> int:
    """Replace the world's mapping-derived facts by those of ``sm``, in one transaction.

    First the labels of every area and object the world knew, then every fact matching
    :data:`MAPPING_PATTERNS`, are retracted; then :func:`world_facts` are asserted.  So
    building twice gives the same world.  Returns the number of facts asserted.
    """
    facts = world_facts(sm)
    with kb.transaction():
        known: set[str] = set()
        for ans in kb.query(term("area", Var("A"))):
            known.add(ans["A"])
        for ans in kb.query(term("object", Var("O"), Var("_P"), Var("_Q"))):
            known.add(ans["O"])
        for name in sorted(n for n in known if isinstance(n, str)):
            kb.retract_all(term("label", name, Var("_")))
        for pat in MAPPING_PATTERNS:
            kb.retract_all(pat)
        for f in facts:
            kb.assert_(f)
    return len(facts)


def apply_update(kb, update) -> None:
    """Apply an incremental :class:`mapping.build.Update` to a world KB, in one transaction."""
    with kb.transaction():
        for f in update.retract:
            kb.retract(f)
        for f in update.assert_:
            kb.assert_(f)
