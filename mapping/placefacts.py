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
                                                     which)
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


def place_facts(ang: AugmentedNavigationGraph) -> list[Compound]:
    """place/2, label/2, place_vertex/3 and place_transition/3 of every place and edge."""
    out: list[Compound] = []
    for p in ang.places:
        out.append(term("place", p.name, p.label))
        out.append(term("label", p.name, place_phrase(p.name)))
        out.append(term("label", p.name, place_phrase(p.label)))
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
    facts = place_facts(ang)
    old = {a["P"] for a in kb.query(term("place", Var("P"), Var("L")))}
    with kb.transaction():
        for name in sorted(old):
            kb.retract_all(term("label", name, Var("_")))
        for pattern in PLACE_PATTERNS:
            kb.retract_all(pattern)
        for f in facts:
            kb.assert_(f)
    return len(facts)
