"""Benchmark: the Room Map Builder on the real floor plans of ../shared/data/rooms/.

For every map (plain and ``_furnitures``), read as a map_server map at 0.05 m/px (>= 250
free, < 250 occupied), with one area tag per ground-truth room, either at its most
interior point (``centre``: the maximum of the distance transform inside the room) or at
a seeded random free point with >= 0.3 m clearance (``random``), run ``build_room_map``

* with doors: each connected doorway piece of the ground truth (free in the map, black in
  the ``_gt_segmentation`` image) turned into a :class:`DoorLine`;
* without doors;

and, as the baseline in the same run, on the same map, tags and door lines, the earlier
method (``method="watershed"``: a watershed of the clearance from the tags' pixels).
Prints recall and precision as ../shared/data/README.md defines them, per map and
averaged per split (development / held-out) and over all maps (each condition against
the old method, figure by figure, and issue 12's goals), with the time per map, then one
JSON line of all figures.

Usage: ``python bench/rooms.py [--split all|dev|held-out] [--tags centre random]
[--maps NAME ...] [--no-furniture]``
"""

from __future__ import annotations

import argparse
import json
import sys
import time
import zlib
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mapping.occupancy import OccupancyMap, from_image  # noqa: E402
from mapping.rooms import DoorLine, add_seed, build_room_map  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "rooms"
HELD_OUT = ["Freiburg52_scan", "lab_d_scan", "office_a", "office_d", "office_i"]
"""Never looked at while developing the rules (every third map of the sorted list from
the second); the rest is the development split."""
CLEARANCE_M = 0.3
"""A random tag stands at least this far from any wall or furniture."""
MAPS = ["Freiburg101_scan", "Freiburg52_scan", "lab_a_scan", "lab_b_scan", "lab_d_scan",
        "lab_f_scan", "lab_ipa", "office_a", "office_b", "office_c", "office_d", "office_f",
        "office_g", "office_i"]
RESOLUTION = 0.05
# map_server thresholds that make grey >= 250 free and < 250 occupied (no unknown).
THRESH = 5.5 / 255.0


def load_plan(name: str) -> OccupancyMap:
    """A floor plan PNG as a map: >= 250 free, < 250 occupied."""
    return from_image(DATA / f"{name}.png", resolution=RESOLUTION,
                      occupied_thresh=THRESH, free_thresh=THRESH)


def gt_rooms(name: str) -> np.ndarray:
    """int32 (H, W): ground-truth room ids (1..n), 0 elsewhere, as their evaluator does."""
    gt = cv2.imread(str(DATA / f"{name}_gt_segmentation.png"), cv2.IMREAD_GRAYSCALE)
    n, comp, stats, _ = cv2.connectedComponentsWithStats((gt > 250).astype(np.uint8),
                                                         connectivity=8, ltype=cv2.CV_32S)
    keep = np.zeros(n, np.int32)
    k = 0
    for i in range(1, n):
        if stats[i, cv2.CC_STAT_AREA] > 100:
            k += 1
            keep[i] = k
    return keep[comp]


def tags_for(m: OccupancyMap, rooms: np.ndarray) -> list[tuple[str, float, float]]:
    """One area tag per GT room at its most interior free pixel."""
    seeds = []
    n = int(rooms.max())
    for k in range(1, n + 1):
        ys, xs = np.nonzero(rooms == k)
        r0, r1, c0, c1 = ys.min(), ys.max() + 1, xs.min(), xs.max() + 1
        inside = ((rooms[r0:r1, c0:c1] == k) & m.free[r0:r1, c0:c1]).astype(np.uint8)
        if not inside.any():
            continue
        dist = cv2.distanceTransform(np.pad(inside, 1), cv2.DIST_L2, 5)[1:-1, 1:-1]
        r, c = np.unravel_index(int(np.argmax(dist)), dist.shape)
        x, y = m.pixel_to_world(r0 + r, c0 + c)
        seeds.append((f"room{k}", x, y))
    return seeds


def doorways(name: str, m: OccupancyMap) -> tuple[list[DoorLine], np.ndarray]:
    """The GT doorway lines: (one DoorLine per 8-connected piece, the door pixels)."""
    gt = cv2.imread(str(DATA / f"{name}_gt_segmentation.png"), cv2.IMREAD_GRAYSCALE)
    door_px = m.free & (gt <= 250)
    n, comp, stats, _ = cv2.connectedComponentsWithStats(door_px.astype(np.uint8),
                                                         connectivity=8, ltype=cv2.CV_32S)
    lines = []
    for i in range(1, n):
        x, y, w, h, _ = stats[i]
        ys, xs = np.nonzero(comp[y:y + h, x:x + w] == i)
        pts = np.stack([xs + x, ys + y], axis=1).astype(np.float64)
        centre = pts.mean(axis=0)
        if len(pts) == 1:
            axis = np.array([1.0, 0.0])
        else:
            _, _, vt = np.linalg.svd(pts - centre, full_matrices=False)
            axis = vt[0]
        proj = (pts - centre) @ axis
        # One pixel beyond each extreme, so the line reaches the jambs.
        ends = [centre + axis * (proj.min() - 1.0), centre + axis * (proj.max() + 1.0)]
        world = [m.pixel_to_world(float(e[1]), float(e[0])) for e in ends]
        lines.append(DoorLine(f"door{i}", world[0], world[1]))
    return lines, door_px


