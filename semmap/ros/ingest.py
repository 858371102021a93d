"""Build a world from a recorded ROS bag (``semmap ingest``).

A robot's recording becomes world knowledge in one command, with no ROS install:
rosbags reads ROS 1 ``.bag`` files and ROS 2 bag folders (SQLite ``.db3`` or MCAP
storage, with their ``metadata.yaml``).  From the bag:

* the **map**: the last ``nav_msgs/OccupancyGrid`` on the map topic, with map_server's
  semantics (occupancy -1 unknown, 0..100; ``info.origin`` the pose of cell (0, 0); the
  data row by row from the *bottom* row up, unlike the PGM image whose first row is the
  top).  A cell is occupied above ``occupied_thresh`` (0.65), free below ``free_thresh``
  (0.196), unknown otherwise, as map_server reads the PGM that map_saver writes (0, 254,
  205).  The world is built from it with the world's tags, as ``semmap build`` does;
* the **trajectory**: odometry (``nav_msgs/Odometry``) put into the map frame through
  ``/tf`` and ``/tf_static`` (``map -> odom`` from the localiser; without it the odometry
  frame is taken as the map frame, and the summary says so), or, without odometry, the
  ``map -> base_link`` chain of ``/tf``.  Saved as ``trajectory.csv`` (``t,x,y,theta``,
  :func:`perception.trajectory.write_poses`); the last pose becomes ``robot_pose/1``;
* **people**: :class:`perception.people.PersonDetector` on every ``sensor_msgs/LaserScan``
  at the robot's pose (the laser's mount from ``/tf``), the detections joined into tracks;
* **objects**: with ``--rgb-topic`` and ``--depth-topic``, the laser-dot tagger
  (as ``semmap tag``) on each colour frame paired with the depth frame nearest in time;
  each pointing (consecutive frames with the dot on one spot) takes the next line of
  ``--answers`` ("this is the emergency door"; ``no`` skips it) and the object enters
  the map;
* **places**: with ``--places``, the colour frames along the trajectory (those taken
  while the robot stood still, within 2 cm and 0.02 rad, once) go through the places
  pipeline (``semmap places build``), written as a frame trajectory in
  ``WORLD/places-trajectory``.

Nothing is written until everything has been read and built: a file that is not a bag,
a topic that is missing or of the wrong type, a map message whose size does not match
its data, a tag the new map puts in a wall, all end with one line and the world as it
was.  Progress: a redrawn line on a terminal, otherwise one line a stage.
"""

from __future__ import annotations

import math
import sys
import time
from collections import deque
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, TextIO

import numpy as np

from kb.errors import SemmapError
from semmap.ros.bag import (COMPRESSED_TYPE, IMAGE_TYPE, MAP_TYPE, ODOM_TYPE, SCAN_TYPE, BagContents, IngestError, Role, Trajectory,
                            check_topics, open_bag, read_bag, reader_errors, rgbd_pairs, trajectory_of)

__all__ = ["IngestOptions", "IngestReport", "Track", "ingest", "track_people", "read_answers", "resolve_answers", "world_tags",
           "StageProgress"]

_SAME_POINTING = 0.3    # m: dots on one spot within _POINTING_GAP s are one pointing
_POINTING_GAP = 1.0     # s
_STILL = (0.02, 0.02)   # m, rad: frames this close in pose are one view (backgrounds)
_BACKGROUNDS = 5
_PLACE_STEP = (0.02, 0.02)  # m, rad: closer frames are one (a robot standing still), kept once


@dataclass(frozen=True)
class IngestOptions:
    """What to read from the bag and how.

    ``explicit`` holds the topics the user named: one of those missing from the bag is
    an error; a default topic that is missing is skipped (and said in the summary).
    """

    map_topic: str = "/map"
    map_file: Path | None = None
    scan_topic: str = "/scan"
    odom_topic: str = "/odom"
    rgb_topic: str | None = None
    depth_topic: str | None = None
    explicit: frozenset[str] = frozenset()
    answers: tuple[str, ...] | None = None
    places: bool = False
    places_train: Path | None = None
    base_frame: str = "base_link"
    camera_height: float = 1.0
    camera_tilt: float = 0.0
    camera_x: float = 0.0


