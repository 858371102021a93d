"""Benchmark of the place pipeline of paper 001 on SYNTHETIC frames (sim/placesynth.py).

Every floor plan of ../shared/data/rooms (real plans, synthetic category-textured frames).
Prints, each figure beside its baseline or the paper's:

1. **place classification, leak-free** (Freiburg52_scan, 320x240): frames of three
   training tours (own wander points, sway and lighting) cut into contiguous tour
   segments of SEGMENT_M metres; 10 folds of whole segments (segment k in fold k mod 10),
   the training side purged of frames within GAP_M metres of the test segments; inside
   each training fold the Neural Gas vocabulary is learnt and C and gamma are chosen by an
   inner 3-fold CV over segments (the paper: "10-fold cross validation ... considering
   also the search for the optimal parameters"); the old protocol (vocabulary on every
   frame, shuffled frames, C = 100) is the baseline.  Paper 001 on COLD: 96.62 %;
2. **cross-building**: the model learnt on all of Freiburg52_scan's training frames, tested
   on frames of another generated building (office_a: another plan, other rooms' looks),
   on the categories both have;
3. **ANG checks on every plan, several seeds**: one recogniser per plan (its own training
   tour, 160x120 frames, the same settings for every plan), then for each test tour (SEEDS)
   the ANG with paper 001's rules alone (``paper_only=True``), with the default (paper +
   the extra rules of ``mapping.placetypes.EXTRA_RULES``), and with the default less each
   extra rule it keeps on and plus each it leaves off (``DEFAULT_OFF``: the ablation);
   the ``door_split`` rule needs the doors the world knows: here each plan's door lines
   are its ground-truth doorways, exactly as bench/rooms.py's "doors" condition derives
   them (``doorways()``: each doorway piece of the ``_gt_segmentation`` image becomes a
   line), standing for "the user tagged every door" (paper 000's door tags); every
   configuration gets them except ``paper_only`` and ``default_without_doors`` (the
   default with no door known, which is also the default less ``door_split``,
   ``door_association``, ``doorway_rejoin``, ``door_rooms`` and ``door_room_vote``, the five rules
   that use door lines);
   failing checks counted per check, per plan and seed, and which configurations are at
   least as good as paper-only on every run and every check (summed).  The rules were
   first made on FIRST_DEVELOPMENT_PLANS (Freiburg52_scan, office_a).  By issue 16 the
   held-out aggregate had been seen, so the split was widened by a fixed rule stated in the
   code (DEVELOPMENT_PLANS: those two, and every second plan of the sorted list of the
   other twelve, starting with the first: six more), the default's rules of issue 16 were
   chosen looking at those eight plans alone (the ANG part only, 160x120 frames, the three
   seeds), and the other six plans were looked at once, in the final run that wrote the
   docs; in the sixth round lab_ipa, the one held-out plan where the default stayed worse than
   paper-only, was looked into (seeds the docs do not report) and joined the development plans
   (LOOKED_INTO).  Each failing check is also set against the rooms the plan's training tour
   entered (``failing_in_trained_rooms`` of :func:`ang_checks`): the checks counted again with only
   what fails on rooms the recogniser was trained in, so that a failure of the recogniser in a room
   it never saw is told apart from one of the place graph's rules;
4. recognition frames/s on 640x480, ANG build time for 10,000 frames, route query time
   (each against its baseline);
5. localisation (summed L2, the paper's, vs mean L2), and how often the summed rule picks
   the same-label place with the fewest vertices.

Figures repeat: fixed seeds, one thread for BLAS, OpenMP and OpenCV (timings excepted).
Ends with one JSON line.  ``--write-docs`` also writes docs/places_figures.json and the
generated section of docs/places.md (between its ``bench:places`` markers).  ``--quick``
runs a small subset (two plans, one seed) for a smoke test.  ``--rules a,b`` adds one
more configuration: the paper plus the named extra rules.  For development:
``--only-ang`` (the ANG checks alone), ``--plans development`` (or plan names) and
``--configs paper_only,default,...``, ``--seeds 3,4,5`` (test tours the docs do not report;
default SEEDS), and ``--generated N [--first-seed S]`` (the ANG checks on N buildings of sim/buildings.py,
seeds S .. S + N - 1, S = 100 by default, instead of the shared plans: new development data; the
fifth round of issue 16 kept 200 .. 247 out of development and ran them once, at its end, the
sixth 300 .. 347);
``--write-docs`` refuses them.

Run: .venv/bin/python bench/places.py [--write-docs]
"""

from __future__ import annotations

import os

for _var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"
# The same arithmetic on every x86-64 machine of the AVX2 level or newer: numpy, OpenBLAS and OpenCV
# pick their kernels by the CPU at start, and an AVX-512 kernel may sum in another order than an
# AVX2 one.  The fifth round's figures, made on that session's machine (its CPU is not on record),
# differed on an AVX2-only one (frame accuracies by up to 4 points, a few ANG checks); these pin
# every library to its AVX2 kernels.  (A machine without AVX2 still gives other figures;
# ``machine`` in the JSON line says where a run was.)


def _cpuinfo(field: str) -> str:
    """The first ``field`` line of /proc/cpuinfo (its value), or "" where there is none."""
    try:
        with open("/proc/cpuinfo") as f:
            return next((ln.split(":", 1)[1].strip() for ln in f if ln.split(":", 1)[0].strip() == field), "")
    except OSError:
        return ""


_FLAGS = set(_cpuinfo("flags").split())
os.environ.setdefault("NPY_DISABLE_CPU_FEATURES", "X86_V4,AVX512_ICL,AVX512_SPR")
os.environ.setdefault("OPENBLAS_CORETYPE", "Haswell")
_CV_OFF = (["AVX512_SKX", "AVX512_COMMON", "AVX512_CLX", "AVX512_CNL", "AVX512_ICL"] if "avx512f" in _FLAGS else []) + \
    (["AVX_VNNI"] if "avx_vnni" in _FLAGS else [])  # OpenCV warns of a feature the CPU lacks
