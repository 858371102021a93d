"""``semmap tag``: tag the object under the laser dot with what the user says it is.

    semmap tag -w W --rgb F --depth F --pose X,Y,THETA [--background F ...] [--yes]
               "this is the emergency door"

The sentence must be a categorization ("this is the emergency door"); the dot
is found in the RGB-D frame (with the background frames as the model of the
scene without it), the object's surface is grown from the dot, bounded by the
size the taxonomy gives for its class, and its pose comes from the surface
normal.  The instance signature is printed; on confirmation (``--yes``, or
"y" on the terminal) it is added to the world in one transaction.  No dot,
a sentence that is not a categorization, or a class the taxonomy does not
know: one line on stderr, exit status 2, nothing added.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path
from typing import TYPE_CHECKING, Any

from kb.terms import Var, term
from semmap.cli_common import add_world_option, open_world, print_json, warn, world_path

if TYPE_CHECKING:
    from perception.camera import CameraIntrinsics, CameraMount
    from perception.dot import DotResult
    from perception.pose import ObjectPose
    from perception.signature import InstanceSignature

# The perception part (cv2, numpy) is imported by the functions that use it, not here:
# `semmap query` and `semmap --help` build this module's parser too.

__all__ = ["register", "cmd_tag", "categorization_of", "build_signature", "add_signature_to_world",
           "name_taken", "area_at", "CAMERA_HEIGHT"]

CAMERA_HEIGHT = 1.0
"""The default of ``--camera-height`` (m): :class:`perception.camera.CameraMount`'s ``z``,
written out so that building the parser does not load the perception part (a test keeps
the two equal)."""


def register(subparsers: Any) -> None:
    """Add the ``tag`` sub-command."""
    p = subparsers.add_parser(
        "tag", help="tag the object under the laser dot: semmap tag --rgb F --depth F --pose X,Y,TH \"this is the ...\"",
        description="Detect the laser dot in an RGB-D frame, build the instance signature of the "
                    "object the sentence names, print it and, once confirmed, add it to the world.")
    add_world_option(p)
    p.add_argument("--rgb", required=True, metavar="FILE", help="colour frame with the dot (PNG/JPEG)")
    p.add_argument("--depth", required=True, metavar="FILE",
                   help="registered depth: 16-bit PNG in mm (0 = none) or float metres (TIFF, .npy)")
    p.add_argument("--pose", required=True, metavar="X,Y,THETA",
                   help="robot pose in the map frame when the frame was taken (m, m, rad)")
    p.add_argument("--background", action="append", default=[], metavar="FILE",
                   help="a colour frame of the same view before the dot appeared (repeat; 3-5 recommended)")
    p.add_argument("--yes", action="store_true", help="add the object without asking")
    p.add_argument("--json", action="store_true", help="print the signature as JSON")
    p.add_argument("--camera-height", type=float, default=CAMERA_HEIGHT, metavar="M",
                   help="height of the camera above the floor (default %(default)s m)")
    p.add_argument("--camera-tilt", type=float, default=0.0, metavar="RAD",
                   help="camera tilt, positive looking down (default 0 rad)")
    p.add_argument("--camera-x", type=float, default=0.0, metavar="M",
                   help="camera forward offset from the robot's centre (default 0 m)")
    p.add_argument("text", help='the categorization, e.g. "this is the emergency door"')
    p.set_defaults(func=cmd_tag)


def categorization_of(text: str) -> str:
    """The CATEGORY span of a categorization sentence.

    Raises:
        PerceptionError: the sentence parses, but not as a categorization.
        grammars.frames.ParseError: no grammar accepts it.
    """
    from grammars.frames import FrameName
    from grammars.parser import parse
    from perception.camera import PerceptionError
    frames = parse(text, context="categorization")
    for f in frames:
        if f.name is FrameName.CATEGORIZATION and f.get("CATEGORY"):
            return f.get("CATEGORY")
    got = ", ".join(f.name.value for f in frames) or "nothing"
    raise PerceptionError(f"{text!r} is not a categorization (understood as {got}): "
                          "say what the object is, e.g. 'this is the emergency door'")


def name_taken(kb: Any, name: str) -> bool:
    """True when the world already uses ``name`` for something."""
    return any(kb.ask(g) for g in (term("object", name, Var("_"), Var("_")), term("instance_of", name, Var("_")),
                                   term("label", name, Var("_")), term("area", name)))


def area_at(kb: Any, x: float, y: float) -> str | None:
    """The area of the cell holding (x, y), from the world's cell map; None when unknown."""
    goal = term("cell", Var("_Id"), term("box", Var("X0"), Var("Y0"), Var("X1"), Var("Y1")), Var("A"),
                Var("_O"), Var("_D"))
    for ans in kb.query(goal):
        x0, y0, x1, y1 = (float(ans[k]) for k in ("X0", "Y0", "X1", "Y1"))
        if min(x0, x1) <= x <= max(x0, x1) and min(y0, y1) <= y <= max(y0, y1):
            area = ans["A"]
            if isinstance(area, str) and area:
                return area
    return None


def _taxonomy(world: Path):
    from ontology.taxonomy import load_taxonomy
    # read the world's copy without creating one: tagging must not touch the world until confirmed
    owl = world / "domain.owl"
    return load_taxonomy(owl if owl.exists() else None)


