"""The place figures repeat, and docs/places.md quotes them as bench/places.py wrote them."""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def bench():
    spec = importlib.util.spec_from_file_location("bench_places", ROOT / "bench" / "places.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_docs_section_is_exactly_what_the_benchmarks_json_gives(bench):
    out = json.loads(bench.FIGURES.read_text())
    text = bench.DOCS.read_text()
    begin = text.index("<!-- bench:places:begin")
    section = text[text.index("-->", begin) + 4: text.index("<!-- bench:places:end -->")]
    assert section == bench.markdown(out)
    assert out["plans"] == len(list((ROOT.parent / "shared" / "data" / "rooms").glob("*_gt_segmentation.png")))


def _pipeline(bench, plan):
    """Leak-free CV and the ANG checks of the default and paper-only graphs, on a small plan."""
    desc, labels, segs, order = bench.tour_frames(plan, (96, 72), seeds=(1,), step=0.4, wander=1)
    accs, chosen = bench.leak_free_cv(desc, labels, segs, order, folds=3)
    voc = bench._vocabulary(desc)
    H = np.stack([voc.histogram(d) for d in desc])
    clf, best = bench._fit_best(H, labels, segs)
    model = bench.PlaceModel(voc, clf, bench.SiftExtractor(), bench.VocabularyMethod.NEURAL_GAS)
    tour, recs = bench.recognised_tour(plan, model, 0, size=(96, 72))
    graphs = {}
    for name, params in bench.configurations().items():
        if name in ("default", "paper_only"):
            b, ang = bench.build(model, tour, recs, params)
            graphs[name] = (bench.ang_checks(plan, b, ang, tour), [p.vertices for p in ang.places], sorted(ang.transitions.items()))
    return accs, chosen, best, graphs


def test_the_pipeline_gives_the_same_figures_twice(bench, plan):
    first, second = _pipeline(bench, plan), _pipeline(bench, plan)
    assert first == second
    accs, chosen, _, graphs = first
    assert len(accs) == 3 and all(0.0 <= a <= 1.0 for a in accs)
    assert graphs["default"][0]["rooms_visited"] == len(plan.room_ids)


def test_cv_folds_hold_whole_segments_and_purge_their_neighbours(bench):
    segs = np.repeat(np.arange(20), 10)
    order = np.arange(200) * 0.5
    masks = list(bench.fold_masks(segs, order, 10))
    assert len(masks) == 10
    train, test = masks[0]
    assert set(segs[test].tolist()) == {0, 10}
    # No training frame within GAP_M metres of the tour of a test frame.
    assert np.abs(order[train][:, None] - order[test][None, :]).min() > bench.GAP_M
    assert not (train & test).any() and all(not (a[1] & b[1]).any() for a, b in zip(masks, masks[1:]))


def _room_centre(plan, category, left=True):
    """World (x, y) of the middle of the room of ``category`` (the leftmost or the rightmost one)."""
    rooms = [r for r in plan.room_ids if plan.categories[r] == category]
    cols = {r: np.nonzero(plan.rooms == r)[1].mean() for r in rooms}
    r = min(rooms, key=cols.get) if left else max(rooms, key=cols.get)
    rows, cs = np.nonzero(plan.rooms == r)
    return r, plan.pixel_to_world(rows.mean(), cs.mean())


def test_ang_checks_say_which_rooms_fail_and_set_apart_rooms_the_recogniser_never_saw(bench, plan):
    from types import SimpleNamespace as NS

    rooms = {k: _room_centre(plan, *k) for k in [("corridor", True), ("office", True), ("laboratory", True), ("office", False), ("kitchen", True)]}
    office_b = rooms[("office", False)][0]
    # One place per room; the second office's frames were taken for a laboratory's.
    labels = ["corridor", "office", "laboratory", "laboratory", "kitchen"]
    vertices = [NS(x=xy[0], y=xy[1]) for _, xy in rooms.values()]
    places = [NS(name=f"{lab}{k}", label=lab, vertices=(k,)) for k, lab in enumerate(labels)]
    by_name = {p.name: p for p in places}
    # And an edge between the first office and the kitchen, which have no door between them.
    edges = {("corridor0", p.name): 0.2 for p in places[1:]} | {("office1", "kitchen4"): 0.2}
    ang = NS(places=places, transitions=edges, place=by_name.__getitem__)
    corridor = rooms[("corridor", True)][0]
    tour = NS(rooms=np.array([corridor] + [r for r, _ in list(rooms.values())[1:] for r in (r, corridor)]))
    b = NS(vertices=vertices)

    res = bench.ang_checks(plan, b, ang, tour, trained_rooms=plan.room_ids)
    assert res["failing"] == ["edges_between_non_adjacent_rooms", "places_with_a_wrong_label", "same_label_rooms_not_split"]
    assert res["failing_rooms"]["edges_between_non_adjacent_rooms"] == [tuple(sorted((rooms[("office", True)][0], rooms[("kitchen", True)][0])))]
    assert res["failing_rooms"]["places_with_a_wrong_label"] == [(office_b,)]
    assert res["failing_rooms"]["same_label_rooms_not_split"] == [(office_b,)]
    assert res["failing_in_trained_rooms"] == res["failing"]
    # The recogniser never trained in that office: what fails there is set apart, the rest still counts.
    unseen = bench.ang_checks(plan, b, ang, tour, trained_rooms=[r for r in plan.room_ids if r != office_b])
    assert unseen["failing"] == res["failing"]
    assert unseen["failing_in_trained_rooms"] == ["edges_between_non_adjacent_rooms"]
    assert "failing_in_trained_rooms" not in bench.ang_checks(plan, b, ang, tour)