@dataclass
class Track:
    """A person followed through consecutive scans (map frame)."""

    id: int
    times: list[float] = field(default_factory=list)
    points: list[tuple[float, float]] = field(default_factory=list)

    def describe(self, t0: float) -> str:
        """One line: scans, time span from ``t0``, the first and the last position."""
        (x0, y0), (x1, y1) = self.points[0], self.points[-1]
        return (f"person {self.id}: {len(self.times)} scans, {self.times[0] - t0:.1f}-{self.times[-1] - t0:.1f} s, "
                f"from ({x0:.2f}, {y0:.2f}) to ({x1:.2f}, {y1:.2f})")


@dataclass
class IngestReport:
    """What an ingest read and what it added (printed as the summary)."""

    bag: Path
    kind: str
    start: float = 0.0
    end: float = 0.0
    topics: dict[str, tuple[str, int]] = field(default_factory=dict)
    notes: list[str] = field(default_factory=list)
    added: list[str] = field(default_factory=list)
    tracks: list[Track] = field(default_factory=list)
    tagged: list[str] = field(default_factory=list)

    @property
    def messages(self) -> int:
        return sum(n for _, n in self.topics.values())

    def lines(self) -> list[str]:
        out = [f"{self.bag} ({self.kind}): {self.messages} messages on {len(self.topics)} topics, "
               f"{self.end - self.start:.1f} s"]
        out += [f"  {name}  {typ}  {n}" for name, (typ, n) in sorted(self.topics.items())]
        out += [f"note: {n}" for n in self.notes]
        out += [f"added: {a}" for a in self.added]
        out += [f"  {t.describe(self.start)}" for t in self.tracks]
        return out

    def to_json(self) -> dict[str, Any]:
        return {"bag": str(self.bag), "kind": self.kind, "start": self.start, "end": self.end,
                "duration": round(self.end - self.start, 3), "messages": self.messages,
                "topics": {k: {"type": t, "messages": n} for k, (t, n) in self.topics.items()},
                "notes": self.notes, "added": self.added, "tagged": self.tagged,
                "tracks": [{"id": t.id, "scans": len(t.times), "start": round(t.times[0] - self.start, 3),
                            "end": round(t.times[-1] - self.start, 3),
                            "points": [list(p) for p in t.points]} for t in self.tracks]}


# ----- progress ----------------------------------------------------------------------

class StageProgress:
    """Progress of a long job: a redrawn line on a terminal, otherwise one line a stage."""

    def __init__(self, stream: TextIO | None = None, label: str = "ingest"):
        from mapping.build import terminal_progress
        self.out = stream if stream is not None else sys.stderr
        self.label = label
        self.bar = terminal_progress(self.out, label)
        self.stage: str | None = None
        self.start = time.perf_counter()

    def __call__(self, stage: str, fraction: float) -> None:
        if self.bar is not None:
            self.bar(stage, fraction)
        elif stage.split(":")[0] != (self.stage or "").split(":")[0]:  # a line a stage, not a sub-stage
            print(f"{self.label}: {stage} ({time.perf_counter() - self.start:.2f} s)", file=self.out, flush=True)
        self.stage = stage

    def done(self) -> None:
        if self.bar is not None and self.stage is not None:
            self.bar("done", 1.0)


# ----- people -----------------------------------------------------------------------------

def track_people(detections: list[tuple[float, list[Any]]], *, gate: float = 0.6, max_gap: float = 1.0,
                 min_scans: int = 3) -> list[Track]:
    """Join per-scan person detections into tracks.

    Each detection goes to the nearest track seen within ``max_gap`` seconds and
    ``gate`` metres of it (each track takes at most one detection a scan, nearest pairs
    first); the others start tracks.  Tracks seen in fewer than ``min_scans`` scans are
    dropped.

    Args:
        detections: (time, persons with ``x``/``y``) per scan, in time order.
    """
    live: list[Track] = []
    done: list[Track] = []
    next_id = 1
    for t, persons in detections:
        for tr in [tr for tr in live if t - tr.times[-1] > max_gap]:
            live.remove(tr)
            done.append(tr)
        pairs = sorted((math.hypot(p.x - tr.points[-1][0], p.y - tr.points[-1][1]), i, j)
                       for i, tr in enumerate(live) for j, p in enumerate(persons))
        used_t, used_p = set(), set()
        for d, i, j in pairs:
            if d <= gate and i not in used_t and j not in used_p:
                used_t.add(i)
                used_p.add(j)
                live[i].times.append(t)
                live[i].points.append((persons[j].x, persons[j].y))
        for j, p in enumerate(persons):
            if j not in used_p:
                live.append(Track(next_id, [t], [(p.x, p.y)]))
                next_id += 1
    kept = [tr for tr in done + live if len(tr.times) >= min_scans]
    kept.sort(key=lambda tr: tr.times[0])
    for k, tr in enumerate(kept, start=1):
        tr.id = k
    return kept