def build_signature(*, cls: str, label: str, pose: ObjectPose, size: tuple[float, float, float] | None,
                    measured: tuple[float, float], properties: dict, name: str,
                    area: str | None) -> InstanceSignature:
    """The signature of a tagged object; without a class size, the measured one (depth 0.05 m)."""
    from perception.signature import InstanceSignature

    if size is not None:
        return InstanceSignature(name=name, cls=cls, label=label, x=pose.x, y=pose.y, theta=pose.theta,
                                 size=tuple(float(s) for s in size), size_source="class",
                                 properties=properties, area=area)
    w, h = (max(0.05, float(m)) for m in measured)
    return InstanceSignature(name=name, cls=cls, label=label, x=pose.x, y=pose.y, theta=pose.theta,
                             size=(w, 0.05, h), size_source="measured", properties=properties, area=area)


def add_signature_to_world(kb: Any, world: Path, signature: InstanceSignature) -> None:
    """Tell the world about a new object: its facts, in one transaction.

    This is the one place where a tagged object enters the world.  In a built
    world (``map.yaml`` and ``tags.yaml`` present) the object also enters the
    cell map incrementally (``mapping.build.add_object``: only the cells its
    footprint touches change), with its approach pose, and ``tags.yaml`` and the
    derived files are rewritten; otherwise only the signature's facts are told.
    """
    world = Path(world)
    if (world / "map.yaml").is_file() and (world / "tags.yaml").is_file():
        from mapping.build import add_object
        from mapping.tags import ObjectTag
        from semmap.cli_mapping import load_world_map, update_world_map

        sm = load_world_map(world)
        tag = ObjectTag(name=signature.name, type=signature.cls, x=float(signature.x), y=float(signature.y),
                        theta=float(signature.theta), size=tuple(float(v) for v in signature.size),
                        label=signature.label)
        update_world_map(kb, add_object(sm, tag))
        return
    with kb.transaction():
        for fact in signature.facts():
            kb.assert_(fact)


def _detect(args: argparse.Namespace, camera_mount: CameraMount) -> tuple[DotResult, Any, CameraIntrinsics]:
    from perception.camera import KINECT_V1, PerceptionError, load_depth, load_rgb
    from perception.dot import BackgroundModel, DotConfig, DotDetector

    rgb = load_rgb(args.rgb)
    depth = load_depth(args.depth)
    if rgb.shape[:2] != depth.shape:
        raise PerceptionError(f"{args.rgb} is {rgb.shape[1]}x{rgb.shape[0]} but {args.depth} is "
                              f"{depth.shape[1]}x{depth.shape[0]}: the depth must be registered to the colour frame")
    h, w = depth.shape
    camera = KINECT_V1 if (w, h) == (KINECT_V1.width, KINECT_V1.height) else KINECT_V1.scaled(w, h)
    config = DotConfig()
    background = None
    if args.background:
        frames = []
        for f in args.background:
            img = load_rgb(f)
            if img.shape != rgb.shape:
                raise PerceptionError(f"background {f} is {img.shape[1]}x{img.shape[0]}, "
                                      f"the frame is {w}x{h}: use frames of the same view")
            frames.append(img)
        background = BackgroundModel.build(frames, config)
    else:
        warn("no --background frames: windows and lamps that look like the dot are only "
             "filtered by height and range")
    det = DotDetector(camera=camera, mount=camera_mount, config=config, background=background)
    return det.detect(rgb, depth), depth, camera


def cmd_tag(args: argparse.Namespace) -> int:
    """The ``tag`` handler (see the module docstring)."""
    from perception.camera import CameraMount, PerceptionError, parse_pose
    from perception.pose import estimate_pose
    from perception.segment import segment_surface
    from perception.signature import category_phrase, unique_name

    robot = parse_pose(args.pose)
    mount = CameraMount(x=args.camera_x, z=args.camera_height, pitch=args.camera_tilt)
    if not args.camera_height > 0:
        raise PerceptionError(f"--camera-height must be > 0 m, got {args.camera_height}")
    category = categorization_of(args.text)
    world = world_path(args)
    kb = open_world(args)
    try:
        tax = _taxonomy(world)
        cls = tax.resolve_class(category)
        if cls is None:
            raise PerceptionError(f"the taxonomy has no class for {category!r}: add one with "
                                  f"`semmap ontology add-class NAME --parent PARENT`")
        result, depth, camera = _detect(args, mount)
        if result.dot is None:
            raise PerceptionError(result.message())
        if not args.background and result.candidates > 1:
            # without the scene before the dot, a lamp or a window is as good a dot as the dot
            raise PerceptionError(f"{result.candidates} dot-coloured spots in {args.rgb} and no --background "
                                  "frames to tell the laser dot from lights and windows: give 3-5 "
                                  "--background frames of the same view without the dot")
        size = tax.class_size(cls)
        seg = segment_surface(depth, (result.dot.u, result.dot.v), camera, size=size,
                              up=tuple(mount.up_in_optical()))
        pose = estimate_pose(seg, mount, robot, size)
        name = unique_name(cls, lambda n: name_taken(kb, n))
        sig = build_signature(cls=cls, label=category_phrase(category), pose=pose, size=size,
                              measured=seg.extent, properties=tax.properties(cls), name=name,
                              area=area_at(kb, pose.x, pose.y))
        if args.json:
            print_json({"signature": sig.to_json(), "dot": {"u": result.dot.u, "v": result.dot.v,
                                                           "range": result.dot.range}})
        else:
            print(result.message())
            print(sig.describe())
        if not (args.yes or _confirm(sig.name)):
            print(f"not added: {sig.name}", file=sys.stderr)
            return 0
        add_signature_to_world(kb, world, sig)
        if not args.json:
            print(f"added {sig.name} to the world")
        return 0
    finally:
        kb.close()


def _confirm(name: str) -> bool:
    if not sys.stdin or sys.stdin.closed:
        return False
    print(f"add {name} to the world? [y/N] ", end="", flush=True, file=sys.stderr)
    answer = sys.stdin.readline().strip().lower()
    return answer in ("y", "yes")
