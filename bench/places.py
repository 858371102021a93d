"""Benchmark of the place pipeline of paper 001 on SYNTHETIC frames (sim/placesynth.py).

Uses the real floor plan Freiburg52_scan (../shared/data/rooms, 10 true rooms)
with synthetic, category-textured frames.  Prints:

1. 10-fold cross-validated place classification accuracy, Neural Gas vs
   k-means vocabulary (paper 001: 96.62 % on COLD; ours is synthetic);
   plus accuracy on a second tour under new lighting (same building);
2. place recognition frames/s on 640x480 frames (SIFT on the frame scaled to
   320 px, the default) against the baseline of SIFT on the full frame;
3. ANG build time for a 10,000-frame trajectory (precomputed histograms and
   margins), against the baseline of the TM alone;
4. ANG checks against the plans' ground truth (used only to score), on
   Freiburg52_scan (10 rooms) and office_a (27 rooms; a 20-leg tour), each
   over three test tours (SEEDS: own wander points, camera sway and
   lighting; one recogniser per plan, trained on the seed-0 training tour):
   edges only between physically adjacent rooms, doors crossed that have an
   edge, no place spanning two rooms (under 80 % of its vertices in, or
   within DOORWAY of, its main room), rooms found, no room split into
   several places, no place with a wrong label, same-label rooms each their
   own place.  Each run's failing checks are counted, against the baseline
   of the MST cut alone (no temporal links, bursts or absorption) on the same
   LSTM and TAM;
5. route query time, against the baseline of the place-level Dijkstra alone;
6. localisation accuracy (summed L2 as in the paper vs mean L2).

Ends with one JSON line of all figures.  Run: .venv/bin/python bench/places.py
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

import networkx as nx
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mapping.placegraph import AugmentedNavigationGraph, PlaceGraphBuilder, PlaceGraphParams, TopologicalMap  # noqa: E402
from perception.places import PlaceClassifier, PlaceModel, SiftExtractor, VocabularyMethod  # noqa: E402
from sim.placesynth import SceneRenderer, floor_plan_from_images, plan_tour, room_adjacency  # noqa: E402

ROOMS = ROOT.parent / "shared" / "data" / "rooms"
SIZE = (320, 240)  # frames for training / CV / the graph (speed on a busy 2-core machine)
SEEDS = (0, 1, 2)  # test tours (wander points, camera sway, lighting) for the ANG checks
N_CHECKS = 7  # ANG checks per map and seed
DOORWAY = 0.4  # metres: a vertex this near a room counts as at that room's door


def main() -> None:
    out: dict = {"synthetic": True, "map": "Freiburg52_scan", "frame_size_cv": f"{SIZE[0]}x{SIZE[1]}"}
    plan = floor_plan_from_images(ROOMS / "Freiburg52_scan.png", ROOMS / "Freiburg52_scan_gt_segmentation.png", seed=1)
    print(f"map Freiburg52_scan: {len(plan.room_ids)} rooms, categories {sorted(set(plan.categories.values()))} (SYNTHETIC frames)")

    # 1. cross-validated classification --------------------------------------------------
    train = plan_tour(plan, step=0.5, seed=1)
    render = SceneRenderer(plan, SIZE, seed=1)
    ext = SiftExtractor()
    t0 = time.perf_counter()
    desc = [ext(render.render(p, r, i)) for i, (p, r) in enumerate(zip(train.poses, train.rooms))]
    labels = np.array([plan.categories[int(r)] for r in train.rooms])
    print(f"{len(desc)} training frames, SIFT {1000 * (time.perf_counter() - t0) / len(desc):.1f} ms/frame")
    from sklearn.model_selection import StratifiedKFold

    models = {}
    for method in (VocabularyMethod.KMEANS, VocabularyMethod.NEURAL_GAS):
        t0 = time.perf_counter()
        voc = PlaceModel.learn_vocabulary(desc, 100, method, max_samples=15000)
        tv = time.perf_counter() - t0
        H = np.stack([voc.histogram(d) for d in desc])
        accs = []
        for tr, te in StratifiedKFold(10, shuffle=True, random_state=0).split(H, labels):
            clf = PlaceClassifier(C=100).fit(H[tr], labels[tr])
            accs.append(np.mean(np.array(clf.predict(H[te])) == labels[te]))
        key = method.value.replace("-", "_")
        out[f"cv_accuracy_{key}"] = round(100 * float(np.mean(accs)), 2)
        out[f"cv_std_{key}"] = round(100 * float(np.std(accs)), 2)
        out[f"vocabulary_seconds_{key}"] = round(tv, 2)
        print(f"10-fold CV accuracy, {method.value:10s} vocabulary: {100 * np.mean(accs):.2f} % +- {100 * np.std(accs):.2f} (vocabulary {tv:.1f} s)")
        models[method] = PlaceModel(voc, PlaceClassifier(C=100).fit(H, labels), ext, method)
    print(f"  ratio neural-gas / k-means accuracy: {out['cv_accuracy_neural_gas'] / out['cv_accuracy_kmeans']:.3f}  (paper 001 on COLD: 96.62 %)")
    model = models[VocabularyMethod.NEURAL_GAS]

    # 2. recognition speed on 640x480 ----------------------------------------------------
    big = SceneRenderer(plan, (640, 480), seed=4)
    frames = [big.render(train.poses[i], train.rooms[i], i) for i in range(0, 40)]
    t0 = time.perf_counter()
    for f in frames:
        model.recognise(f)
    fps = len(frames) / (time.perf_counter() - t0)
    full = PlaceModel(model.vocabulary, model.classifier, SiftExtractor(max_side=0), model.method)
    t0 = time.perf_counter()
    for f in frames[:15]:
        full.recognise(f)
    fps_full = 15 / (time.perf_counter() - t0)
    out.update(recognition_fps_640x480=round(fps, 1), recognition_fps_640x480_full_res_sift=round(fps_full, 1))
    print(f"place recognition on 640x480: {fps:.1f} frames/s (goal >= 10); baseline SIFT at full resolution {fps_full:.1f} frames/s; ratio {fps / fps_full:.2f}")

    # 3. ANG build speed ------------------------------------------------------------------
    step = 0.2
    tour, recs = recognised_tour(plan, model, 0)
    truth = np.array([plan.categories[int(r)] for r in tour.rooms])
    out["new_tour_frame_accuracy"] = round(100 * float(np.mean([r.label == t for r, t in zip(recs, truth)])), 2)
    print(f"frame accuracy on a new tour of the same building (new lighting): {out['new_tour_frame_accuracy']:.2f} %")
    Hs = np.stack([r.histogram for r in recs])
    Ms = np.stack([r.margins for r in recs])
    # A 10,000-frame trajectory, the same route at 0.04 m, each frame with the precomputed
    # observation of the nearest recognised frame along it plus a little histogram noise.
    long = plan_tour(plan, step=0.04, seed=0)
    s_long = np.arange(len(long)) * 0.04
    nearest = np.clip(np.round(s_long / step).astype(int), 0, len(Hs) - 1)
    rng = np.random.default_rng(0)
    H_long = np.abs(Hs[nearest] + rng.normal(0, 0.003, (len(long), Hs.shape[1])))
    M_long = Ms[nearest]
    n_long = min(len(long), 10_000)
    t0 = time.perf_counter()
    b_long = PlaceGraphBuilder(model.classes, PlaceGraphParams())
    b_long.add_many(long.poses[:n_long], H_long[:n_long], M_long[:n_long])
    b_long.flush()
    b_long.ang()
    t_build = time.perf_counter() - t0
    t0 = time.perf_counter()
    tm = TopologicalMap(1.0)
    for x, y, _ in long.poses[:n_long]:
        tm.update(x, y, "x")
    t_tm = time.perf_counter() - t0
    out.update(ang_frames=n_long, ang_build_seconds=round(t_build, 3), tm_only_seconds=round(t_tm, 3))
    print(f"ANG build for {n_long} frames: {t_build:.2f} s (goal <= 5 s); baseline TM alone {t_tm:.3f} s; ratio {t_build / max(t_tm, 1e-9):.1f}")

    # 4. ANG checks over seeds, on two floor plans ------------------------------------------
    plan2 = floor_plan_from_images(ROOMS / "office_a.png", ROOMS / "office_a_gt_segmentation.png", seed=1)
    train2 = plan_tour(plan2, step=0.6, seed=1, wander=0)
    r2 = SceneRenderer(plan2, SIZE, seed=1)
    model2 = PlaceModel.train((r2.render(p, r, i) for i, (p, r) in enumerate(zip(train2.poses, train2.rooms))),
                              [plan2.categories[int(r)] for r in train2.rooms], n_words=100, method=VocabularyMethod.NEURAL_GAS, C=100, extractor=SiftExtractor())
    print(f"map office_a: {len(plan2.room_ids)} rooms, {len(train2)} training frames")
    baseline = PlaceGraphParams(temporal=False, burst_travel=0, absorb_reach=0)  # the MST cut alone
    failing = {"Freiburg52_scan": [], "office_a": []}
    failing_base = {"Freiburg52_scan": [], "office_a": []}
    kept = None
    for seed in SEEDS:
        for name, pl, mdl, kw in (("Freiburg52_scan", plan, model, {}), ("office_a", plan2, model2, {"wander": 0, "max_rooms": 20})):
            if name == "Freiburg52_scan" and seed == 0:
                t, rc = tour, recs
            else:
                t, rc = recognised_tour(pl, mdl, seed, **kw)
            acc = 100 * float(np.mean([r.label == pl.categories[int(q)] for r, q in zip(rc, t.rooms)]))
            H, M = np.stack([r.histogram for r in rc]), np.stack([r.margins for r in rc])
            b = PlaceGraphBuilder(mdl.classes, PlaceGraphParams())
            b.add_many(t.poses, H, M)
            b.flush()
            ang = b.ang()
            print(f"{name} seed {seed}: {len(t)}-frame tour through {len(set(t.rooms.tolist()))} rooms, frame accuracy {acc:.2f} %, "
                  f"{len(b.topological_map)} TM vertices, {len(b.vertices)} LSTM vertices, {len(ang.places)} places")
            res = ang_checks(pl, b, ang, t, name)
            base = AugmentedNavigationGraph.build(b.vertices, b.histograms, b.tam, baseline, b.associations, b.odometer, b.frame_labels)
            res_base = ang_checks(pl, b, base, t, name, quiet=True)
            failing[name].append(len(res["failing"]))
            failing_base[name].append(len(res_base["failing"]))
            print(f"  failing checks: {len(res['failing'])} {res['failing'] or ''}; baseline MST cut alone: {len(res_base['failing'])} {res_base['failing'] or ''}")
            prefix = f"{name}_seed{seed}"
            out[f"{prefix}_frame_accuracy"] = round(acc, 2)
            out.update({f"{prefix}_{k}": v for k, v in res.items() if k != "failing"})
            out[f"{prefix}_failing_checks"] = len(res["failing"])
            out[f"{prefix}_failing_checks_mst_only"] = len(res_base["failing"])
            if name == "Freiburg52_scan" and seed == 0:
                kept = b, ang
                for p in ang.places:
                    print(f"  {p.name:14s} {len(p.vertices):3d} vertices")
    for name in failing:
        out[f"{name}_failing_checks_total"] = sum(failing[name])
        out[f"{name}_failing_checks_total_mst_only"] = sum(failing_base[name])
        print(f"ANG checks {name} over seeds {list(SEEDS)}: failing checks {failing[name]} (total {sum(failing[name])} of {len(SEEDS) * N_CHECKS}); "
              f"baseline MST cut alone {failing_base[name]} (total {sum(failing_base[name])})")
    b, ang = kept
    out.update(graph_tour_frames=len(tour), lstm_vertices=len(b.vertices), places=len(ang.places))

    # 5. route queries ---------------------------------------------------------------------
    names = [p.name for p in ang.places]
    pairs = [(a, c) for a in names for c in names if a != c]
    ok = []
    t0 = time.perf_counter()
    for a, c in pairs:
        try:
            ok.append(ang.route(a, c))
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
    out.update(route_ms=round(1000 * t_route, 3), route_dijkstra_only_ms=round(1000 * t_dij, 3), routes_found=len(ok), route_pairs=len(pairs))
    print(f"route query: {1000 * t_route:.2f} ms (goal <= 5 ms) over {len(pairs)} pairs ({len(ok)} connected); baseline place-level Dijkstra alone {1000 * t_dij:.3f} ms; ratio {t_route / max(t_dij, 1e-12):.1f}")

    room_of = {p.name: int(np.bincount([plan.room_at(b.vertices[v].x, b.vertices[v].y) for v in p.vertices]).argmax()) for p in ang.places}

    # 6. localisation ------------------------------------------------------------------------
    probe = SceneRenderer(plan, SIZE, seed=9)
    idx = range(0, len(tour), 8)
    hits = {"sum": 0, "mean": 0}
    n = 0
    for i in idx:
        rec = model.recognise(probe.render(tour.poses[i], tour.rooms[i], 10_000 + i))
        n += 1
        for agg in hits:
            try:
                hits[agg] += room_of[ang.localise(rec.histogram, rec.margins, model.classes, agg).name] == int(tour.rooms[i])
            except Exception:
                pass
    out.update(localisation_accuracy_sum=round(100 * hits["sum"] / n, 2), localisation_accuracy_mean=round(100 * hits["mean"] / n, 2))
    print(f"localisation (right room) over {n} new frames: summed L2 (paper) {100 * hits['sum'] / n:.1f} %, baseline mean L2 {100 * hits['mean'] / n:.1f} %")
    print(json.dumps(out))


def recognised_tour(plan, model, seed: int, **kw):
    """The seed's test tour of ``plan`` (its own wander points, sway and lighting), every frame recognised."""
    tour = plan_tour(plan, step=0.2, seed=seed, **kw)
    render = SceneRenderer(plan, SIZE, seed=2 + 10 * seed)
    return tour, [model.recognise(render.render(p, r, i)) for i, (p, r) in enumerate(zip(tour.poses, tour.rooms))]


