"""``semmap places``: place recognition and the augmented navigation graph (paper 001).

``semmap places -w W build TRAJECTORY`` recognises every frame of a trajectory
(see :func:`perception.trajectory.read_trajectory` for the format), builds the
TM, LSTM, TAM and ANG, and writes into the world:

* ``places_model.npz`` the place recogniser (vocabulary + SVMs; arrays only),
  when it was trained by this command;
* ``places_graph.npz`` the TM, LSTM and TAM (so ``route`` and later builds reuse them);
* ``places_map.npz`` the free-space mask the picture is drawn over;
* ``places.png`` the Fig.-7-like picture;
* the facts ``place/2``, ``place_vertex/3``, ``place_transition/3``, ``label/2``.

``--generate`` first makes a tour (and a labelled training tour) from the world's map
and areas, or from ``--map`` and ``--rooms`` images, and renders its frames in memory;
with ``--keep-frames`` they are also written as trajectories into TRAJECTORY and
``TRAJECTORY/train`` (otherwise nothing is written there).  ``--paper-only`` builds the
ANG with paper 001's rules alone (``PlaceGraphParams(paper_only=True)``).  When the
world has a built map with door tags, their door lines (paper 000's semantic map) go to
the ``door_split`` rule (places cut where the robot crossed a tagged door).  Each stage
prints one line on stderr (a running frame count as well on a terminal).
``semmap places -w W route FROM TO`` prints the go-to plan.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path
from typing import TYPE_CHECKING

from kb.terms import Var, term
from semmap.cli_common import add_world_option, open_world, print_json, world_path

if TYPE_CHECKING:
    import numpy as np

    from perception.places import PlaceModel
    from sim.placesynth import FloorPlan

# The places part (cv2, numpy, scipy, scikit-learn) is imported by the commands that use
# it, not here: `semmap query` and `semmap --help` build this module's parsers too.

__all__ = ["register", "cmd_build", "cmd_route", "area_categories", "MODEL_FILE", "GRAPH_FILE", "MAP_FILE",
           "PICTURE_FILE", "METHODS", "GRAPH_DEFAULTS"]

MODEL_FILE = "places_model.npz"
GRAPH_FILE = "places_graph.npz"
MAP_FILE = "places_map.npz"
PICTURE_FILE = "places.png"

METHODS = ("neural-gas", "kmeans")
"""The values of :class:`perception.places.VocabularyMethod`, for ``--method``; the first
is the default."""

GRAPH_DEFAULTS = {"t_delta": 1.0, "t_lstm": 0.15, "window": 9, "burst_travel": 0.0}

STEP_DEFAULT = 0.2
"""Metres between generated frames (the training tour: twice that, with more wandering)."""
"""The defaults of the :class:`mapping.placegraph.PlaceGraphParams` fields that ``places
build`` takes as options.

