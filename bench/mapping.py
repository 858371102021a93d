"""Benchmark of the mapping pipeline (not a test): prints its figures and one JSON line.

1. Full build of office_g (../shared/data/rooms/office_g.png as a 0.05 m/px map, 2050 x
   2314 px) stage by stage, beside ``cv2.watershed`` alone on the same map and markers in
   the same run (the baseline).  Goal: whole build <= 1 s.
2. Incremental ``add_object`` versus a full rebuild on office_g.  Goal: >= 100x faster
   and <= 10 ms.
3. A synthetic 4000 x 4000 px map (a grid of rooms with doorways).  Goal: <= 10 s, with
   progress shown on a terminal (quiet when not a tty).
4. Willow Garage (a real SLAM map, 8 area tags placed as a person would).  Goal: <= 3 s.
5. Campus-sized maps (:func:`campus`: 20 x 20 rooms, 200 area tags off-centre, no door
   tags) 1,000 to 10,000 px a side, each built in a fresh process: build time and peak
   resident memory, and how they grow.  Goal at 10,000 px: <= 60 s and <= 4 GB.

Run from the project root: ``.venv/bin/python bench/mapping.py`` (``--campus``: part 5
alone).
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


def campus(size: int, areas: int = 200, res: float = 0.05):
    """A campus-like map ``size`` px a side: a 20 x 20 grid of rooms with a doorway in
    every wall, and ``areas`` tags at off-centre points of every other room (what a
    person standing in the room would tag), no door tags."""
    rooms = 20
    room_px = size // rooms
    img = np.full((size, size), 254, np.uint8)
    wall = max(3, room_px // 60)
    door = max(6, int(round(0.9 / res)))
    for k in range(0, size + 1, room_px):
        a, b = max(k - wall // 2, 0), min(k + wall - wall // 2, size)
        img[a:b, :] = 0
        img[:, a:b] = 0
    for i in range(rooms):
        for j in range(rooms):
            r, c = i * room_px, j * room_px
            mid = room_px // 2
            if j > 0:
                img[r + mid - door // 2:r + mid + door // 2, max(c - wall, 0):c + wall] = 254
            if i > 0:
                img[max(r - wall, 0):r + wall, c + mid - door // 2:c + mid + door // 2] = 254
    m = from_image(img, resolution=res)
    cells = [(i, j) for i in range(rooms) for j in range(rooms) if (i + j) % 2 == 0][:areas]
    tags = []
    for i, j in cells:
        r = i * room_px + room_px // 3
        c = j * room_px + (2 * room_px) // 3
        x, y = m.pixel_to_world(r, c)
        tags.append({"name": f"r{i}_{j}", "x": round(x, 3), "y": round(y, 3)})
    return m, parse_tags({"areas": tags, "objects": []})


def _peak_mb() -> float:
    """This process's peak resident memory (VmHWM: unlike ru_maxrss it is not inherited
    across exec from the parent)."""
    for line in Path("/proc/self/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    import resource
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def one_size(size: int) -> dict:
    """Build the campus map of ``size`` px a side once: seconds and peak resident MB."""
    m, tags = campus(size)
    before = _peak_mb()
    t = time.perf_counter()
    sm = build_world_map(m, tags, progress=terminal_progress(label=f"{size}x{size}"))
    dt = time.perf_counter() - t
    peak = _peak_mb()
    empty = sum(1 for a in sm.report.areas if a.m2 <= 0)
    return {"size": size, "areas": len(tags.areas), "build_s": round(dt, 2),
            "peak_rss_mb": round(peak, 1), "rss_before_mb": round(before, 1),
            "empty_areas": empty, "stages_ms": {k: round(v * 1000, 1) for k, v in sm.timings.items()}}


def growth(sizes=(1000, 2000, 4000, 7000, 10000)) -> list[dict]:
    """:func:`one_size` for each size, each in a fresh process (so its peak memory is
    its own), printed as a table of time and memory growth."""
    import subprocess
    rows = []
    print("campus maps (20 x 20 rooms, 200 area tags, no door tags), one fresh process each:")
    print(f"  {'px a side':>9} {'Mpx':>6} {'build s':>8} {'s/Mpx':>6} {'peak MB':>8} {'MB/Mpx':>7}")
    for size in sizes:
        out = subprocess.run([sys.executable, __file__, "--one", str(size)], check=True,
                             capture_output=True, text=True).stdout.strip().splitlines()[-1]
        row = json.loads(out)
        mpx = size * size / 1e6
        rows.append(row)
        print(f"  {size:9d} {mpx:6.1f} {row['build_s']:8.2f} {row['build_s'] / mpx:6.3f} "
              f"{row['peak_rss_mb']:8.0f} {row['peak_rss_mb'] / mpx:7.1f}", flush=True)
    return rows


SIZES = (1000, 2000, 4000, 7000, 10000)


def main() -> int:
    if len(sys.argv) == 3 and sys.argv[1] == "--one":
        print(json.dumps(one_size(int(sys.argv[2]))))
        return 0
    if len(sys.argv) == 2 and sys.argv[1] == "--campus":
        print(json.dumps({"campus": growth(SIZES)}))
        return 0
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
        add_object(sm, obj)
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

    # Willow Garage (a real SLAM map) with tags as a person would put them
    from mapping.occupancy import load_map
    willow = DATA / "maps" / "willow-2010-02-18-0.10.yaml"
    if willow.is_file():
        wm = load_map(willow)
        wtags = parse_tags({"areas": [
            {"name": n, "x": x, "y": y} for n, x, y in (
                ("westCorridor", 9.5, 35.0), ("northCorridor", 35.0, 52.0), ("lab", 17.0, 38.0),
                ("eastLab", 40.0, 38.0), ("southHall", 30.0, 12.0), ("printerCorner", 37.0, 21.0),
                ("midCorridor", 32.5, 30.0), ("kitchen", 20.0, 18.0))]})
        wt = []
        for _ in range(3):
            t = time.perf_counter()
            build_world_map(load_map(willow), wtags)
            wt.append(time.perf_counter() - t)
        print(f"willow ({wm.width} x {wm.height} px, 8 area tags): build {min(wt):.2f} s "
              f"(goal <= 3 s)")
        figures.update(willow_build_s=round(min(wt), 3))

    # campus-sized maps: time and memory from 1k to 10k px a side
    rows = growth(SIZES)
    figures["campus"] = rows
    print("  goal at 10,000 px: <= 60 s and <= 4096 MB")
    print(json.dumps(figures))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