if _CV_OFF:
    os.environ.setdefault("OPENCV_CPU_DISABLE", ",".join(_CV_OFF))

import argparse  # noqa: E402
import dataclasses  # noqa: E402
import json  # noqa: E402
import re  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import cv2  # noqa: E402
import networkx as nx  # noqa: E402
import numpy as np  # noqa: E402

cv2.setNumThreads(1)
ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mapping.placegraph import PlaceGraphBuilder, PlaceGraphParams, TopologicalMap  # noqa: E402
from mapping.placetypes import DEFAULT_OFF, EXTRA_RULES  # noqa: E402
from perception.places import PlaceClassifier, PlaceModel, SiftExtractor, VocabularyMethod  # noqa: E402
from sim.placesynth import SceneRenderer, floor_plan_from_images, plan_tour, room_adjacency  # noqa: E402
from bench.rooms import doorways, load_plan  # noqa: E402
from sim.buildings import generate_building  # noqa: E402

ROOMS = ROOT.parent / "shared" / "data" / "rooms"
DOCS = ROOT / "docs" / "places.md"
FIGURES = ROOT / "docs" / "places_figures.json"
CV_SIZE = (320, 240)  # frames of the classification figures
ANG_SIZE = (160, 120)  # frames of the ANG checks (15 plans x 3 seeds on a busy 2-core machine)
SEEDS = (0, 1, 2)  # test tours (wander points, camera sway, lighting) for the ANG checks
GENERATED_FIRST_SEED = 100  # --generated N: the buildings of seeds 100 .. 100 + N - 1 (sim/buildings.py)
FIRST_DEVELOPMENT_PLANS = ("Freiburg52_scan", "office_a")  # the extra rules were first made on these (before issue 16)


def _all_plan_names() -> list[str]:
    return sorted(p.name[: -len("_gt_segmentation.png")] for p in ROOMS.glob("*_gt_segmentation.png"))


# The development split of issue 16, by a fixed rule (not by which plans failed): the first two
# plans, and every second plan of the sorted list of the others, starting with the first.  The
# default's rules were chosen on these alone; the rest stay held out.
# lab_ipa joined them in the sixth round of issue 16: the one held-out plan where the default failed
# more checks than paper-only, looked into (test seeds 12 to 17) to find why: the synthetic tour went
# through its walls (sim/placesynth.py's plan_tour, fixed).  The other five stay held out.
LOOKED_INTO = ("lab_ipa",)
DEVELOPMENT_PLANS = FIRST_DEVELOPMENT_PLANS + tuple(n for n in _all_plan_names() if n not in FIRST_DEVELOPMENT_PLANS)[::2] \
    + tuple(n for n in LOOKED_INTO if n in _all_plan_names())
TOUR = {"wander": 1, "max_rooms": 8}  # the same tour settings for every plan
N_WORDS = 100
SEGMENT_M = 4.0  # metres of tour per CV segment
GAP_M = 1.0  # training frames this near a test segment (along the tour) are left out
C_GRID = (1.0, 10.0, 100.0, 1000.0)
GAMMA_GRID = (0.25, 1.0, 4.0)  # times the "scale" width 1 / (N_Q var(H))
DOORWAY = 0.4  # metres: a vertex this near a room counts as at that room's door
WITHOUT_DOORS = ("paper_only", "default_without_doors")  # the configurations that get no door lines
CHECKS = ("edges_between_non_adjacent_rooms", "doors_crossed_without_an_edge", "places_spanning_two_rooms",
          "rooms_not_found", "rooms_split_into_several_places", "places_with_a_wrong_label", "same_label_rooms_not_split")


def machine() -> dict:
    """Where the figures were made: the CPU's name, numpy's SIMD kernels in use, OpenCV's build."""
    from numpy._core._multiarray_umath import __cpu_dispatch__, __cpu_features__

    return {"cpu": _cpuinfo("model name"), "numpy_simd": [f for f in __cpu_dispatch__ if __cpu_features__.get(f)], "numpy": np.__version__, "opencv": cv2.__version__}


def plan_doors(name: str) -> tuple:
    """The door lines of plan ``name``: its ground-truth doorways (bench/rooms.py's ``doorways``), as segments."""
    lines, _ = doorways(name, load_plan(name))
    return tuple((d.p0, d.p1) for d in lines)


def plans(names=None):
    """Every floor plan of ROOMS (name -> FloorPlan), categories drawn with seed 1."""
    names = names or _all_plan_names()
    return {n: floor_plan_from_images(ROOMS / f"{n}.png", ROOMS / f"{n}_gt_segmentation.png", seed=1) for n in names}


# ------------------------------------------------------------------------ 1. classification