def scores(pred: np.ndarray, rooms: np.ndarray) -> tuple[float, float]:
    """(average recall, average precision) of best overlap, as the data README defines."""
    n_gt = int(rooms.max())
    pred = np.where(pred > 0, pred, 0).astype(np.int64)
    n_pred = int(pred.max())
    table = np.bincount((rooms.astype(np.int64) * (n_pred + 1) + pred).ravel(),
                        minlength=(n_gt + 1) * (n_pred + 1)).reshape(n_gt + 1, n_pred + 1)
    gt_size = table[1:, :].sum(axis=1)
    recall = table[1:, 1:].max(axis=1) / np.maximum(gt_size, 1)
    seg_size = table[:, 1:].sum(axis=0)
    present = seg_size > 0
    precision = table[1:, 1:].max(axis=0)[present] / seg_size[present]
    return float(recall.mean()), float(precision.mean())


def recall_ceiling(m: OccupancyMap, rooms: np.ndarray) -> float:
    """The best recall any segmentation of the free space can reach: the average share
    of each GT room that is free in the map (furniture pixels are not)."""
    n = int(rooms.max())
    size = np.bincount(rooms.ravel(), minlength=n + 1)[1:]
    free = np.bincount(rooms[m.free].ravel(), minlength=n + 1)[1:]
    return float(np.mean(free / np.maximum(size, 1)))


def baseline(m: OccupancyMap, seeds, doors: list[DoorLine]) -> tuple[np.ndarray, float]:
    """cv2.watershed alone on the (door-lined) map image with the tags as markers."""
    free = m.free.astype(np.uint8)
    for d in doors:
        ends = []
        for x, y in (d.p0, d.p1):
            ends.append((int(round(((x - m.origin[0]) / m.resolution - 0.5) * 16)),
                         int(round((m.height - 1 - ((y - m.origin[1]) / m.resolution - 0.5)) * 16))))
        cv2.line(free, ends[0], ends[1], 0, 1, cv2.LINE_8, 4)
    img = cv2.cvtColor(free * 255, cv2.COLOR_GRAY2BGR)
    markers = np.zeros(free.shape, np.int32)
    for i, (_, x, y) in enumerate(seeds):
        r, c = m.world_to_pixel(x, y)
        markers[r, c] = i + 1
    t0 = time.perf_counter()
    cv2.watershed(img, markers)
    dt = time.perf_counter() - t0
    markers[free == 0] = 0
    return markers, dt


def random_tags(m: OccupancyMap, rooms: np.ndarray, seed: int) -> list[tuple[str, float, float]]:
    """One area tag per GT room at a seeded random free pixel with >= 0.3 m clearance
    (where a person might stand when naming the room); the most open pixel when the
    room has none that clear."""
    rng = np.random.default_rng(seed)
    clear = cv2.distanceTransform(np.pad(m.free.astype(np.uint8), 1), cv2.DIST_L2, 5)[1:-1, 1:-1]
    clear *= m.resolution
    seeds = []
    for k in range(1, int(rooms.max()) + 1):
        ys, xs = np.nonzero((rooms == k) & m.free & (clear >= CLEARANCE_M))
        if ys.size == 0:
            ys, xs = np.nonzero((rooms == k) & m.free)
            if ys.size == 0:
                continue
            j = int(np.argmax(clear[ys, xs]))
        else:
            j = int(rng.integers(ys.size))
        x, y = m.pixel_to_world(int(ys[j]), int(xs[j]))
        seeds.append((f"room{k}", x, y))
    return seeds


