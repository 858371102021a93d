"""Benchmark of the mapping pipeline (not a test): prints its figures and one JSON line.

1. Full build of office_g (../shared/data/rooms/office_g.png as a 0.05 m/px map, 2050 x
   2314 px) stage by stage, beside ``cv2.watershed`` alone on the same map and markers in
   the same run (the baseline).  Goal: whole build <= 1 s.
2. Incremental ``add_object`` versus a full rebuild on office_g.  Goal: >= 100x faster
   and <= 10 ms.
3. A synthetic 4000 x 4000 px map (a grid of rooms with doorways).  Goal: <= 10 s, with
   progress shown on a terminal (quiet when not a tty).

Run from the project root: ``.venv/bin/python bench/mapping.py``.
"""

from __future__ import annotations

import json
import statistics
import sys
import time
from pathlib import Path

import cv2
import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from mapping.build import add_object, build_world_map, terminal_progress  # noqa: E402
from mapping.occupancy import from_image  # noqa: E402
from mapping.tags import parse_tags, ObjectTag  # noqa: E402

DATA = ROOT.parent / "shared" / "data"


def free_points(m, n: int, spacing_m: float) -> list[tuple[float, float]]:
    """``n`` free points, each the most interior free pixel left after blanking
    ``spacing_m`` around the earlier ones (what a user standing in a room would tag)."""
    d = cv2.distanceTransform(m.free.astype(np.uint8), cv2.DIST_L2, 5)
    k = int(spacing_m / m.resolution)
    out = []
    for _ in range(n):
        r, c = np.unravel_index(int(np.argmax(d)), d.shape)
        if d[r, c] <= 0:
            break
        out.append(m.pixel_to_world(int(r), int(c)))
        d[max(r - k, 0):r + k, max(c - k, 0):c + k] = 0
    return out


def office_g_tags(m):
    pts = free_points(m, 16, 6.0)
    areas = [{"name": f"room{i + 1}", "x": round(x, 3), "y": round(y, 3)} for i, (x, y) in enumerate(pts[:12])]
    objects = [{"name": f"desk{i + 1}", "type": "Desk", "x": round(x + 0.5, 3), "y": round(y, 3),
                "theta": 0.0, "size": [1.2, 0.6, 0.75]} for i, (x, y) in enumerate(pts[12:])]
    return parse_tags({"areas": areas, "objects": objects})


def watershed_alone(m, tags) -> float:
    img = cv2.cvtColor(np.where(m.free, 255, 0).astype(np.uint8), cv2.COLOR_GRAY2BGR)
    markers = np.zeros(m.image.shape, np.int32)
    for i, a in enumerate(tags.areas, 1):
        markers[m.world_to_pixel(a.x, a.y)] = i
    t = time.perf_counter()
    cv2.watershed(img, markers)
    return time.perf_counter() - t