def rooms_near(plan, x: float, y: float, reach: float = DOORWAY) -> set[int]:
    """The rooms at (x, y) and at eight points ``reach`` metres around it."""
    pts = [(x, y)] + [(x + reach * np.cos(a), y + reach * np.sin(a)) for a in np.linspace(0, 2 * np.pi, 8, endpoint=False)]
    return {plan.room_at(px, py) for px, py in pts}


def ang_checks(plan, b, ang, tour, name: str, quiet: bool = False) -> dict:
    """The ANG against the floor plan's ground truth (used only here, never in building).

    The result's ``failing`` lists the checks that fail (at most N_CHECKS).
    """
    adjacent = room_adjacency(plan)
    visited = sorted(set(int(r) for r in tour.rooms))
    room_of, purity = {}, {}
    for p in ang.places:
        rooms = [plan.room_at(b.vertices[v].x, b.vertices[v].y) for v in p.vertices]
        vals, counts = np.unique(rooms, return_counts=True)
        room_of[p.name] = int(vals[np.argmax(counts)])
        # A vertex made in a doorway may fall just past the door line: it counts for its place's
        # main room when that room is within DOORWAY metres of it.
        purity[p.name] = float(np.mean([room_of[p.name] in rooms_near(plan, b.vertices[v].x, b.vertices[v].y) for v in p.vertices]))
    # A place "spans two rooms" when under 80 % of its vertices are in (or at the door of) its main room.
    spans = [n for n, q in purity.items() if q < 0.8]
    bad = sorted({tuple(sorted((a, c))) for (a, c) in ang.transitions if room_of[a] != room_of[c] and frozenset((room_of[a], room_of[c])) not in adjacent})
    crossed = {frozenset((int(a), int(c))) for a, c in zip(tour.rooms[:-1], tour.rooms[1:]) if a != c}
    linked = {frozenset((room_of[a], room_of[c])) for (a, c) in ang.transitions}
    per_room = {r: [n for n, v in room_of.items() if v == r] for r in visited}
    wrong_label = [n for n in room_of if ang.place(n).label != plan.categories[room_of[n]]]
    same = [r for r in visited if sum(plan.categories[q] == plan.categories[r] for q in visited) > 1]
    own = {r: [n for n in per_room[r] if ang.place(n).label == plan.categories[r]] for r in same}
    split_ok = all(len(own[r]) >= 1 for r in same) and not any(n in spans for r in same for n in own[r])
    res = {
        f"{name}_places": len(ang.places), f"{name}_ang_edges": len({frozenset(k) for k in ang.transitions}),
        f"{name}_edges_between_non_adjacent_rooms": len(bad), f"{name}_doors_crossed": len(crossed),
        f"{name}_doors_crossed_with_an_edge": len(crossed & linked), f"{name}_places_spanning_two_rooms": len(spans),
        f"{name}_rooms_found": sum(1 for r in visited if per_room[r]), f"{name}_rooms_visited": len(visited),
        f"{name}_rooms_split_into_several_places": sum(1 for r in visited if len(per_room[r]) > 1),
        f"{name}_places_with_a_wrong_label": len(wrong_label), f"{name}_same_label_rooms_split_correctly": bool(split_ok),
        f"{name}_mean_place_purity": round(float(np.mean(list(purity.values()))), 3),
    }
    res["failing"] = [k for k, bad_ in (
        ("edges_between_non_adjacent_rooms", len(bad) > 0), ("doors_crossed_without_an_edge", len(crossed - linked) > 0),
        ("places_spanning_two_rooms", len(spans) > 0), ("rooms_not_found", res[name + "_rooms_found"] < len(visited)),
        ("rooms_split_into_several_places", res[name + "_rooms_split_into_several_places"] > 0),
        ("places_with_a_wrong_label", len(wrong_label) > 0), ("same_label_rooms_not_split", not split_ok)) if bad_]
    res = {k[len(name) + 1:] if k.startswith(name + "_") else k: v for k, v in res.items()}
    if quiet:
        return res
    print(f"ANG check {name}: {len(bad)} of {res['ang_edges']} edges join rooms that are not physically adjacent {bad if bad else ''}")
    print(f"ANG check {name}: {len(crossed & linked)}/{len(crossed)} doors the robot crossed have an edge")
    print(f"ANG check {name}: {res['rooms_found']}/{len(visited)} visited rooms found; {len(spans)} places span two rooms {spans if spans else ''}; "
          f"{res['rooms_split_into_several_places']} rooms split into several places; {len(wrong_label)} places with a wrong label {wrong_label if wrong_label else ''}")
    print(f"ANG check {name}: same-label rooms {sorted(plan.categories[r] + str(r) for r in same)} each their own place: {split_ok}")
    return res


if __name__ == "__main__":
    main()
