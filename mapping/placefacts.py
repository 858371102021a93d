"""The augmented navigation graph as world facts, and storing them in a world KB.

===================================================  ===================================
fact                                                 meaning
===================================================  ===================================
``place(office1, office)``                           a place of the ANG and its label
                                                     (the place category)
``place_vertex(office1, 7, pose(X, Y, 0.0))``        LSTM vertex 7 belongs to office1;
                                                     asserted in LSTM order, so the
                                                     first is where the place was first
                                                     seen (paper 001's go-to target, and
                                                     what ``position/2`` answers)
``place_transition(corridor1, office1, P)``          the ANG edge weight e_ij of eq. (4)
                                                     (only non-zero ones, directed)
``label(office1, 'office 1')``                       the words of the name
``label(office1, office)``                           the category's words, so "go to the
                                                     office" grounds through the places
                                                     (several offices: the user is asked
                                                     which); left out when the world
                                                     already calls something else so
                                                     (an area ``laboratory``): world
                                                     names win
``in_area(office1, phdRoom)``                        in a world with a cell map: the area
                                                     of the cells holding most of the
                                                     place's vertices, so the robot can
                                                     ask "the one in the phd room?"
===================================================  ===================================
"""

from __future__ import annotations

from kb.terms import Compound, Var, term

from mapping.placegraph import AugmentedNavigationGraph, place_phrase

__all__ = ["place_facts", "store_places", "PLACE_PATTERNS"]

#: Patterns matching every fact this module asserts except the labels.
PLACE_PATTERNS = (
    term("place", Var("_P"), Var("_L")),
    term("place_vertex", Var("_P"), Var("_I"), Var("_Pose")),
    term("place_transition", Var("_A"), Var("_B"), Var("_E")),
    term("place_pose", Var("_P"), Var("_Pose")),
)


def place_facts(ang: AugmentedNavigationGraph, taken: frozenset[str] = frozenset(), areas: dict[str, str] | None = None) -> list[Compound]:
    """place/2, label/2, place_vertex/3, place_transition/3 (and in_area/2) of every place and edge.

    Args:
        ang: the augmented navigation graph.
        taken: phrases the world already uses for something else; a place's
            category phrase in it is not asserted as the place's label.
        areas: place name -> the world area it lies in (in_area/2 facts).
    """
    out: list[Compound] = []
    for p in ang.places:
        out.append(term("place", p.name, p.label))
        out.append(term("label", p.name, place_phrase(p.name)))
        if place_phrase(p.label) not in taken:
            out.append(term("label", p.name, place_phrase(p.label)))
        if areas and areas.get(p.name):
            out.append(term("in_area", p.name, areas[p.name]))
        for v in p.vertices:
            vx = ang.vertices[v]
            out.append(term("place_vertex", p.name, int(v), term("pose", round(vx.x, 3), round(vx.y, 3), 0.0)))
    for (a, b), e in sorted(ang.transitions.items()):
        out.append(term("place_transition", a, b, round(float(e), 6)))
    return out


def store_places(kb, ang: AugmentedNavigationGraph) -> int:
    """Replace the world's place facts by those of ``ang``, in one transaction.

    The labels of the places being replaced are retracted too; other labels
    (areas, objects) are left alone.

    Args:
        kb: an open :class:`kb.store.WorldKB`.
        ang: the augmented navigation graph.

    Returns:
        the number of facts asserted.
    """
    old = {a["P"] for a in kb.query(term("place", Var("P"), Var("L")))}
    facts = place_facts(ang, _taken_phrases(kb, old), _areas_of_places(kb, ang))
    with kb.transaction():
        for name in sorted(old):
            kb.retract_all(term("label", name, Var("_")))
            kb.retract_all(term("in_area", name, Var("_")))
        for pattern in PLACE_PATTERNS:
            kb.retract_all(pattern)
        for f in facts:
            kb.assert_(f)
    return len(facts)


def _taken_phrases(kb, places: set[str]) -> frozenset[str]:
    """The words the world already uses for its areas and objects (their labels and names)."""
    taken = set()
    for a in kb.query(term("label", Var("S"), Var("P"))):
        text = getattr(a["P"], "value", a["P"])
        if a["S"] not in places and isinstance(text, str):
            taken.add(" ".join(text.lower().split()))
    for a in kb.query(term("area", Var("A"))):
        if isinstance(a["A"], str):
            taken.add(place_phrase(a["A"]))
    for a in kb.query(term("object", Var("O"), Var("_P"), Var("_Q"))):
        if isinstance(a["O"], str):
            taken.add(place_phrase(a["O"]))
    return frozenset(taken)


def _areas_of_places(kb, ang: AugmentedNavigationGraph) -> dict[str, str]:
    """Place -> the area of the cell map holding most of its vertices (none without a cell map)."""
    boxes = []
    for a in kb.query(term("cell", Var("_I"), Var("B"), Var("A"), Var("_O"), Var("_D"))):
        box, area = a["B"], a["A"]
        if isinstance(area, str) and area and isinstance(box, Compound) and len(box.args) == 4:
            boxes.append((tuple(float(v) for v in box.args), area))
    if not boxes:
        return {}
    out = {}
    for p in ang.places:
        votes: dict[str, int] = {}
        for v in p.vertices:
            x, y = ang.vertices[v].x, ang.vertices[v].y
            for (x0, y0, x1, y1), area in boxes:
                if x0 <= x < x1 and y0 <= y < y1:
                    votes[area] = votes.get(area, 0) + 1
                    break
        if votes:
            out[p.name] = max(sorted(votes), key=lambda k: votes[k])
    return out