def _people(c: BagContents, m: Any, traj: Trajectory | None, opts: IngestOptions,
            progress: Callable[[str, float], None]) -> list[Track]:
    from perception.camera import Pose2D
    from perception.people import DistanceMap, LaserMount, LaserScan, PersonDetector

    if not c.scans or traj is None:
        return []
    dmap = DistanceMap.from_grid(m.occupied, m.resolution, m.origin)
    detectors: dict[str, PersonDetector] = {}
    detections = []
    for i, (t, frame, msg) in enumerate(c.scans):
        if i % 50 == 0:
            progress("people in the scans", 0.4 + 0.2 * i / len(c.scans))
        det = detectors.get(frame)
        if det is None:
            mount = c.tf.lookup(opts.base_frame, frame, t) if frame else None
            det = detectors[frame] = PersonDetector(dmap, mount=LaserMount(*mount) if mount else LaserMount())
        try:
            scan = LaserScan(np.asarray(msg.ranges, np.float64), float(msg.angle_min), float(msg.angle_increment),
                             float(msg.range_min), float(msg.range_max))
        except SemmapError as exc:
            raise IngestError(f"{opts.scan_topic} at {t:.3f} s: {exc}") from None
        detections.append((t, det.candidates(scan, Pose2D(*traj.at(t)))))
    return track_people(detections)


# ----- the camera: laser-dot tagging and frames for the places ------------------------

@dataclass
class _Pointing:
    time: float
    point: tuple[float, float]
    rgb: np.ndarray
    depth: np.ndarray
    pose: tuple[float, float, float]
    backgrounds: list[np.ndarray]


class _Camera:
    """Goes through the colour frames once: finds the pointings, keeps the place frames."""

    def __init__(self, opts: IngestOptions, traj: Trajectory | None):
        from perception.camera import CameraMount
        self.opts, self.traj = opts, traj
        self.mount = CameraMount(x=opts.camera_x, z=opts.camera_height, pitch=opts.camera_tilt)
        self.pointings: list[_Pointing] = []
        self.backgrounds: deque[tuple[tuple[float, float, float], np.ndarray]] = deque(maxlen=_BACKGROUNDS)
        self.place_frames: list[tuple[float, tuple[float, float, float], np.ndarray]] = []
        self.frames = 0

    def pose(self, t: float) -> tuple[float, float, float]:
        return self.traj.at(t) if self.traj is not None else (0.0, 0.0, 0.0)

    def add(self, t: float, rgb: np.ndarray, depth: np.ndarray | None) -> None:
        self.frames += 1
        pose = self.pose(t)
        if self.opts.places:
            self._keep_for_places(t, pose, rgb)
        if depth is None or self.opts.answers is None:
            return
        from perception.camera import PerceptionError
        if rgb.shape[:2] != depth.shape:
            raise IngestError(f"{self.opts.rgb_topic} at {t:.3f} s is {rgb.shape[1]}x{rgb.shape[0]} but its depth "
                              f"frame is {depth.shape[1]}x{depth.shape[0]}: the depth must be registered to the colour")
        self.backgrounds = deque(((p, b) for p, b in self.backgrounds if _close(p, pose)), maxlen=_BACKGROUNDS)
        bgs = [b for _, b in self.backgrounds]
        if not bgs:
            # the first frame of a view is its background: the dot is what appears in front
            # of a view, and without a model a lookalike (an exit sign, JPEG ringing around
            # a green edge) passes the colour test
            self.backgrounds.append((pose, rgb))
            return
        try:
            result = self._detector(rgb.shape, bgs).detect(rgb, depth)
        except PerceptionError as exc:
            raise IngestError(f"{self.opts.rgb_topic} at {t:.3f} s: {exc}") from None
        if result.dot is None:
            self.backgrounds.append((pose, rgb))
            return
        bx, by = result.dot.point_base[:2]
        c, s = math.cos(pose[2]), math.sin(pose[2])
        point = (pose[0] + c * bx - s * by, pose[1] + s * bx + c * by)
        last = self.pointings[-1] if self.pointings else None
        if last is not None and t - last.time <= _POINTING_GAP and math.dist(point, last.point) <= _SAME_POINTING:
            last.time = t  # the same pointing, still going on
            return
        self.pointings.append(_Pointing(t, point, rgb, depth, pose, bgs))

    def _detector(self, shape: tuple[int, ...], backgrounds: list[np.ndarray]):
        from perception.camera import KINECT_V1
        from perception.dot import BackgroundModel, DotConfig, DotDetector
        h, w = shape[:2]
        camera = KINECT_V1 if (w, h) == (KINECT_V1.width, KINECT_V1.height) else KINECT_V1.scaled(w, h)
        config = DotConfig()
        bg = BackgroundModel.build(backgrounds, config) if backgrounds else None
        return DotDetector(camera=camera, mount=self.mount, config=config, background=bg)

    def _keep_for_places(self, t: float, pose: tuple[float, float, float], rgb: np.ndarray) -> None:
        if self.place_frames:
            _, last, _ = self.place_frames[-1]
            turn = abs(math.atan2(math.sin(pose[2] - last[2]), math.cos(pose[2] - last[2])))
            if math.dist(pose[:2], last[:2]) < _PLACE_STEP[0] and turn < _PLACE_STEP[1]:
                return
        self.place_frames.append((t, pose, rgb))