def run(names: list[str], furniture: bool, placements: list[str]) -> dict:
    variants = [""] + (["_furnitures"] if furniture else [])
    results: dict = {}
    total = len(names) * len(variants)
    done = 0
    header = (f"{'map':28s} {'tags':6s} {'doors':7s} {'recall':>7s} {'prec':>7s} {'ms':>6s} | "
              f"{'old rec':>7s} {'old prc':>7s} {'old ms':>6s} | {'ceil':>6s}")
    print(header)
    print("-" * len(header))
    for name in names:
        rooms = gt_rooms(name)
        for var in variants:
            done += 1
            m = load_plan(name + var)
            lines, _ = doorways(name, m)
            ceiling = recall_ceiling(m, rooms)
            for place in placements:
                seeds = tags_for(m, rooms) if place == "centre" else \
                    random_tags(m, rooms, zlib.crc32(f"{name}{var}".encode()))
                for cond, doors in (("doors", lines), ("nodoors", [])):
                    row = {"rooms": int(rooms.max()), "recall_ceiling": ceiling,
                           "split": "held-out" if name in HELD_OUT else "dev"}
                    for method, prefix in (("regions", ""), ("watershed", "old_")):
                        t0 = time.perf_counter()
                        rm = build_room_map(m, seeds, doors, method=method)
                        dt = time.perf_counter() - t0
                        rec, prec = scores(rm.labels, rooms)
                        row.update({f"{prefix}recall": rec, f"{prefix}precision": prec,
                                    f"{prefix}ms": dt * 1e3})
                    results[f"{name}{var}/{place}/{cond}"] = row
                    print(f"{name + var:28s} {place:6s} {cond:7s} {row['recall']:7.1%} "
                          f"{row['precision']:7.1%} {row['ms']:6.0f} | {row['old_recall']:7.1%} "
                          f"{row['old_precision']:7.1%} {row['old_ms']:6.0f} | {ceiling:6.1%}",
                          flush=True)
            print(f"  [{done}/{total}] {name}{var} done", file=sys.stderr, flush=True)
    return results


def summarise(results: dict) -> dict:
    """Averages per split, map variant, tag placement and door condition."""
    summary = {}
    print()
    print(f"{'averages':22s} {'maps':>4s} {'tags':6s} {'doors':7s} {'recall':>7s} {'prec':>7s} "
          f"{'F1':>7s} {'ms':>6s} | {'old rec':>7s} {'old prc':>7s} {'old F1':>7s} {'old ms':>6s} | {'ceil':>6s}")
    for split in ("dev", "held-out", "all"):
        for var, label in (("", "plain"), ("_furnitures", "furnitures")):
            for place in ("centre", "random"):
                for cond in ("doors", "nodoors"):
                    rows = [v for k, v in results.items()
                            if k.endswith(f"/{place}/{cond}") and split in (v["split"], "all")
                            and k.split("/")[0].endswith("_furnitures") == bool(var)]
                    if not rows:
                        continue
                    avg = {f: float(np.mean([r[f] for r in rows]))
                           for f in rows[0] if f not in ("rooms", "split")}
                    for prefix in ("", "old_"):  # per map, then averaged
                        avg[f"{prefix}f1"] = float(np.mean([f1(r[f"{prefix}recall"], r[f"{prefix}precision"])
                                                            for r in rows]))
                    key = f"{split}/{label}/{place}/{cond}"
                    summary[key] = avg
                    print(f"{split + ' ' + label:22s} {len(rows):4d} {place:6s} {cond:7s} "
                          f"{avg['recall']:7.1%} {avg['precision']:7.1%} {avg['f1']:7.2%} {avg['ms']:6.0f} | "
                          f"{avg['old_recall']:7.1%} {avg['old_precision']:7.1%} {avg['old_f1']:7.2%} "
                          f"{avg['old_ms']:6.0f} | {avg['recall_ceiling']:6.1%}")
    verdict = {"better": 0, "equal": 0, "worse": 0}
    splits = {k: v for k, v in summary.items() if not k.startswith("all/")}
    for avg in splits.values():
        d = round(avg["f1"] - avg["old_f1"], 4)  # 0.01 point: equal
        verdict["better" if d > 0 else "worse" if d < 0 else "equal"] += 1
    print(f"F1 (per map, averaged) new against old over the {len(splits)} split rows: "
          f"{verdict['better']} better, {verdict['equal']} equal, {verdict['worse']} worse")
    summary["f1_verdict"] = verdict
    # Each condition (plan kind x tags x doors) over every map of the run: new against old,
    # figure by figure (a difference under 0.01 point is equal)
    conditions = {k[len("all/"):]: v for k, v in summary.items() if k.startswith("all/")}
    if conditions:
        per = {}
        for name, avg in conditions.items():
            per[name] = {f: ("better" if d > 0 else "worse" if d < 0 else "equal")
                         for f in ("recall", "precision", "f1")
                         for d in [round(avg[f] - avg[f"old_{f}"], 4)]}
        counts = {f: {v: sum(p[f] == v for p in per.values()) for v in ("better", "equal", "worse")}
                  for f in ("recall", "precision", "f1")}
        print("each condition over all maps, new against old: " + "; ".join(
            f"{f} {c['better']} better, {c['equal']} equal, {c['worse']} worse" for f, c in counts.items()))
        for name, p in per.items():
            if "worse" in p.values():
                print(f"  worse on {name}: " + ", ".join(f for f, v in p.items() if v == "worse"))
        summary["condition_verdict"] = {"per_condition": per, "counts": counts}
        goals = {"plain/random/nodoors": (0.97, 0.97), "furnitures/random/nodoors": (0.92, 0.95)}
        met = {k: bool(conditions[k]["recall"] >= r and conditions[k]["precision"] >= q)
               for k, (r, q) in goals.items() if k in conditions}
        for k, ok in met.items():
            c = conditions[k]
            print(f"issue 12 goal on all maps, {k}: recall {c['recall']:.2%} precision {c['precision']:.2%} "
                  f"(goal {goals[k][0]:.0%} / {goals[k][1]:.0%}): {'met' if ok else 'not met'}")
        summary["goals_all_maps"] = met
    return summary