Both are written out so that building the parser does not load the places part (a test
keeps them equal to what they mirror)."""


def register(subparsers) -> None:
    """Add ``places build`` and ``places route`` to the ``semmap`` command line."""
    p = subparsers.add_parser("places", help="place recognition and the augmented navigation graph (paper 001)")
    add_world_option(p)
    sub = p.add_subparsers(dest="places_command", metavar="build|route", required=True)

    b = sub.add_parser("build", help="frames along a trajectory -> places, ANG and place facts")
    _world_again(b)
    b.add_argument("trajectory", metavar="TRAJECTORY", help="a folder with trajectory.csv (t,x,y,theta,image[,room,label]) and its images")
    b.add_argument("--generate", action="store_true", help="first make TRAJECTORY (and TRAJECTORY/train) from the world's map or --map/--rooms")
    b.add_argument("--map", metavar="PNG", help="with --generate: a plain floor-plan image (255 free)")
    b.add_argument("--rooms", metavar="PNG", help="with --generate and --map: the same plan with every doorway closed by a black line")
    b.add_argument("--resolution", type=float, default=0.05, metavar="M", help="metres per pixel of --map (default 0.05)")
    b.add_argument("--categories", metavar="A,B,...", help="place categories (default: corridor,office,...): --map rooms draw from them (the first goes to the hub room); a world area gets its nearest class among them (phdRoom is an Office: office)")
    b.add_argument("--step", type=float, default=STEP_DEFAULT, metavar="M", help=f"with --generate: metres between frames (default {STEP_DEFAULT:g})")
    b.add_argument("--keep-frames", action="store_true", help="with --generate: also write the frames (TRAJECTORY and TRAJECTORY/train); without it nothing is written there")
    b.add_argument("--paper-only", action="store_true", help="paper 001's rules alone: every extra partitioning rule off (docs/places.md)")
    b.add_argument("--size", default="640x480", metavar="WxH", help="with --generate: frame size (default 640x480)")
    b.add_argument("--seed", type=int, default=0, help="with --generate: random seed (default 0)")
    b.add_argument("--train", metavar="TRAJECTORY", help="a labelled trajectory (label column) to train the recogniser on")
    b.add_argument("--words", type=int, default=100, metavar="N", help="vocabulary size N_Q (default 100)")
    b.add_argument("--method", choices=METHODS, default=METHODS[0], help="vocabulary learning (default neural-gas, as paper 001)")
    b.add_argument("--C", type=float, default=100.0, dest="svm_c", help="SVM penalty (default 100, as paper 001)")
    b.add_argument("--t-lstm", type=float, default=GRAPH_DEFAULTS["t_lstm"], metavar="D", help=f"LSTM histogram threshold (default {GRAPH_DEFAULTS['t_lstm']})")
    b.add_argument("--window", type=int, default=GRAPH_DEFAULTS["window"], metavar="W", help=f"label vote window, odd (default {GRAPH_DEFAULTS['window']})")
    b.add_argument("--t-delta", type=float, default=GRAPH_DEFAULTS["t_delta"], metavar="M", help="topological map spacing (default 1 m)")
    b.add_argument("--burst-travel", type=float, default=GRAPH_DEFAULTS["burst_travel"], metavar="M",
                   help=f"a place crossed once in passing in under M metres is a misrecognition burst (default {GRAPH_DEFAULTS['burst_travel']:g}; 0: off)")
    b.set_defaults(func=cmd_build)

    r = sub.add_parser("route", help="the go-to plan between two places")
    _world_again(r)
    r.add_argument("start", metavar="FROM", help="a place name (office1) or its words ('office 1')")
    r.add_argument("goal", metavar="TO", help="a place name or its words")
    r.add_argument("--json", action="store_true", help="print one JSON object")
    r.add_argument("--picture", metavar="PNG", help="also draw the route (Fig. 7 style) into this file")
    r.add_argument("--verbose", action="store_true", help="also print the LSTM vertex path (a line per vertex)")
    r.set_defaults(func=cmd_route)


def _world_again(parser: argparse.ArgumentParser) -> None:
    # `semmap places -w W build` is the documented form; `semmap places build -w W` works too.
    # SUPPRESS keeps the sub-command's default from overwriting the one given before it.
    parser.add_argument("-w", "--world", default=argparse.SUPPRESS, metavar="DIR", help="the world folder (default: ./world)")


# ---------------------------------------------------------------------- build


def _size(text: str) -> tuple[int, int]:
    from perception.places import PlaceError

    try:
        w, h = (int(v) for v in text.lower().split("x"))
    except ValueError:
        raise PlaceError(f"--size must be WIDTHxHEIGHT, e.g. 640x480, got {text!r}") from None
    if w < 32 or h < 32:
        raise PlaceError(f"--size must be at least 32x32, got {text!r}")
    return w, h


def area_categories(kb, areas: list[str], categories: list[str]) -> dict[str, str]:
    """The place category of each area: its nearest class (``isa/2``) that is a category.

    ``phdRoom`` is a ``PhdRoom``, which is an ``Office``: with the default
    categories its category is ``office``.  An area none of whose classes is
    a category keeps its own name without trailing digits.
    """
    wanted = {c.lower(): c for c in categories}
    out = {}
    for area in areas:
        for answer in kb.query(term("isa", area, Var("C"))):  # nearest class first
            cls = answer["C"]
            if isinstance(cls, str) and cls.lower() in wanted:
                out[area] = wanted[cls.lower()]
                break
    return out


def _plan(args: argparse.Namespace, world: Path, kb=None) -> FloorPlan:
    from perception.places import PlaceError
    from sim.placesynth import DEFAULT_CATEGORIES, floor_plan_from_images, floor_plan_from_rooms

    cats = [c.strip() for c in args.categories.split(",") if c.strip()] if args.categories else list(DEFAULT_CATEGORIES)
    if args.map:
        if not args.rooms:
            raise PlaceError("--map needs --rooms (the plan with every doorway closed by a black line)")
        return floor_plan_from_images(args.map, args.rooms, args.resolution, cats, seed=args.seed)
    if not (world / "map.yaml").is_file() or not (world / "tags.yaml").is_file():
        raise PlaceError(f"{world} has no built map (map.yaml + tags.yaml): run `semmap build` first or pass --map and --rooms")
    from semmap.cli_mapping import load_world_map

    sm = load_world_map(world)
    names = list(sm.rooms.names)
    by_class = area_categories(kb, names, cats) if kb is not None else {}
    return floor_plan_from_rooms(sm.map.free, sm.rooms.labels, names, sm.map.resolution, sm.map.origin[:2], by_class)


def _world_door_lines(world: Path) -> tuple:
    """The door lines of the world's built map (its door tags in ``tags.yaml``), as segments;
    none when unbuilt.  Only the tags are read: the lines need no rebuild of the map."""
    if not (world / "map.yaml").is_file() or not (world / "tags.yaml").is_file():
        return ()
    from mapping.build import door_lines_of
    from mapping.tags import load_tags

    return tuple((d.p0, d.p1) for d in door_lines_of(load_tags(world / "tags.yaml")))


class _Frames:
    """A run of frames: poses, labels (or None) and the frame of each index, from disk or rendered."""

    def __init__(self, poses, labels, frame, where: str):
        self.poses, self.labels, self.frame, self.where = poses, labels, frame, where

    def __len__(self) -> int:
        return len(self.poses)

    @classmethod
    def read(cls, path: str | Path) -> "_Frames":
        from sim.placesynth import read_trajectory

        traj = read_trajectory(path)
        return cls(traj.poses, traj.labels, traj.image, str(traj.folder / "trajectory.csv"))

    @classmethod
    def rendered(cls, tour, renderer) -> "_Frames":
        labels = tuple(renderer.plan.categories[int(r)] for r in tour.rooms)
        return cls(tour.poses, labels, lambda i: renderer.render(tour.poses[i], int(tour.rooms[i]), frame_index=i), "the generated tour")


def _generate(args: argparse.Namespace, world: Path, out: Path, kb=None) -> tuple[FloorPlan, _Frames, _Frames]:
    """The tour and the training tour of ``--generate`` (written into ``out`` with ``--keep-frames``)."""
    from perception.places import PlaceError
    from sim.placesynth import SceneRenderer, plan_tour, write_trajectory

    if args.keep_frames and out.exists() and any(out.iterdir()):
        raise PlaceError(f"{out} already exists and is not empty: --generate --keep-frames writes a new trajectory there")
    size = _size(args.size)
    plan = _plan(args, world, kb)
    tour = plan_tour(plan, step=args.step, seed=args.seed)
    # Rooms are short detours off the corridor: more wandering in each gives every category its share.
    train = plan_tour(plan, step=args.step * 2, seed=args.seed + 1, wander=5)
    _stage(f"generated a {len(tour)}-frame tour through {len(plan.room_ids)} rooms and a {len(train)}-frame training tour"
           + (f" (frames into {out})" if args.keep_frames else " (frames in memory; --keep-frames writes them)"))
    test_r = SceneRenderer(plan, size, seed=args.seed, world_seed=args.seed)
    train_r = SceneRenderer(plan, size, seed=args.seed + 1, world_seed=args.seed)
    if args.keep_frames:
        write_trajectory(out, tour, test_r)
        write_trajectory(out / "train", train, train_r)
        return plan, _Frames.read(out), _Frames.read(out / "train")
    return plan, _Frames.rendered(tour, test_r), _Frames.rendered(train, train_r)


def _train(frames: _Frames, args: argparse.Namespace) -> PlaceModel:
    from perception.places import PlaceError, PlaceModel, SiftExtractor, VocabularyMethod

    if frames.labels is None:
        raise PlaceError(f"{frames.where}: a training trajectory needs a label column (the true place category of each frame)")
    _stage(f"training the place recogniser on {len(frames)} frames ({args.method}, N_Q={args.words}, C={args.svm_c:g})")
    images = (frames.frame(i) for i in _counted(len(frames), "training frame"))
    return PlaceModel.train(images, frames.labels, n_words=args.words, method=VocabularyMethod(args.method), C=args.svm_c, extractor=SiftExtractor())


def _counted(n: int, what: str):
    """0 .. n-1, with a running count on stderr when it is a terminal."""
    t0 = time.monotonic()
    tty = sys.stderr.isatty()
    for i in range(n):
        if tty and (i % 50 == 0 or i == n - 1):
            print(f"\rplaces: {what} {i + 1}/{n} ({time.monotonic() - t0:.0f} s)", end="", file=sys.stderr)
        yield i
    if tty:
        print(file=sys.stderr)


def cmd_build(args: argparse.Namespace) -> int:
    """``semmap places build``: see the module docstring."""
    import numpy as np
    from mapping.placefacts import store_places
    from mapping.placegraph import PlaceGraphBuilder, PlaceGraphParams
    from mapping.placerender import render_places, save_places_picture
    from perception.places import PlaceError, PlaceModel

    world = world_path(args)
    kb = open_world(args)
    t_start = time.monotonic()
    try:
        # The world's doors, unless the frames come from another plan (--map) or the paper alone is asked for.
        doors = () if args.paper_only or (args.generate and args.map) else _world_door_lines(world)
        params = PlaceGraphParams(t_delta=args.t_delta, t_lstm=args.t_lstm, window=args.window, burst_travel=args.burst_travel,
                                  door_lines=doors, paper_only=args.paper_only)
        traj_path = Path(args.trajectory)
        plan, generated_train = None, None
        if args.generate:
            plan, traj, generated_train = _generate(args, world, traj_path, kb)
        else:
            traj = _Frames.read(traj_path)
        model, trained = None, False
        if args.train:
            model, trained = _train(_Frames.read(args.train), args), True
        elif (world / MODEL_FILE).is_file():
            model = PlaceModel.load(world / MODEL_FILE)
        elif generated_train is not None:
            model, trained = _train(generated_train, args), True
        else:
            raise PlaceError(f"no place model in {world}: pass --train LABELLED_TRAJECTORY (or --generate to make one)")
        _stage(f"recognising {len(traj)} frames and building the TM, LSTM and TAM ({time.monotonic() - t_start:.0f} s so far)")
        builder = PlaceGraphBuilder(model.classes, params)
        for i in _counted(len(traj), "frame"):
            rec = model.recognise(traj.frame(i))
            builder.add(traj.poses[i], rec.histogram, rec.margins)
        builder.flush()
        _stage(f"recalling the ANG from {len(builder.vertices)} LSTM vertices" + (" (paper-only rules)" if args.paper_only else "")
               + (f" (door_split: places cut at the {len(doors)} door lines of the world's map)" if doors else ""))
        ang = builder.ang()
        if not ang.places:
            raise PlaceError(f"{traj_path}: no place found along the trajectory")
        free, res, origin = _background(plan, world, traj.poses)
        current = ang.nearest_place(*traj.poses[-1][:2]).name
        picture = render_places(ang, free, res, origin, current=current)
        # Everything is computed: now write, each file beside its final name first.
        staged = []
        if trained:
            staged.append((model.save(world / (MODEL_FILE + ".new.npz")), world / MODEL_FILE))
        staged.append((builder.save(world / (GRAPH_FILE + ".new.npz")), world / GRAPH_FILE))
        tmp_map = world / (MAP_FILE + ".new.npz")
        np.savez_compressed(tmp_map, free=np.packbits(free, axis=None), shape=np.asarray(free.shape), resolution=np.float64(res), origin=np.asarray(origin, float))
        staged.append((tmp_map, world / MAP_FILE))
        staged.append((save_places_picture(world / (PICTURE_FILE + ".new.png"), picture), world / PICTURE_FILE))
        try:
            n = store_places(kb, ang)
        except BaseException:
            for tmp, _ in staged:
                tmp.unlink(missing_ok=True)
            raise
        for tmp, final in staged:
            tmp.replace(final)
        kb.save()
    finally:
        kb.close()
    print(f"{len(traj)} frames, {len(builder.topological_map)} topological vertices, {len(builder.vertices)} LSTM vertices, {len(ang.places)} places, {len(ang.transitions)} transitions ({n} facts)")
    for p in ang.places:
        links = ", ".join(f"{b} {e:.2g}" for (a, b), e in sorted(ang.transitions.items()) if a == p.name)
        print(f"  {p.name:16s} {len(p.vertices):4d} vertices  -> {links or '-'}")
    print(f"current place: {current}; picture: {world / PICTURE_FILE} ({time.monotonic() - t_start:.0f} s)")
    return 0


def _background(plan: FloorPlan | None, world: Path, poses: np.ndarray) -> tuple[np.ndarray, float, tuple[float, float]]:
    import numpy as np

    if plan is not None:
        return plan.free, plan.resolution, plan.origin
    if (world / "map.yaml").is_file():
        from mapping.occupancy import load_map

        m = load_map(world / "map.yaml")
        return np.asarray(m.free, bool), float(m.resolution), (float(m.origin[0]), float(m.origin[1]))
    # No map: a blank sheet around the trajectory.
    res = 0.05
    lo = poses[:, :2].min(axis=0) - 1.0
    hi = poses[:, :2].max(axis=0) + 1.0
    shape = (int((hi[1] - lo[1]) / res) + 1, int((hi[0] - lo[0]) / res) + 1)
    return np.ones(shape, bool), res, (float(lo[0]), float(lo[1]))


# ---------------------------------------------------------------------- route


def cmd_route(args: argparse.Namespace) -> int:
    """``semmap places route FROM TO``: the places to pass and the LSTM vertices to drive through."""
    from mapping.placegraph import PlaceGraphBuilder
    from mapping.placerender import render_places, save_places_picture

    world = world_path(args)
    open_world(args, readonly=True).close()  # a missing world is the usual one-line error
    builder = PlaceGraphBuilder.load(world / GRAPH_FILE)
    ang = builder.ang()
    route = ang.route(args.start, args.goal)
    if args.picture:
        free, res, origin = _load_background(world)
        save_places_picture(args.picture, render_places(ang, free, res, origin, current=route.places[0], route=route))
    if args.json:
        print_json({"places": list(route.places), "vertices": list(route.vertices), "poses": [list(p) for p in route.poses], "length": round(route.length, 3), "cost": round(route.cost, 3)})
    else:
        print(" > ".join(route.places) + f"   ({route.length:.1f} m through {len(route.vertices)} LSTM vertices)")
        for k, place in enumerate(route.places, 1):
            print(f"  {k}. {place}")
        for v, (x, y) in zip(route.vertices, route.poses) if args.verbose else ():
            print(f"  {ang.place_of_vertex(v).name:16s} vertex {v:4d}  x={x:.2f} y={y:.2f}")
    return 0


def _load_background(world: Path) -> tuple[np.ndarray, float, tuple[float, float]]:
    import numpy as np
    from perception.places import PlaceError

    path = world / MAP_FILE
    if not path.is_file():
        raise PlaceError(f"{path}: missing; run `semmap places build` again")
    with np.load(path, allow_pickle=False) as z:
        shape = tuple(int(v) for v in z["shape"])
        free = np.unpackbits(z["free"], count=shape[0] * shape[1]).reshape(shape).astype(bool)
        return free, float(z["resolution"]), (float(z["origin"][0]), float(z["origin"][1]))


def _stage(text: str) -> None:
    """One line of progress on stderr, terminal or not."""
    print(f"places: {text}", file=sys.stderr, flush=True)