def _close(a: tuple[float, float, float], b: tuple[float, float, float]) -> bool:
    turn = abs(math.atan2(math.sin(a[2] - b[2]), math.cos(a[2] - b[2])))
    return math.dist(a[:2], b[:2]) <= _STILL[0] and turn <= _STILL[1]


def read_answers(lines: list[str]) -> tuple[str, ...]:
    """The answers of an answers script: one a line, ``#`` comments and blank lines skipped."""
    return tuple(s for s in (line.strip() for line in lines) if s and not s.startswith("#"))


def resolve_answers(world: Path, answers: tuple[str, ...]) -> list[tuple[str, str] | None]:
    """Each answer as (category phrase, ontology class), or None for "no" (skip it).

    Raises:
        IngestError: an answer that is not a categorization, or names no class.
    """
    from semmap.cli_tag import _taxonomy, categorization_of

    out: list[tuple[str, str] | None] = []
    tax = None
    for k, text in enumerate(answers, start=1):
        if text.lower() in ("no", "skip", "-"):
            out.append(None)
            continue
        try:
            category = categorization_of(text)
        except SemmapError as exc:
            raise IngestError(f"answer {k} ({text!r}): {exc}") from None
        tax = tax or _taxonomy(world)
        cls = tax.resolve_class(category)
        if cls is None:
            raise IngestError(f"answer {k} ({text!r}): the taxonomy has no class for {category!r}: add one with "
                              "`semmap ontology add-class NAME --parent PARENT`")
        out.append((category, cls))
    return out


