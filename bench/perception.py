"""Perception benchmark: laser-dot detection, object pose, person detection.

Over generated data (sim/synth.py, deterministic by seed):

* dot precision and recall over >= 500 RGB-D frames (about 60 % with a dot, the
  rest without, all with a sunlit window, lamps, an exit sign, a pale green
  monitor, glare and green objects in view), goal >= 99 % each;
* dot position error for dots 1-3 m away (goal <= 2 cm median);
* theta error of the tagged surface (goal <= 3 degrees median);
* person-detection precision and recall over >= 500 cluttered laser scans (goal >= 95 %);
* times, each beside a baseline run on the same data in the same process:
  dot detection vs bare ``cvtColor`` + ``inRange`` (goal <= 2 ms median per
  640x480 frame), segmentation + pose vs bare back-projection of the frame
  (goal <= 20 ms), person detection vs bare DBSCAN on the same points
  (goal <= 2 ms per 720-beam scan).

Run: ``.venv/bin/python bench/perception.py [--scenes 16] [--frames 32] [--scans 500]``.
The last line printed is one JSON object with every figure.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import time
from pathlib import Path

import cv2
import numpy as np
import sklearn
from sklearn.cluster import DBSCAN

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from perception.camera import PerceptionError, depth_to_points, optical_to_map_matrix, transform_points  # noqa: E402
from perception.dot import BackgroundModel, DotConfig, DotDetector  # noqa: E402
from perception.people import DistanceMap, PersonDetector  # noqa: E402
from perception.pose import angle_difference, estimate_pose, normal_to_theta  # noqa: E402
from perception.segment import segment_surface  # noqa: E402
from sim.synth import (OBJECT_CLASSES, choose_dot_target, make_frame, random_scan_scene,  # noqa: E402
                              random_scene, render, simulate_scan)


def _ms(values: list[float]) -> float:
    return float(np.median(values) * 1000.0) if values else float("nan")


PAPER_BAND = DotConfig(laser_hue=(41, 69), laser_s_max=120)
"""The detector with the background model's wider colour band shrunk to the paper's thresholds."""


def bench_dot(scenes: int, frames: int, config: DotConfig = DotConfig()) -> dict:
    """Dot precision, recall, position and pose errors with detector settings ``config``."""
    tp = fp = fn = tn = 0
    pos_err: list[float] = []
    theta_err: list[float] = []
    centre_err: list[float] = []
    t_det: list[float] = []
    t_base: list[float] = []
    t_seg: list[float] = []
    seg_fail = 0
    lo, hi = np.array([41, 0, 231], np.uint8), np.array([69, 119, 255], np.uint8)
    for seed in range(scenes):
        scene, pose, mount = random_scene(1000 + seed)
        r = render(scene, pose, mount)
        rng = np.random.default_rng(seed)
        bg = BackgroundModel.build([make_frame(r, rng).bgr for _ in range(3)], config)
        det = DotDetector(mount=mount, config=config, background=bg)
        m = optical_to_map_matrix(mount, pose)
        up = tuple(mount.up_in_optical())
        for k in range(frames):
            truth = choose_dot_target(r, rng) if k % 5 < 3 else None
            f = make_frame(r, rng, truth)
            t0 = time.perf_counter()
            cv2.inRange(cv2.cvtColor(f.bgr, cv2.COLOR_BGR2HSV), lo, hi)
            t1 = time.perf_counter()
            res = det.detect(f.bgr, f.depth)
            t2 = time.perf_counter()
            t_base.append(t1 - t0)
            t_det.append(t2 - t1)
            if truth is None:
                fp += res.found
                tn += not res.found
                continue
            if not (res.found and math.hypot(res.dot.u - truth.u, res.dot.v - truth.v) < 5.0):
                fn += 1
                fp += res.found
                continue
            tp += 1
            p = transform_points(m, np.array(res.dot.point_optical))
            pos_err.append(float(np.linalg.norm(p - np.array(truth.point_map))))
            box = scene.boxes[truth.box]
            size = OBJECT_CLASSES.get(box.cls)
            t3 = time.perf_counter()
            try:
                seg = segment_surface(f.depth, (res.dot.u, res.dot.v), size=size, up=up)
                op = estimate_pose(seg, mount, pose, size)
            except PerceptionError:
                seg_fail += 1
                continue
            t_seg.append(time.perf_counter() - t3)
            theta_err.append(abs(math.degrees(angle_difference(op.theta, normal_to_theta(truth.normal_map)))))
            if box.cls in OBJECT_CLASSES and box.cls not in ("Door", "EmergencyDoor", "Whiteboard"):
                centre_err.append(math.hypot(op.x - box.x, op.y - box.y))
    # baseline for segmentation: back-projecting one whole frame
    t_bp = []
    for _ in range(50):
        t0 = time.perf_counter()
        depth_to_points(f.depth)
        t_bp.append(time.perf_counter() - t0)
    n = tp + fp + fn + tn
    return {
        "dot_frames": n, "dot_with": tp + fn, "dot_without": n - tp - fn,
        "dot_precision": tp / max(1, tp + fp), "dot_recall": tp / max(1, tp + fn),
        "dot_false_positives": fp, "dot_misses": fn,
        "dot_pos_err_median_m": float(np.median(pos_err)), "dot_pos_err_p95_m": float(np.percentile(pos_err, 95)),
        "theta_err_median_deg": float(np.median(theta_err)), "theta_err_p95_deg": float(np.percentile(theta_err, 95)),
        "object_centre_err_median_m": float(np.median(centre_err)) if centre_err else float("nan"),
        "segment_failures": seg_fail,
        "dot_ms": _ms(t_det), "dot_baseline_ms": _ms(t_base),
        "segment_pose_ms": _ms(t_seg), "segment_baseline_ms": _ms(t_bp),
    }


def bench_people(scans: int, small_boxes: bool = False) -> dict:
    tp = fp = fn = tn = 0
    t_det: list[float] = []
    t_base: list[float] = []
    dist_err: list[float] = []
    seed = 0
    while tp + fp + fn + tn < scans:
        scene, pose = random_scan_scene(5000 + seed, small_boxes=small_boxes)
        det = PersonDetector(DistanceMap.from_grid(scene.occupied, scene.resolution, scene.origin))
        rng = np.random.default_rng(seed)
        seed += 1
        scan, truth = simulate_scan(scene, pose, rng)
        t0 = time.perf_counter()
        p = det.detect(scan, pose)
        t1 = time.perf_counter()
        pts = det.unexplained(scan, pose)
        t2 = time.perf_counter()
        if len(pts) >= 3:
            with sklearn.config_context(assume_finite=True, skip_parameter_validation=True):
                DBSCAN(eps=0.3, min_samples=3, algorithm="kd_tree").fit_predict(pts)
        t3 = time.perf_counter()
        t_det.append(t1 - t0)
        t_base.append(t3 - t2)
        hit = (p is not None and truth.person is not None
               and math.hypot(p.x - truth.person[0], p.y - truth.person[1]) < 0.35)
        if hit:
            tp += 1
            dist_err.append(math.hypot(p.x - truth.person[0], p.y - truth.person[1]))
        else:
            fp += p is not None
            fn += truth.person is not None
            tn += p is None and truth.person is None
    return {
        "people_scans": tp + fp + fn + tn, "people_with": tp + fn,
        "people_precision": tp / max(1, tp + fp), "people_recall": tp / max(1, tp + fn),
        "people_pos_err_median_m": float(np.median(dist_err)),
        "people_ms": _ms(t_det), "people_baseline_dbscan_ms": _ms(t_base),
    }


TRAIN_SEEDS = range(200000, 208000)   # scenes for the leg classifier; the benchmark uses 5000+


def train_people(seeds=TRAIN_SEEDS, c: float = 1.0) -> tuple[np.ndarray, float]:
    """Fit the leg classifier of perception/people.py on generated scans; (weights, bias).

    A cluster is a person when most of its returns hit a person's legs
    (``ScanTruth.beam_person``).  The weights are those of a logistic regression on
    the standardised ``_design`` inputs with the standardisation folded in, ready
    to paste into ``_WEIGHTS`` / ``_BIAS``.
    """
    from sklearn.linear_model import LogisticRegression

    from perception.people import _design
    rows, labels = [], []
    for seed in seeds:
        scene, pose = random_scan_scene(seed)
        det = PersonDetector(DistanceMap.from_grid(scene.occupied, scene.resolution, scene.origin))
        scan, truth = simulate_scan(scene, pose, np.random.default_rng(seed))
        for _, ci, f in det.features(scan, pose):
            if f is not None:
                rows.append(f)
                labels.append(bool((truth.beam_person[ci] >= 0).mean() > 0.5))
    z = _design(np.array(rows))
    mu, sd = z.mean(axis=0), z.std(axis=0) + 1e-9
    lr = LogisticRegression(C=c, max_iter=5000).fit((z - mu) / sd, np.array(labels))
    w = lr.coef_[0] / sd
    return w, float(lr.intercept_[0] - (w * mu).sum())


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--scenes", type=int, default=16)
    ap.add_argument("--frames", type=int, default=32)
    ap.add_argument("--scans", type=int, default=500)
    ap.add_argument("--train", action="store_true",
                    help="fit the leg classifier of perception/people.py and print its coefficients")
    args = ap.parse_args()
    if args.train:
        w, b = train_people()
        print("_WEIGHTS = np.array([" + ", ".join(f"{v:.6g}" for v in w) + "])")
        print(f"_BIAS = {b:.6g}")
        return 0
    t0 = time.perf_counter()
    d = bench_dot(args.scenes, args.frames)
    # the baseline: the paper's HSV band alone, also with the background model (no wider band
    # for clipped cores and surface-tinted dots, no green-gain test); same scenes and frames
    paper = bench_dot(args.scenes, args.frames, PAPER_BAND)
    d.update(dot_precision_paper_band=paper["dot_precision"], dot_recall_paper_band=paper["dot_recall"])
    p = bench_people(args.scans)
    hard = bench_people(args.scans, small_boxes=True)
    p["people_small_boxes_precision"] = hard["people_precision"]
    p["people_small_boxes_recall"] = hard["people_recall"]
    print(f"dot: {d['dot_frames']} frames ({d['dot_with']} with the dot, {d['dot_without']} without)")
    print(f"  precision {d['dot_precision']:.4f}  recall {d['dot_recall']:.4f}   (goal >= 0.99 each; "
          f"{d['dot_false_positives']} false positives, {d['dot_misses']} misses)")
    print(f"  baseline, the paper's HSV band alone (40 < H < 70, S < 120, V > 230) with the background model: "
          f"precision {d['dot_precision_paper_band']:.4f}  recall {d['dot_recall_paper_band']:.4f}")
    print(f"  position error median {d['dot_pos_err_median_m'] * 100:.2f} cm, p95 "
          f"{d['dot_pos_err_p95_m'] * 100:.2f} cm   (goal <= 2 cm median, dots 1-3 m away)")
    print(f"  theta error median {d['theta_err_median_deg']:.2f} deg, p95 {d['theta_err_p95_deg']:.2f} deg "
          f"(goal <= 3 deg median); object centre error median "
          f"{d['object_centre_err_median_m'] * 100:.1f} cm; {d['segment_failures']} segmentation failures")
    print(f"  detection {d['dot_ms']:.3f} ms median vs cvtColor+inRange {d['dot_baseline_ms']:.3f} ms "
          f"(ratio {d['dot_ms'] / d['dot_baseline_ms']:.2f}; goal <= 2 ms)")
    print(f"  segmentation + pose {d['segment_pose_ms']:.2f} ms median vs back-projecting a frame "
          f"{d['segment_baseline_ms']:.2f} ms (ratio {d['segment_pose_ms'] / d['segment_baseline_ms']:.2f}; "
          f"goal <= 20 ms)")
    print(f"people: {p['people_scans']} scans ({p['people_with']} with someone to follow)")
    print(f"  precision {p['people_precision']:.4f}  recall {p['people_recall']:.4f}   (goal >= 0.95 each); "
          f"position error median {p['people_pos_err_median_m'] * 100:.1f} cm")
    print(f"  harder clutter (also small boxes and boards, not in training): precision "
          f"{p['people_small_boxes_precision']:.4f}  recall {p['people_small_boxes_recall']:.4f}")
    print(f"  detection {p['people_ms']:.3f} ms median per 720-beam scan vs DBSCAN alone "
          f"{p['people_baseline_dbscan_ms']:.3f} ms (ratio "
          f"{p['people_ms'] / p['people_baseline_dbscan_ms']:.2f}; goal <= 2 ms)")
    total = time.perf_counter() - t0
    print(f"total {total:.1f} s")
    out = {**d, **p, "total_s": total,
           "dot_ratio": d["dot_ms"] / d["dot_baseline_ms"],
           "segment_ratio": d["segment_pose_ms"] / d["segment_baseline_ms"],
           "people_ratio": p["people_ms"] / p["people_baseline_dbscan_ms"]}
    print(json.dumps({k: (round(v, 6) if isinstance(v, float) else v) for k, v in out.items()}))
    return 0


if __name__ == "__main__":
    sys.exit(main())