def tour_frames(plan, size, seeds, step=0.5, wander=2, world_seed=0):
    """Descriptors, labels, segment ids and frame positions of training tours, one per seed."""
    ext = SiftExtractor()
    desc, labels, segs, order = [], [], [], []
    for k, seed in enumerate(seeds):
        t = plan_tour(plan, step=step, seed=seed, wander=wander)
        r = SceneRenderer(plan, size, seed=seed, world_seed=world_seed)
        s = np.arange(len(t)) * step
        desc += [ext(r.render(p, q, i)) for i, (p, q) in enumerate(zip(t.poses, t.rooms))]
        labels += [plan.categories[int(q)] for q in t.rooms]
        segs += (100_000 * k + (s // SEGMENT_M).astype(int)).tolist()
        order += (1e6 * k + s).tolist()  # metres along the tour (tours far apart)
    return desc, np.asarray(labels), np.asarray(segs), np.asarray(order)


def _vocabulary(desc, seed=0):
    return PlaceModel.learn_vocabulary(desc, N_WORDS, VocabularyMethod.NEURAL_GAS, max_samples=15000, seed=seed)


def _fit_best(H, y, groups):
    """C and gamma by a 3-fold CV over segments (inner), then the classifier on all of H."""
    var = H.var()
    scale = 1.0 / (H.shape[1] * var) if var > 0 else 1.0
    uniq = np.unique(groups)
    inner = [np.isin(groups, uniq[k::3]) for k in range(3)]
    best, best_acc = (100.0, scale), -1.0
    for c in C_GRID:
        for g in GAMMA_GRID:
            accs = []
            for te in inner:
                if len(set(y[~te].tolist())) < 2 or not te.any():
                    continue
                clf = PlaceClassifier(C=c, gamma=g * scale).fit(H[~te], y[~te])
                accs.append(np.mean(np.asarray(clf.predict(H[te])) == y[te]))
            acc = float(np.mean(accs)) if accs else 0.0
            if acc > best_acc + 1e-12:
                best, best_acc = (c, g * scale), acc
    return PlaceClassifier(C=best[0], gamma=best[1]).fit(H, y), best


def fold_masks(segs, order, folds=10):
    """(train, test) boolean masks: whole segments k with k mod ``folds`` = f in test fold f;
    the training side without the frames within GAP_M metres (along the tour) of a test frame."""
    uniq = np.unique(segs)
    for f in range(folds):
        test = np.isin(segs, uniq[f::folds])
        if test.any():
            near = np.abs(order[:, None] - order[test][None, :]).min(axis=1) <= GAP_M
            yield ~test & ~near, test


def leak_free_cv(desc, labels, segs, order, folds=10):
    """Accuracy per fold, the protocol of section 1 of the module docstring."""
    accs, chosen = [], []
    for train, test in fold_masks(segs, order, folds):
        voc = _vocabulary([desc[i] for i in np.flatnonzero(train)])
        H = np.stack([voc.histogram(d) for d in desc])
        clf, (c, g) = _fit_best(H[train], labels[train], segs[train])
        accs.append(float(np.mean(np.asarray(clf.predict(H[test])) == labels[test])))
        chosen.append([float(c), round(float(g), 4)])
    return accs, chosen


def shuffled_cv(desc, labels, folds=10):
    """The old protocol (the baseline): vocabulary on every frame, shuffled stratified folds, C = 100."""
    from sklearn.model_selection import StratifiedKFold

    voc = _vocabulary(desc)
    H = np.stack([voc.histogram(d) for d in desc])
    accs = []
    for tr, te in StratifiedKFold(folds, shuffle=True, random_state=0).split(H, labels):
        clf = PlaceClassifier(C=100).fit(H[tr], labels[tr])
        accs.append(float(np.mean(np.asarray(clf.predict(H[te])) == labels[te])))
    return accs


def classification(plan, other, out):
    """Sections 1 and 2; returns the model learnt on all training frames of ``plan``."""
    t0 = time.perf_counter()
    desc, labels, segs, order = tour_frames(plan, CV_SIZE, seeds=(1, 3, 5))
    print(f"classification: {len(desc)} frames of 3 training tours, {len(np.unique(segs))} segments of {SEGMENT_M:g} m "
          f"({time.perf_counter() - t0:.0f} s)")
    accs, chosen = leak_free_cv(desc, labels, segs, order)
    base = shuffled_cv(desc, labels)
    out.update(cv_frames=len(desc), cv_segments=int(len(np.unique(segs))),
               cv_accuracy=round(100 * float(np.mean(accs)), 2), cv_std=round(100 * float(np.std(accs)), 2),
               cv_chosen_C_gamma=chosen, cv_accuracy_shuffled_baseline=round(100 * float(np.mean(base)), 2),
               cv_std_shuffled_baseline=round(100 * float(np.std(base)), 2))
    print(f"leak-free 10-fold CV (segments, vocabulary and C/gamma inside each fold): {out['cv_accuracy']:.2f} % +- {out['cv_std']:.2f}; "
          f"baseline shuffled frames, vocabulary on all, C = 100: {out['cv_accuracy_shuffled_baseline']:.2f} %  (paper 001 on COLD: 96.62 %)")
    print(f"  C, gamma chosen per fold: {chosen}")
    voc = _vocabulary(desc)
    H = np.stack([voc.histogram(d) for d in desc])
    clf, best = _fit_best(H, labels, segs)
    model = PlaceModel(voc, clf, SiftExtractor(), VocabularyMethod.NEURAL_GAS)
    # 2. cross-building: office_a's rooms with other looks (world_seed 7), its own categories.
    t = plan_tour(other, step=0.5, seed=0, wander=2)
    r = SceneRenderer(other, CV_SIZE, seed=11, world_seed=7)
    truth = [other.categories[int(q)] for q in t.rooms]
    known = [i for i, c in enumerate(truth) if c in model.classes]
    hits = [model.recognise(r.render(t.poses[i], t.rooms[i], i)).label == truth[i] for i in known]
    same = plan_tour(plan, step=0.5, seed=7, wander=2)
    rs = SceneRenderer(plan, CV_SIZE, seed=11, world_seed=0)
    same_hits = [model.recognise(rs.render(p, q, i)).label == plan.categories[int(q)] for i, (p, q) in enumerate(zip(same.poses, same.rooms))]
    out.update(cross_building_accuracy=round(100 * float(np.mean(hits)), 2), cross_building_frames=len(known),
               cross_building_frames_unknown_category=len(truth) - len(known),
               new_tour_same_building_accuracy=round(100 * float(np.mean(same_hits)), 2), model_C_gamma=[float(best[0]), round(float(best[1]), 4)])
    print(f"cross-building (train Freiburg52_scan, test office_a with other looks, {len(known)} frames of shared categories): "
          f"{out['cross_building_accuracy']:.2f} %; baseline a new tour of the same building: {out['new_tour_same_building_accuracy']:.2f} %")
    return model


# ------------------------------------------------------------------------ 3. ANG checks


def configurations(extra_rules=None, only=None):
    """name -> PlaceGraphParams: paper-only, default, the default less each extra rule it keeps on
    and plus each it leaves off (``DEFAULT_OFF``), and paper + ``extra_rules``; ``only``: these names."""
    base = PlaceGraphParams()
    out = {"paper_only": PlaceGraphParams(paper_only=True), "default": base}
    out["default_without_doors"] = base  # no door lines given (ang_suite): the door_split rule does nothing
    for rule, off in EXTRA_RULES.items():
        if rule == "door_split":
            continue  # the same as default_without_doors (the other rules that use door lines keep their own lines)
        if rule in DEFAULT_OFF:
            out[f"default_with_{rule}"] = dataclasses.replace(base, **DEFAULT_OFF[rule])
        else:
            out[f"default_without_{rule}"] = dataclasses.replace(base, **off)
    if extra_rules:
        off = {k: v for rule, vals in EXTRA_RULES.items() if rule not in extra_rules for k, v in vals.items()}
        on = {k: v for rule in extra_rules for k, v in DEFAULT_OFF.get(rule, {}).items()}
        out["paper_plus_" + "+".join(extra_rules)] = dataclasses.replace(base, **{**off, **on})
    if only:
        out = {k: v for k, v in out.items() if k in only}
    return out


def training_tour(plan):
    """The tour :func:`plan_model` learns from (seed 1): TOUR's settings reach at most TOUR["max_rooms"] rooms."""
    return plan_tour(plan, step=0.5, seed=1, **TOUR)


def plan_model(plan, size=ANG_SIZE, tour=None):
    """The recogniser of one plan: its own training tour (seed 1, :func:`training_tour`), the same settings for every plan."""
    t = tour if tour is not None else training_tour(plan)
    r = SceneRenderer(plan, size, seed=1)
    return PlaceModel.train((r.render(p, q, i) for i, (p, q) in enumerate(zip(t.poses, t.rooms))),
                            [plan.categories[int(q)] for q in t.rooms], n_words=N_WORDS, method=VocabularyMethod.NEURAL_GAS,
                            C=100, extractor=SiftExtractor())


def recognised_tour(plan, model, seed: int, size=ANG_SIZE):
    """The seed's test tour of ``plan`` (its own wander points, sway and lighting), every frame recognised."""
    tour = plan_tour(plan, step=0.2, seed=seed, **TOUR)
    render = SceneRenderer(plan, size, seed=2 + 10 * seed)
    return tour, [model.recognise(render.render(p, r, i)) for i, (p, r) in enumerate(zip(tour.poses, tour.rooms))]


def build(model, tour, recs, params):
    b = PlaceGraphBuilder(model.classes, params)
    b.add_many(tour.poses, np.stack([r.histogram for r in recs]), np.stack([r.margins for r in recs]))
    b.flush()
    return b, b.ang()


def rooms_near(plan, x: float, y: float, reach: float = DOORWAY) -> set[int]:
    """The rooms at (x, y) and at eight points ``reach`` metres around it."""
    pts = [(x, y)] + [(x + reach * np.cos(a), y + reach * np.sin(a)) for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)]
    return {plan.room_at(px, py) for px, py in pts}


def ang_checks(plan, b, ang, tour, trained_rooms=None) -> dict:
    """The ANG against the floor plan's ground truth (used only here, never in building).

    The result's ``failing`` lists the CHECKS that fail; ``failing_rooms``, for each failing
    check, the rooms of each thing that fails it (a pair of rooms with an edge or a door crossed,
    the rooms a spanning place holds, a room, the room of a wrongly labelled place).  With
    ``trained_rooms`` (the rooms the recogniser's training tour entered), ``failing_in_trained_rooms``
    lists the checks that fail on something whose rooms the recogniser was all trained in: the
    failures that rooms it never saw (whose frames it can only guess) do not explain.
    """
    adjacent = room_adjacency(plan)
    visited = sorted(set(int(r) for r in tour.rooms))
    room_of, purity, held = {}, {}, {}
    for p in ang.places:
        rooms = [plan.room_at(b.vertices[v].x, b.vertices[v].y) for v in p.vertices]
        vals, counts = np.unique(rooms, return_counts=True)
        room_of[p.name] = int(vals[np.argmax(counts)])
        held[p.name] = tuple(int(r) for r in vals)  # every room the place's vertices lie in, ascending
        # A vertex made in a doorway may fall just past the door line: it counts for its place's
        # main room when that room is within DOORWAY metres of it.
        purity[p.name] = float(np.mean([room_of[p.name] in rooms_near(plan, b.vertices[v].x, b.vertices[v].y) for v in p.vertices]))
    spans = [n for n, q in purity.items() if q < 0.8]
    bad = {frozenset((room_of[a], room_of[c])) for (a, c) in ang.transitions if room_of[a] != room_of[c] and frozenset((room_of[a], room_of[c])) not in adjacent}
    crossed = {frozenset((int(a), int(c))) for a, c in zip(tour.rooms[:-1], tour.rooms[1:]) if a != c}
    linked = {frozenset((room_of[a], room_of[c])) for (a, c) in ang.transitions}
    per_room = {r: [n for n, v in room_of.items() if v == r] for r in visited}
    wrong_label = [n for n in room_of if ang.place(n).label != plan.categories[room_of[n]]]
    same = [r for r in visited if sum(plan.categories[q] == plan.categories[r] for q in visited) > 1]
    own = {r: [n for n in per_room[r] if ang.place(n).label == plan.categories[r]] for r in same}
    split_bad = [r for r in same if not own[r] or any(n in spans for n in own[r])]
    what = dict(zip(CHECKS, ([tuple(sorted(e)) for e in bad], [tuple(sorted(e)) for e in crossed - linked], [held[n] for n in spans],
                             [(r,) for r in visited if not per_room[r]], [(r,) for r in visited if len(per_room[r]) > 1],
                             [(room_of[n],) for n in wrong_label], [(r,) for r in split_bad])))
    failing = [k for k in CHECKS if what[k]]
    out = {"places": len(ang.places), "rooms_visited": len(visited), "rooms_found": sum(1 for r in visited if per_room[r]),
           "failing": failing, "failing_rooms": {k: sorted(set(what[k])) for k in failing}}
    if trained_rooms is not None:
        trained = {int(r) for r in trained_rooms}
        out["failing_in_trained_rooms"] = [k for k in failing if any(set(t) <= trained for t in what[k])]
    return out


def _no_worse(mine: dict, paper: dict, names) -> bool:
    """No run of ``names`` with more failing checks than paper-only, and no check failing more often in sum."""
    keys = [k for k in mine if k.split("/")[0] in names]
    return all(len(mine[k]) <= len(paper[k]) for k in keys) and \
        all(sum(c in mine[k] for k in keys) <= sum(c in paper[k] for k in keys) for c in CHECKS)


def ang_suite(plan_set, seeds, configs, out, door_lines=None, groups=None):
    """Section 3: failing checks per configuration, plan and seed; returns the Freiburg52 seed-0 default graph for 4-5.

    ``door_lines``: plan name -> its door segments (default: :func:`plan_doors`); ``groups``: the
    summary's groups, name -> plan names (default: development and held out).
    """
    per = {c: {} for c in configs}
    trained = {c: {} for c in configs}  # the failing checks not explained by rooms the recogniser never saw
    unseen_runs = 0
    kept = None
    for name, plan in plan_set.items():
        t0 = time.perf_counter()
        teach = training_tour(plan)
        taught = {int(r) for r in teach.rooms}
        model = plan_model(plan, tour=teach)
        doors = door_lines[name] if door_lines is not None else plan_doors(name)
        for seed in seeds:
            tour, recs = recognised_tour(plan, model, seed)
            acc = 100 * float(np.mean([r.label == plan.categories[int(q)] for r, q in zip(recs, tour.rooms)]))
            row = []
            unseen_runs += bool(set(tour.rooms.tolist()) - taught)
            for c, params in configs.items():
                b, ang = build(model, tour, recs, params if c in WITHOUT_DOORS else dataclasses.replace(params, door_lines=doors))
                res = ang_checks(plan, b, ang, tour, taught)
                per[c][f"{name}/{seed}"] = res["failing"]
                trained[c][f"{name}/{seed}"] = res["failing_in_trained_rooms"]
                row.append(f"{c.replace('default_without_', '-')}={len(res['failing'])}")
                if c == "default" and name == "Freiburg52_scan" and seed == 0:
                    kept = (plan, model, tour, recs, b, ang)
            out[f"frame_accuracy/{name}/{seed}"] = round(acc, 2)
            print(f"{name} seed {seed}: {len(tour)} frames, {len(set(tour.rooms.tolist()))} rooms, frame accuracy {acc:.1f} %; failing checks " + " ".join(row))
        print(f"  ({time.perf_counter() - t0:.0f} s)")
    summary = {}
    groups = groups or {"development": DEVELOPMENT_PLANS, "held_out": tuple(n for n in plan_set if n not in DEVELOPMENT_PLANS)}
    for c in configs:
        for group, names in groups.items():
            runs = [v for k, v in per[c].items() if k.split("/")[0] in names]
            in_trained = [v for k, v in trained[c].items() if k.split("/")[0] in names]
            summary[f"{c}/{group}"] = {"runs": len(runs), "failing": sum(len(v) for v in runs),
                                       "per_check": {k: sum(k in v for v in runs) for k in CHECKS},
                                       "per_check_in_trained_rooms": {k: sum(k in v for v in in_trained) for k in CHECKS}}
    out["ang_checks"] = summary
    out["ang_checks_per_run"] = {c: {k: len(v) for k, v in per[c].items()} for c in configs}
    worse = [(c, k) for k in per["default"] for c in ("paper_only",) if len(per["default"][k]) > len(per[c][k])]
    out["default_worse_than_paper_runs"] = [k for _, k in worse]
    checks_worse = _checks_worse(per)
    out["default_worse_than_paper_checks"] = checks_worse
    out["default_worse_than_paper_checks_in_trained_rooms"] = _checks_worse(trained)
    out["runs_entering_untrained_rooms"] = unseen_runs
    out["at_least_as_good_as_paper"] = {group: [c for c in configs if c != "paper_only" and _no_worse(per[c], per["paper_only"], names)]
                                        for group, names in ((next(iter(groups)), next(iter(groups.values()))), ("all", tuple(plan_set)))}
    runs = len(per["default"])
    for c in configs:
        print(f"ANG checks {c:40s} " + ", ".join(f"{g.replace('_', ' ')} {summary[f'{c}/{g}']['failing']:3d} failing of "
                                                   f"{summary[f'{c}/{g}']['runs'] * len(CHECKS)}" for g in groups))
    print("per check (default vs paper-only): " + ", ".join(f"{k} {sum(k in v for v in per['default'].values())} vs "
                                                            f"{sum(k in v for v in per['paper_only'].values())}" for k in CHECKS))
    print(f"default worse than paper-only on {len(worse)} of {runs} runs ({', '.join(out['default_worse_than_paper_runs']) or 'none'}); "
          f"checks where the default fails more often: {checks_worse or 'none'}")
    print(f"at least as good as paper-only on every run and check: {out['at_least_as_good_as_paper']}")
    print(f"{unseen_runs} of {runs} test tours enter rooms the recogniser's training tour never entered; failing checks on things "
          "whose rooms it was all trained in (default vs paper-only): " + ", ".join(
              f"{k} {sum(k in v for v in trained['default'].values())} vs {sum(k in v for v in trained['paper_only'].values())}" for k in CHECKS)
          + f"; checks the default fails more often there: {out['default_worse_than_paper_checks_in_trained_rooms'] or 'none'}")
    return kept


def _checks_worse(per: dict) -> list[str]:
    """The CHECKS the default fails on more runs than paper-only (``per``: configuration -> run -> failing checks)."""
    return [k for k in CHECKS if sum(k in v for v in per["default"].values()) > sum(k in v for v in per["paper_only"].values())]


def generated_suite(args, extra) -> None:
    """``--generated N``: section 3 on N buildings of sim/buildings.py (development data, never in the docs)."""
    t_all = time.perf_counter()
    buildings = {f"building{s}": generate_building(s) for s in range(args.first_seed, args.first_seed + args.generated)}
    plan_set = {n: b.plan for n, b in buildings.items()}
    seeds = _seeds(args.seeds, SEEDS)
    configs = _configs(args.configs, extra)
    out: dict = {"synthetic": True, "generated_buildings": list(plan_set), "seeds": list(seeds)}
    print(f"{len(plan_set)} generated buildings (SYNTHETIC frames): {', '.join(f'{n} ({len(p.room_ids)} rooms)' for n, p in plan_set.items())}")
    ang_suite(plan_set, seeds, configs, out, door_lines={n: b.doors for n, b in buildings.items()}, groups={"generated": tuple(plan_set)})
    out["bench_seconds"] = round(time.perf_counter() - t_all, 1)
    print(json.dumps(out))


def _seeds(text: str, default) -> tuple[int, ...]:
    try:
        return tuple(int(k) for k in text.split(",") if k.strip()) or tuple(default)
    except ValueError:
        raise SystemExit(f"--seeds must be whole numbers, comma separated, got {text!r}") from None


def _configs(text: str, extra) -> dict:
    only = [c for c in text.split(",") if c]
    configs = configurations(extra, only)
    if only and not {"paper_only", "default"} <= set(configs):
        raise SystemExit(f"--configs must name paper_only and default; known: {', '.join(configurations(extra))}")
    return configs


# ------------------------------------------------------------------------ 4-5. speed, localisation


def speed(kept, out):
    plan, model, tour, recs, b, ang = kept
    big = SceneRenderer(plan, (640, 480), seed=4)
    frames = [big.render(tour.poses[i], tour.rooms[i], i) for i in range(0, 400, 10)]
    fast = PlaceModel(model.vocabulary, model.classifier, SiftExtractor(), model.method)
    full_model = PlaceModel(model.vocabulary, model.classifier, SiftExtractor(max_side=0), model.method)
    t0 = time.perf_counter()
    for f in frames:
        fast.recognise(f)
    fps = len(frames) / (time.perf_counter() - t0)
    t0 = time.perf_counter()
    for f in frames[:15]:
        full_model.recognise(f)
    fps_full = 15 / (time.perf_counter() - t0)
    out.update(recognition_fps_640x480=round(fps, 1), recognition_fps_640x480_full_res_sift=round(fps_full, 1))
    print(f"place recognition on 640x480: {fps:.1f} frames/s; baseline SIFT at full resolution {fps_full:.1f} frames/s")
    Hs, Ms = np.stack([r.histogram for r in recs]), np.stack([r.margins for r in recs])
    long = plan_tour(plan, step=0.04, seed=0)  # the whole building: 10,000 frames and more
    nearest = np.clip(np.round(np.arange(len(long)) * 0.04 / 0.2).astype(int), 0, len(Hs) - 1)
    rng = np.random.default_rng(0)
    n_long = min(len(long), 10_000)
    H_long = np.abs(Hs[nearest] + rng.normal(0, 0.003, (len(long), Hs.shape[1])))[:n_long]
    t0 = time.perf_counter()
    bl = PlaceGraphBuilder(model.classes, PlaceGraphParams())
    bl.add_many(long.poses[:n_long], H_long, Ms[nearest][:n_long])
    bl.flush()
    bl.ang()
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    tm = TopologicalMap(1.0)
    for x, y, _ in long.poses[:n_long]:
        tm.update(x, y, "x")
    t_tm = time.perf_counter() - t0
    out.update(ang_frames=n_long, ang_build_seconds=round(t_build, 3), tm_only_seconds=round(t_tm, 3))
    print(f"ANG build for {n_long} frames: {t_build:.2f} s; baseline TM alone {t_tm:.3f} s")
    names = [p.name for p in ang.places]
    pairs = [(a, c) for a in names for c in names if a != c]
    t0 = time.perf_counter()
    found = 0
    for a, c in pairs:
        try:
            ang.route(a, c)
            found += 1
        except Exception:
            pass
    t_route = (time.perf_counter() - t0) / len(pairs)
    t0 = time.perf_counter()
    for a, c in pairs:
        try:
            nx.dijkstra_path(ang.nav, a, c, weight="weight")
        except nx.NetworkXNoPath:
            pass
    t_dij = (time.perf_counter() - t0) / len(pairs)
    out.update(route_ms=round(1000 * t_route, 3), route_dijkstra_only_ms=round(1000 * t_dij, 3), routes_found=found, route_pairs=len(pairs))
    print(f"route query on the ANG: {1000 * t_route:.2f} ms (goal <= 5 ms) over {len(pairs)} pairs ({found} connected); baseline place-level Dijkstra alone {1000 * t_dij:.3f} ms")


def localisation(kept, out):
    """Summed vs mean L2 over the same-label places, on new frames of the seed-0 tour."""
    plan, model, tour, _, b, ang = kept
    room_of = {p.name: int(np.bincount([plan.room_at(b.vertices[v].x, b.vertices[v].y) for v in p.vertices]).argmax()) for p in ang.places}
    probe = SceneRenderer(plan, ANG_SIZE, seed=9)
    hits = {"sum": 0, "mean": 0}
    n = smallest = ambiguous = 0
    for i in range(0, len(tour), 8):
        rec = model.recognise(probe.render(tour.poses[i], tour.rooms[i], 10_000 + i))
        n += 1
        cands = [p for p in ang.places if p.label == rec.label]
        for agg in hits:
            try:
                pick = ang.localise(rec.histogram, rec.margins, model.classes, agg)
            except Exception:
                continue
            hits[agg] += room_of[pick.name] == int(tour.rooms[i])
            if agg == "sum" and len(cands) > 1:
                ambiguous += 1
                smallest += pick.name == min(cands, key=lambda p: len(p.vertices)).name
    out.update(localisation_accuracy_sum=round(100 * hits["sum"] / n, 2), localisation_accuracy_mean=round(100 * hits["mean"] / n, 2),
               localisation_frames=n, localisation_frames_several_candidates=ambiguous,
               localisation_sum_picks_smallest=round(100 * smallest / max(ambiguous, 1), 2))
    print(f"localisation (right room) over {n} new frames: summed L2 (paper) {out['localisation_accuracy_sum']:.1f} %, "
          f"mean L2 {out['localisation_accuracy_mean']:.1f} %; with several same-label places ({ambiguous} frames) the summed "
          f"rule picks the place with the fewest vertices {out['localisation_sum_picks_smallest']:.0f} % of the time")


# ------------------------------------------------------------------------ docs


def markdown(out: dict) -> str:
    """The generated section of docs/places.md, from the benchmark's JSON alone."""
    a = out["ang_checks"]
    rows = [
        "| figure | value | baseline / paper |",
        "| --- | --- | --- |",
        f"| place classification, leak-free 10-fold CV (Freiburg52_scan, {out['cv_frames']} frames, {out['cv_segments']} segments) "
        f"| {out['cv_accuracy']:.2f} % +- {out['cv_std']:.2f} | paper 001 on COLD 96.62 % +- 3.02; old protocol (shuffled frames, vocabulary on all, C = 100) {out['cv_accuracy_shuffled_baseline']:.2f} % |",
        f"| cross-building (train Freiburg52_scan, test office_a, {out['cross_building_frames']} frames) | {out['cross_building_accuracy']:.2f} % "
        f"| a new tour of the same building {out['new_tour_same_building_accuracy']:.2f} % |",
        f"| recognition, 640x480 | {out['recognition_fps_640x480']} frames/s | SIFT at full resolution {out['recognition_fps_640x480_full_res_sift']} |",
        f"| ANG build, {out['ang_frames']} frames | {out['ang_build_seconds']} s | TM alone {out['tm_only_seconds']} s |",
        f"| route query on the ANG | {out['route_ms']} ms | place-level Dijkstra alone {out['route_dijkstra_only_ms']} ms |",
        f"| localisation, right room | summed L2 (paper) {out['localisation_accuracy_sum']:.1f} % | mean L2 {out['localisation_accuracy_mean']:.1f} % |",
    ]
    runs = a["default/development"]["runs"] + a["default/held_out"]["runs"]
    dev = out["development_plans"]
    checks = ["", "Failing ANG checks, summed over plans and seeds (development plans: "
              f"{', '.join(dev)}; held out: the other {out['plans'] - len(dev)}, {', '.join(out['held_out_plans'])}):", "",
              "| configuration | development | held out | " + " | ".join(c.replace("_", " ") for c in CHECKS) + " |",
              "| --- | --- | --- |" + " --- |" * len(CHECKS)]
    for key in sorted({k.rsplit("/", 1)[0] for k in a}, key=lambda c: (c != "paper_only", c != "default", c)):
        d, h = a[f"{key}/development"], a[f"{key}/held_out"]
        per = [d["per_check"][c] + h["per_check"][c] for c in CHECKS]
        checks.append(f"| {key} | {d['failing']} of {d['runs'] * len(CHECKS)} | {h['failing']} of {h['runs'] * len(CHECKS)} | " + " | ".join(map(str, per)) + " |")
    worse = out["default_worse_than_paper_checks"]
    checks += ["", f"Runs: {out['plans']} plans x seeds {out['seeds']}. The default fails more runs than paper-only on "
               f"{len(out['default_worse_than_paper_runs'])} of {runs} runs"
               + (f" ({', '.join(out['default_worse_than_paper_runs'])})" if out["default_worse_than_paper_runs"] else "")
               + f"; checks the default fails more often than paper-only: {', '.join(worse) if worse else 'none'}. "
               "At least as good as paper-only on every run and every check (summed): on the development plans "
               f"{', '.join(out['at_least_as_good_as_paper']['development']) or 'none'}; on all plans "
               f"{', '.join(out['at_least_as_good_as_paper']['all']) or 'none'}. "
               f"The C, gamma chosen per fold: {out['cv_chosen_C_gamma']}. With several same-label places the summed-L2 rule "
               f"picked the place with the fewest vertices {out['localisation_sum_picks_smallest']:.0f} % of the time "
               f"({out['localisation_frames_several_candidates']} of {out['localisation_frames']} frames)."]
    worse_seen = out["default_worse_than_paper_checks_in_trained_rooms"]
    checks += ["", f"Rooms the recogniser was never trained in: {out['runs_entering_untrained_rooms']} of {runs} test tours enter a room "
               f"that the plan's training tour (seed 1, at most {TOUR['max_rooms']} rooms) never entered; there the recogniser can only "
               "guess from other rooms' looks, and a category none of the trained rooms has it cannot name at all. The same "
               "checks, counting only what fails on rooms the training tour all entered (a failing edge or door crossed: both "
               "its rooms; a spanning place: every room it holds; the other checks: the room):", "",
               "| configuration | development | held out | " + " | ".join(c.replace("_", " ") for c in CHECKS) + " |",
               "| --- | --- | --- |" + " --- |" * len(CHECKS)]
    for key in ("paper_only", "default"):
        d, h = (a[f"{key}/{g}"]["per_check_in_trained_rooms"] for g in ("development", "held_out"))
        checks.append(f"| {key} | {sum(d.values())} | {sum(h.values())} | " + " | ".join(str(d[c] + h[c]) for c in CHECKS) + " |")
    checks += ["", f"Checks the default fails more often than paper-only, so counted: {', '.join(worse_seen) if worse_seen else 'none'}."]
    return "\n".join(rows + checks) + "\n"


def write_docs(out: dict) -> None:
    """Write the JSON, and docs/places.md's generated section from the JSON as written."""
    FIGURES.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    out = json.loads(FIGURES.read_text())
    text = DOCS.read_text()
    begin, end = "<!-- bench:places:begin (generated by bench/places.py --write-docs; do not edit) -->", "<!-- bench:places:end -->"
    if begin not in text or end not in text:
        raise SystemExit(f"{DOCS}: the markers {begin!r} and {end!r} are missing")
    head, rest = text.split(begin, 1)
    DOCS.write_text(head + begin + "\n" + markdown(out) + end + rest.split(end, 1)[1])
    print(f"wrote {FIGURES} and the generated section of {DOCS}")


def _timing_free(out: dict) -> dict:
    """The figures that must repeat exactly (timings left out)."""
    timed = re.compile(r"(fps|seconds|_ms$)")
    return {k: v for k, v in out.items() if not timed.search(k)}


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--write-docs", action="store_true", help="write docs/places_figures.json and docs/places.md's generated section")
    ap.add_argument("--docs-only", action="store_true", help="only rewrite docs/places.md's section from docs/places_figures.json")
    ap.add_argument("--quick", action="store_true", help="two plans, one seed, no classification CV (a smoke test)")
    ap.add_argument("--rules", default="", help="also report paper + these extra rules (comma separated; " + ", ".join(EXTRA_RULES) + ")")
    ap.add_argument("--only-ang", action="store_true", help="only the ANG checks (no classification, speed or localisation; for development)")
    ap.add_argument("--plans", default="", help="'development' (DEVELOPMENT_PLANS), or plan names, comma separated (default: every plan)")
    ap.add_argument("--configs", default="", help="only these configurations, comma separated (e.g. paper_only,default)")
    ap.add_argument("--generated", type=int, default=0, metavar="N",
                    help="development only: the ANG checks on N generated buildings (sim/buildings.py, seeds "
                         f"{GENERATED_FIRST_SEED}..{GENERATED_FIRST_SEED}+N-1) instead of the shared plans")
    ap.add_argument("--first-seed", type=int, default=GENERATED_FIRST_SEED, metavar="S",
                    help=f"with --generated: the buildings of seeds S..S+N-1 (default {GENERATED_FIRST_SEED}; 200..247 were held out "
                         "from the rules of issue 16's fifth round)")
    ap.add_argument("--seeds", default="", help="test-tour seeds of the ANG checks, comma separated (default: SEEDS = 0,1,2; for development on seeds the docs do not report)")
    args = ap.parse_args(argv)
    if args.write_docs and (args.only_ang or args.plans or args.configs or args.quick or args.seeds or args.generated):
        raise SystemExit("--write-docs needs the whole benchmark: leave out --only-ang, --plans, --configs, --seeds, --generated and --quick")
    if args.generated and (args.plans or args.quick):
        raise SystemExit("--generated replaces the shared plans: leave out --plans and --quick")
    if args.generated < 0:
        raise SystemExit(f"--generated must be a number of buildings >= 0, got {args.generated}")
    if args.first_seed != GENERATED_FIRST_SEED and not args.generated:
        raise SystemExit("--first-seed goes with --generated N")
    if args.first_seed < 0:
        raise SystemExit(f"--first-seed must be >= 0, got {args.first_seed}")
    extra = [r for r in args.rules.split(",") if r]
    unknown = [r for r in extra if r not in EXTRA_RULES]
    if unknown:
        raise SystemExit(f"unknown rules {unknown}; known: {', '.join(EXTRA_RULES)}")
    if args.docs_only:
        write_docs(json.loads(FIGURES.read_text()))
        return
    if args.generated:
        generated_suite(args, extra)
        return
    t_all = time.perf_counter()
    names = list(FIRST_DEVELOPMENT_PLANS) if args.quick else None
    if args.plans:
        names = list(DEVELOPMENT_PLANS) if args.plans == "development" else [n for n in args.plans.split(",") if n]
        missing = [n for n in names if n not in _all_plan_names()]
        if missing:
            raise SystemExit(f"unknown plans {missing}; known: {', '.join(_all_plan_names())}")
    plan_set = plans(names)
    seeds = _seeds(args.seeds, SEEDS[:1] if args.quick else SEEDS)
    out: dict = {"synthetic": True, "plans": len(plan_set), "seeds": list(seeds), "development_plans": list(DEVELOPMENT_PLANS),
                 "held_out_plans": [n for n in plan_set if n not in DEVELOPMENT_PLANS], "machine": machine(), "cv_frame_size": "x".join(map(str, CV_SIZE)),
                 "ang_frame_size": "x".join(map(str, ANG_SIZE))}
    print(f"{len(plan_set)} floor plans (SYNTHETIC frames): {', '.join(f'{n} ({len(p.room_ids)} rooms)' for n, p in plan_set.items())}")
    configs = _configs(args.configs, extra)
    if not args.quick and not args.only_ang:
        classification(plan_set["Freiburg52_scan"], plan_set["office_a"], out)
    kept = ang_suite(plan_set, seeds, configs, out)
    if not args.only_ang and kept is not None:
        speed(kept, out)
        localisation(kept, out)
    out["bench_seconds"] = round(time.perf_counter() - t_all, 1)
    print(json.dumps(out))
    if args.write_docs and not args.quick:
        write_docs(out)


if __name__ == "__main__":
    main()