def _tag_pointings(kb: Any, world: Path, sm: Any, cam: _Camera, opts: IngestOptions,
                   report: IngestReport) -> Any:
    """Each pointing with an answer becomes an object of ``sm`` (returned, extended)."""
    from mapping.build import add_object
    from mapping.tags import ObjectTag
    from perception.camera import PerceptionError, Pose2D
    from perception.pose import estimate_pose
    from perception.segment import segment_surface
    from perception.signature import category_phrase, unique_name
    from semmap.cli_tag import _taxonomy, name_taken

    answers = resolve_answers(world, opts.answers or ())
    if not cam.pointings:
        if answers:
            report.notes.append(f"{len(answers)} answers but no laser dot in the frames")
        return sm
    tax = _taxonomy(world)
    for k, p in enumerate(cam.pointings):
        when = f"{opts.rgb_topic} at {p.time - report.start:.1f} s"
        if k >= len(answers):
            report.notes.append(f"the dot {when}: no answer left in the answers script, not tagged")
            continue
        if answers[k] is None:
            report.notes.append(f"the dot {when}: skipped (answer {k + 1} is {opts.answers[k]!r})")
            continue
        category, cls = answers[k]
        det = cam._detector(p.rgb.shape, p.backgrounds)
        result = det.detect(p.rgb, p.depth)
        size = tax.class_size(cls)
        try:
            seg = segment_surface(p.depth, (result.dot.u, result.dot.v), det.camera, size=size,
                                  up=tuple(cam.mount.up_in_optical()))
            pose = estimate_pose(seg, cam.mount, Pose2D(*p.pose), size)
        except PerceptionError as exc:
            raise IngestError(f"the dot {when}: {exc}") from None
        name = unique_name(cls, lambda n: name_taken(kb, n) or n in sm.tags.names())
        if size is None:
            w, h = (max(0.05, float(v)) for v in seg.extent)
            size = (w, 0.05, h)
        label = category_phrase(category)
        tag = ObjectTag(name=name, type=cls, x=float(pose.x), y=float(pose.y), theta=float(pose.theta),
                        size=tuple(float(v) for v in size), label=label)
        try:
            sm = add_object(sm, tag).map
        except SemmapError as exc:
            raise IngestError(f"the dot {when}: {exc}") from None
        report.tagged.append(name)
        report.added.append(f"object {name} ({cls}, {label!r}) at ({pose.x:.2f}, {pose.y:.2f}, {pose.theta:.2f})")
    if len(answers) > len(cam.pointings):
        report.notes.append(f"{len(answers) - len(cam.pointings)} answers left over: fewer pointings than answers")
    return sm


# ----- the whole job ---------------------------------------------------------------------

def _roles(opts: IngestOptions) -> list[Role]:
    """The topics to read; the map, the camera's and those the user named must be there."""
    named = opts.explicit
    roles = [] if opts.map_file is not None else [Role("map", opts.map_topic, MAP_TYPE, True, opts.map_topic in named)]
    roles += [Role("scan", opts.scan_topic, SCAN_TYPE, opts.scan_topic in named, opts.scan_topic in named),
             Role("odom", opts.odom_topic, ODOM_TYPE, opts.odom_topic in named, opts.odom_topic in named)]
    roles += [Role(name, topic, (IMAGE_TYPE, COMPRESSED_TYPE), True) for name, topic in (("rgb", opts.rgb_topic),
                                                                                         ("depth", opts.depth_topic)) if topic]
    return roles


def world_tags(world: Path):
    from mapping.tags import Tags, load_tags
    from semmap.cli_mapping import _known_types

    path = world / "tags.yaml"
    if path.is_file():
        return load_tags(path, _known_types(world)), path.read_text(encoding="utf-8")
    return Tags((), (), str(path)), None


