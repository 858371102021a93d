"""Benchmark: the Room Map Builder on the real floor plans of ../shared/data/rooms/.

For every map (plain and ``_furnitures``), read as a map_server map at 0.05 m/px (>= 250
free, < 250 occupied), with one area tag per ground-truth room at its most interior point
(the maximum of the distance transform inside the room), run ``build_room_map``

* with doors: each connected doorway piece of the ground truth (free in the map, black in
  the ``_gt_segmentation`` image) turned into a :class:`DoorLine`;
* without doors;

and, as the baseline, ``cv2.watershed`` alone on the same map with the same markers (and
the same door lines drawn in, in the door runs). Prints recall and precision as
../shared/data/README.md defines them, per map and averaged, with the time per map and
the ratio to the baseline, then one JSON line of all figures.

Usage: ``python bench/rooms.py [--maps NAME ...] [--no-furniture]``
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mapping.occupancy import OccupancyMap, from_image  # noqa: E402
from mapping.rooms import DoorLine, add_seed, build_room_map  # noqa: E402

DATA = ROOT.parent / "shared" / "data" / "rooms"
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


def run(names: list[str], furniture: bool) -> dict:
    variants = [""] + (["_furnitures"] if furniture else [])
    results: dict = {}
    total = len(names) * len(variants)
    done = 0
    header = (f"{'map':28s} {'rooms':>5s} {'cond':8s} {'recall':>7s} {'prec':>7s} "
              f"{'ms':>7s} | {'cv2 rec':>7s} {'cv2 prc':>7s} {'cv2 ms':>7s} {'ratio':>6s} | "
              f"{'ceil':>6s}")
    print(header)
    print("-" * len(header))
    for name in names:
        rooms = gt_rooms(name)
        for var in variants:
            done += 1
            m = load_plan(name + var)
            seeds = tags_for(m, rooms)
            lines, _ = doorways(name, m)
            ceiling = recall_ceiling(m, rooms)
            for cond, doors in (("doors", lines), ("nodoors", [])):
                build_room_map(m, seeds, doors)  # warm caches (free mask, OpenCV)
                t0 = time.perf_counter()
                rm = build_room_map(m, seeds, doors)
                ours_t = time.perf_counter() - t0
                rec, prec = scores(rm.labels, rooms)
                base, base_t = baseline(m, seeds, doors)
                brec, bprec = scores(base, rooms)
                key = f"{name}{var}/{cond}"
                results[key] = {"rooms": int(rooms.max()), "recall": rec, "precision": prec,
                                "ms": ours_t * 1e3, "cv2_recall": brec, "cv2_precision": bprec,
                                "cv2_ms": base_t * 1e3, "recall_ceiling": ceiling}
                print(f"{name + var:28s} {int(rooms.max()):5d} {cond:8s} {rec:7.1%} {prec:7.1%} "
                      f"{ours_t * 1e3:7.1f} | {brec:7.1%} {bprec:7.1%} {base_t * 1e3:7.1f} "
                      f"{ours_t / max(base_t, 1e-9):6.2f} | {ceiling:6.1%}", flush=True)
            print(f"  [{done}/{total}] {name}{var} done", file=sys.stderr, flush=True)
    return results


def summarise(results: dict) -> dict:
    summary = {}
    print()
    print(f"{'averages':28s} {'':5s} {'cond':8s} {'recall':>7s} {'prec':>7s} {'ms':>7s} | "
          f"{'cv2 rec':>7s} {'cv2 prc':>7s} {'cv2 ms':>7s} {'ratio':>6s} | {'ceil':>6s}")
    for var, label in (("", "plain"), ("_furnitures", "furnitures")):
        for cond in ("doors", "nodoors"):
            rows = [v for k, v in results.items()
                    if k.endswith("/" + cond) and k.split("/")[0].endswith("_furnitures") == bool(var)]
            if not rows:
                continue
            avg = {f: float(np.mean([r[f] for r in rows])) for f in rows[0] if f != "rooms"}
            summary[f"{label}/{cond}"] = avg
            print(f"{label:28s} {len(rows):5d} {cond:8s} {avg['recall']:7.1%} "
                  f"{avg['precision']:7.1%} {avg['ms']:7.1f} | {avg['cv2_recall']:7.1%} "
                  f"{avg['cv2_precision']:7.1%} {avg['cv2_ms']:7.1f} "
                  f"{avg['ms'] / max(avg['cv2_ms'], 1e-9):6.2f} | {avg['recall_ceiling']:6.1%}")
    return summary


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
    args = ap.parse_args()
    if not DATA.is_dir():
        sys.exit(f"bench/rooms.py: no data folder {DATA}")
    t0 = time.perf_counter()
    results = run(args.maps, furniture=not args.no_furniture)
    summary = summarise(results)
    inc = incremental() if "office_g" in args.maps else {}
    wall = time.perf_counter() - t0
    print(f"\nwhole bench: {wall:.1f} s")
    print(json.dumps({"bench": "rooms", "maps": results, "averages": summary, "incremental": inc,
                      "wall_s": wall}))


if __name__ == "__main__":
    main()