def synthetic(size: int = 4000, room_px: int = 200, res: float = 0.05):
    """A square building of ``room_px`` rooms, walls 3 px, a 18 px doorway in each wall."""
    img = np.full((size, size), 254, np.uint8)
    for k in range(0, size + 1, room_px):
        a, b = max(k - 1, 0), min(k + 2, size)
        img[a:b, :] = 0
        img[:, a:b] = 0
    for i in range(size // room_px):
        for j in range(size // room_px):
            r, c = i * room_px, j * room_px
            mid = room_px // 2
            if j > 0:
                img[r + mid - 9:r + mid + 9, max(c - 1, 0):c + 2] = 254
            if i > 0:
                img[max(r - 1, 0):r + 2, c + mid - 9:c + mid + 9] = 254
    m = from_image(img, resolution=res)
    n = size // room_px
    areas = []
    for i in range(0, n, 2):
        for j in range(0, n, 2):
            x, y = m.pixel_to_world(i * room_px + room_px // 2, j * room_px + room_px // 2)
            areas.append({"name": f"r{i}_{j}", "x": round(x, 3), "y": round(y, 3)})
    return m, parse_tags({"areas": areas, "objects": []})


def main() -> int:
    figures: dict[str, float] = {}
    path = DATA / "rooms" / "office_g.png"
    if not path.is_file():
        print(f"missing {path}", file=sys.stderr)
        return 1
    m = from_image(path, resolution=0.05)
    tags = office_g_tags(m)
    print(f"office_g: {m.width} x {m.height} px, {len(tags.areas)} area tags, {len(tags.objects)} objects")
    build_world_map(m, tags)                              # warm-up (imports, caches)
    m = from_image(path, resolution=0.05)
    runs = []
    for _ in range(3):
        mm = from_image(path, resolution=0.05)
        t = time.perf_counter()
        sm = build_world_map(mm, tags)
        runs.append((time.perf_counter() - t, sm))
    total, sm = min(runs, key=lambda r: r[0])
    ws = min(watershed_alone(m, tags) for _ in range(3))
    for stage, sec in sm.timings.items():
        print(f"  {stage:<10} {sec * 1000:8.1f} ms")
        figures[f"office_g_{stage}_ms"] = round(sec * 1000, 2)
    print(f"  {'total':<10} {total * 1000:8.1f} ms   (goal <= 1000 ms)")
    print(f"  cv2.watershed alone: {ws * 1000:.1f} ms; build / watershed = {total / ws:.1f}x")
    print(f"  {len(sm.cells.cells)} cells (x_min {sm.grid.x_min:.2f} m, y_min {sm.grid.y_min:.2f} m), "
          f"{sm.topology.number_of_nodes()} topological nodes")
    figures.update(office_g_build_ms=round(total * 1000, 2), office_g_watershed_ms=round(ws * 1000, 2),
                   office_g_build_over_watershed=round(total / ws, 2), office_g_cells=len(sm.cells.cells))

    # incremental add versus full rebuild
    pts = free_points(m, 40, 3.0)[16:36]
    adds = []
    for k, (x, y) in enumerate(pts):
        obj = ObjectTag(f"printer{k}", "Printer", x, y, 0.0, (0.6, 0.5, 0.5), (("color", "white"),))
        t = time.perf_counter()
        up = add_object(sm, obj)
        adds.append(time.perf_counter() - t)
    add = statistics.median(adds)
    obj = ObjectTag("printerX", "Printer", *pts[0], 0.0, (0.6, 0.5, 0.5))
    t = time.perf_counter()
    build_world_map(m, tags.with_object(obj), grid=None)
    full = time.perf_counter() - t
    print(f"incremental add_object: median {add * 1000:.2f} ms over {len(adds)} objects "
          f"(max {max(adds) * 1000:.2f} ms); full rebuild {full * 1000:.1f} ms; "
          f"speed-up {full / add:.0f}x (goal >= 100x and <= 10 ms)")
    figures.update(add_object_ms=round(add * 1000, 3), add_object_max_ms=round(max(adds) * 1000, 3),
                   full_rebuild_ms=round(full * 1000, 2), add_speedup=round(full / add, 1))

    # a 4000 x 4000 px map
    big, btags = synthetic()
    t = time.perf_counter()
    ws_big = watershed_alone(big, btags)
    t = time.perf_counter()
    bsm = build_world_map(big, btags, progress=terminal_progress(label="4000x4000"))
    bt = time.perf_counter() - t
    print(f"synthetic 4000 x 4000 px: {len(btags.areas)} areas, build {bt:.2f} s (goal <= 10 s); "
          f"cv2.watershed alone {ws_big * 1000:.0f} ms; ratio {bt / ws_big:.1f}x; "
          f"{len(bsm.cells.cells)} cells")
    for stage, sec in bsm.timings.items():
        figures[f"big_{stage}_ms"] = round(sec * 1000, 1)
    figures.update(big_build_s=round(bt, 3), big_watershed_ms=round(ws_big * 1000, 1),
                   big_over_watershed=round(bt / ws_big, 2))
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