def ingest(kb: Any, bag: str | Path, opts: IngestOptions = IngestOptions(),
           progress: Callable[[str, float], None] | None = None) -> IngestReport:
    """Build the open world ``kb`` from a bag (see the module docstring).

    Everything is read, checked and built first; only then is the world written (map,
    tags, facts, ``trajectory.csv``, ``robot_pose/1``).  The places pipeline, when asked,
    runs last, on the frames written to ``WORLD/places-trajectory``.

    Raises:
        IngestError: the bag, a topic or a message cannot be used.
        MapError: the world's tags do not fit the bag's map.
    """
    from kb.terms import Var, term
    from mapping.build import build_world_map
    from perception.trajectory import write_poses
    from semmap.cli_mapping import write_world_map

    report_progress = progress or (lambda stage, frac: None)
    world = Path(kb.path)
    bag = Path(bag)
    resolve_answers(world, opts.answers or ())  # a bad answer is said before the bag is read
    reader, kind = open_bag(bag)
    report = IngestReport(bag, kind)
    try:
        report.start, report.end = reader.start_time * 1e-9, reader.end_time * 1e-9
        use, report.notes, report.topics = check_topics(reader, _roles(opts), bag)
        if opts.places and "rgb" not in use:
            raise IngestError("--places needs the colour frames: name them with --rgb-topic")
        report_progress("reading the bag", 0.0)
        contents = read_bag(reader, use, bag, report_progress)
        map_source = _map_file(contents, opts, report) if opts.map_file is not None else use["map"][0].topic
        if contents.map is None:
            raise IngestError(f"{bag}: no message on {map_source}")
        traj = trajectory_of(contents, opts.base_frame, report.notes)
        if traj is None:
            report.notes.append(f"no odometry and no {contents.map_frame} -> {opts.base_frame} in /tf: no trajectory")
        report.tracks = _people(contents, contents.map, traj, opts, report_progress)
        cam = _Camera(opts, traj)
        if "rgb" in use:
            report_progress("camera frames", 0.6)
            for t, rgb, depth in rgbd_pairs(reader, use["rgb"], use.get("depth", []), report.start):
                cam.add(t, rgb, depth)
    except reader_errors() as exc:
        raise IngestError(f"{bag}: cannot read a message ({' '.join(str(exc).split())[:200]})") from None
    finally:
        reader.close()
    tags, tags_text = world_tags(world)
    report_progress("building the map", 0.7)
    sm = build_world_map(contents.map, tags,
                         progress=lambda s, f: report_progress(f"building the map: {s}", 0.7 + 0.2 * f))
    n_before = len(report.added)
    sm = _tag_pointings(kb, world, sm, cam, opts, report)
    if len(report.added) > n_before:
        tags_text = None  # the tags now hold the new objects
    if opts.places:
        _check_places(world, opts)
    report_progress("writing the world", 0.9)
    n = write_world_map(kb, sm, tags_text)
    m = sm.map
    when = f" at {contents.map_time - report.start:.1f} s" if opts.map_file is None else ""
    report.added.insert(0, f"map {m.width} x {m.height} at {m.resolution:.3f} m ({map_source}{when}): "
                           f"{len(sm.tags.areas)} areas, "
                           f"{len(sm.tags.objects)} objects, {len(sm.cells.cells)} cells, "
                           f"{sm.topology.number_of_nodes()} topological nodes, {n} facts")
    if traj is not None and len(traj):
        write_poses(world / "trajectory.csv", traj.times - report.start, traj.poses)
        last = tuple(round(float(v), 4) for v in traj.poses[-1])
        with kb.transaction():
            kb.retract_all(term("robot_pose", Var("_")))
            kb.assert_(term("robot_pose", term("pose", *last)))
        kb.save()
        report.added.append(f"trajectory {len(traj)} poses, {traj.length:.1f} m -> {world / 'trajectory.csv'}; "
                            f"robot_pose({last[0]}, {last[1]}, {last[2]})")
    report.added.append(f"{len(report.tracks)} person tracks in {len(contents.scans)} scans")
    if opts.places:
        report.added.append(_run_places(kb, world, cam, report, report_progress))
    return report


def _map_file(contents: BagContents, opts: IngestOptions, report: IngestReport) -> str:
    """Put the map file of ``--map`` (map_server's YAML) into ``contents``; its name."""
    from mapping.occupancy import load_map

    contents.map = load_map(opts.map_file)
    contents.map_time = report.start
    report.notes.append(f"the map is {opts.map_file} (--map), not a topic of the bag")
    return str(opts.map_file)


def _check_places(world: Path, opts: IngestOptions) -> None:
    from semmap.cli_places import MODEL_FILE
    if opts.places_train is None and not (world / MODEL_FILE).is_file():
        raise IngestError(f"--places: no place model in {world}: pass --places-train LABELLED_TRAJECTORY "
                          "(see `semmap places build --help`)")


def _run_places(kb: Any, world: Path, cam: _Camera, report: IngestReport,
                progress: Callable[[str, float], None]) -> str:
    """The places pipeline on the kept frames (the world is closed meanwhile: the
    command opens it itself)."""
    import argparse
    import io
    from contextlib import redirect_stdout

    from perception.trajectory import write_frames
    from semmap.cli_places import cmd_build, register

    if not cam.place_frames:
        raise IngestError(f"--places: no colour frame on {cam.opts.rgb_topic}")
    progress("places", 0.95)
    folder = world / "places-trajectory"
    if folder.exists():
        import shutil
        shutil.rmtree(folder)
    write_frames(folder, [t - report.start for t, _, _ in cam.place_frames], [p for _, p, _ in cam.place_frames],
                 (img for _, _, img in cam.place_frames))
    parser = argparse.ArgumentParser(prog="semmap")
    register(parser.add_subparsers())
    argv = ["places", "-w", str(world), "build", str(folder)]
    args = parser.parse_args(argv + (["--train", str(cam.opts.places_train)] if cam.opts.places_train else []))
    kb.close()
    out = io.StringIO()
    with redirect_stdout(out):
        cmd_build(args)
    return f"places from {len(cam.place_frames)} frames -> {folder}: " + out.getvalue().splitlines()[0]