def f1(recall: float, precision: float) -> float:
    """The harmonic mean of recall and precision (0 when both are 0)."""
    return 2 * recall * precision / (recall + precision) if recall + precision else 0.0


def incremental(name: str = "office_g", repeats: int = 5) -> dict:
    """add_seed (one more area tag) versus a full rebuild, on ``name``: with doors (a tag
    in an untagged room; a second tag in a tagged room) and without doors; checks both
    give the same labels."""
    m = load_plan(name)
    rooms = gt_rooms(name)
    seeds = tags_for(m, rooms)
    lines, _ = doorways(name, m)
    # A second tag in the largest room, away from its first tag: its piece is re-flooded.
    big = 1 + int(np.argmax(np.bincount(rooms.ravel())[1:]))
    inside = ((rooms == big) & m.free).astype(np.uint8)
    dist = cv2.distanceTransform(inside, cv2.DIST_L2, 5)
    r0, c0 = m.world_to_pixel(*seeds[big - 1][1:])
    cv2.circle(dist, (c0, r0), int(np.sqrt(inside.sum()) / 3), 0, -1)
    r, c = np.unravel_index(int(np.argmax(dist)), dist.shape)
    second = ("secondTag", *m.pixel_to_world(r, c))
    out = {}
    print(f"\nincremental: one more area tag on {name} ({len(seeds)} tags), "
          f"median of {repeats}")
    cases = (("doors", lines, seeds[:-1], seeds[-1]), ("doors2nd", lines, seeds, second),
             ("nodoors", [], seeds[:-1], seeds[-1]))
    for cond, doors, first, last in cases:
        seeds = first + [last]
        before = build_room_map(m, first, doors)
        adds, adds_inplace, fulls = [], [], []
        for _ in range(repeats):
            t0 = time.perf_counter()
            inc = add_seed(before, m, *seeds[-1])
            adds.append(time.perf_counter() - t0)
            scratch = build_room_map(m, first, doors)
            t0 = time.perf_counter()
            inc2 = add_seed(scratch, m, *seeds[-1], copy=False)
            adds_inplace.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            full = build_room_map(m, seeds, doors)
            fulls.append(time.perf_counter() - t0)
        same = bool(np.array_equal(inc.labels, full.labels)
                    and np.array_equal(inc2.labels, full.labels))
        add_ms, full_ms = float(np.median(adds)) * 1e3, float(np.median(fulls)) * 1e3
        inplace_ms = float(np.median(adds_inplace)) * 1e3
        out[cond] = {"add_ms": add_ms, "add_inplace_ms": inplace_ms, "full_ms": full_ms,
                     "speedup": full_ms / add_ms, "speedup_inplace": full_ms / inplace_ms,
                     "equal": same}
        print(f"  {cond:8s} full rebuild {full_ms:8.1f} ms | add_seed {add_ms:8.2f} ms "
              f"(x{full_ms / add_ms:6.1f}) | add_seed copy=False {inplace_ms:8.2f} ms "
              f"(x{full_ms / inplace_ms:6.1f}) | equal to rebuild: {same}")
    return out


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--maps", nargs="*", default=MAPS)
    ap.add_argument("--no-furniture", action="store_true")
    ap.add_argument("--split", choices=("all", "dev", "held-out"), default="all",
                    help="which maps: the development split, the held-out one, or both")
    ap.add_argument("--tags", nargs="*", choices=("centre", "random"), default=["centre", "random"])
    args = ap.parse_args()
    if args.split != "all":
        args.maps = [n for n in args.maps if (n in HELD_OUT) == (args.split == "held-out")]
    if not DATA.is_dir():
        sys.exit(f"bench/rooms.py: no data folder {DATA}")
    t0 = time.perf_counter()
    results = run(args.maps, furniture=not args.no_furniture, placements=args.tags)
    summary = summarise(results)
    inc = incremental() if "office_g" in args.maps else {}
    wall = time.perf_counter() - t0
    print(f"\nwhole bench: {wall:.1f} s")
    print(json.dumps({"bench": "rooms", "maps": results, "averages": summary, "incremental": inc,
                      "wall_s": wall}))


if __name__ == "__main__":
    main()
