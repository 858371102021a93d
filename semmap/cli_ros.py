"""``semmap ingest`` (a recorded bag -> the world) and ``semmap ros`` (the live ROS 1 node).

    semmap ingest -w W BAG [--map-topic /map | --map MAP_YAML] [--scan-topic /scan] [--odom-topic /odom]
                  [--rgb-topic T --depth-topic T --answers FILE] [--places [--places-train DIR]]
    semmap ros    -w W [--rate HZ]

See :mod:`semmap.ros.ingest` and :mod:`semmap.ros.node`; docs/ros.md has the details.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from semmap.cli_common import add_world_option, open_world, print_json

# rosbags, rospy and the parts are imported when a command runs, not here: `semmap
# --help` builds these parsers too.

__all__ = ["register", "cmd_ingest", "cmd_ros"]

_DEFAULTS = {"map_topic": "/map", "scan_topic": "/scan", "odom_topic": "/odom"}


def register(subparsers) -> None:
    """Add ``ingest`` and ``ros`` to the ``semmap`` command line."""
    p = subparsers.add_parser("ingest", help="build the world from a recorded ROS bag (ROS 1 .bag, ROS 2 .db3/.mcap)")
    add_world_option(p)
    p.add_argument("bag", metavar="BAG", help="a ROS 1 .bag file, or a ROS 2 bag folder (or its .db3/.mcap file)")
    p.add_argument("--map-topic", metavar="T", help="nav_msgs/OccupancyGrid topic (default /map); its last message is the map")
    p.add_argument("--map", metavar="MAP_YAML", help="use this map_server map (map_saver's YAML) instead of a map "
                                                  "topic: for bags recorded without /map")
    p.add_argument("--scan-topic", metavar="T", help="sensor_msgs/LaserScan topic for person detection (default /scan)")
    p.add_argument("--odom-topic", metavar="T", help="nav_msgs/Odometry topic for the trajectory (default /odom)")
    p.add_argument("--rgb-topic", metavar="T", help="sensor_msgs/Image colour frames (laser-dot tagging, --places)")
    p.add_argument("--depth-topic", metavar="T", help="sensor_msgs/Image depth registered to the colour (16UC1 mm or 32FC1 m)")
    p.add_argument("--answers", metavar="FILE", help="what each pointed object is, one line a pointing "
                                                    "(\"this is the emergency door\"; \"no\" skips one)")
    p.add_argument("--places", action="store_true", help="run the places pipeline on the colour frames along the trajectory")
    p.add_argument("--places-train", metavar="DIR", help="with --places: a labelled trajectory to train the place model on "
                                                         "(default: the world's places_model.npz)")
    p.add_argument("--base-frame", default="base_link", metavar="F", help="the robot's base frame in /tf (default base_link)")
    p.add_argument("--camera-height", type=float, default=1.0, metavar="M", help="camera height above the floor (default 1.0 m)")
    p.add_argument("--camera-tilt", type=float, default=0.0, metavar="RAD", help="camera tilt, positive looking down (default 0)")
    p.add_argument("--camera-x", type=float, default=0.0, metavar="M", help="camera forward offset from the base (default 0 m)")
    p.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    p.set_defaults(func=cmd_ingest)

    p = subparsers.add_parser("ros", help="the live ROS 1 node: /map in, /semmap/command in, markers and goals out")
    add_world_option(p)
    p.add_argument("--name", default="semmap", metavar="NODE", help="the node's name (default semmap)")
    p.set_defaults(func=cmd_ros)


def _options(args: argparse.Namespace):
    from semmap.ros.bag import IngestError
    from semmap.ros.ingest import IngestOptions, read_answers

    given = {k: getattr(args, k) for k in _DEFAULTS if getattr(args, k)}
    topics = {**_DEFAULTS, **given}
    if args.depth_topic and not args.rgb_topic:
        raise IngestError("--depth-topic goes with --rgb-topic (the colour frames it is registered to)")
    if args.answers and not args.depth_topic:
        raise IngestError("--answers needs --rgb-topic and --depth-topic (the frames the dot is in)")
    if args.depth_topic and not args.answers:
        raise IngestError("--rgb-topic with --depth-topic tags pointed objects: give --answers FILE, "
                          "what each one is, a line each")
    answers = None
    if args.answers:
        try:
            answers = read_answers(Path(args.answers).read_text(encoding="utf-8").splitlines())
        except (OSError, UnicodeDecodeError) as exc:
            raise IngestError(f"--answers {args.answers}: cannot read it ({exc.__class__.__name__})") from None
    if args.map and args.map_topic:
        raise IngestError("--map and --map-topic: give one (the map file, or the topic the map is on)")
    if args.map and not Path(args.map).is_file():
        raise IngestError(f"--map {args.map}: no such file (a map_server YAML, as map_saver writes it)")
    if args.places_train and not args.places:
        raise IngestError("--places-train goes with --places")
    return IngestOptions(explicit=frozenset(given.values()), rgb_topic=args.rgb_topic, depth_topic=args.depth_topic,
                         answers=answers, places=args.places, map_file=Path(args.map) if args.map else None,
                         places_train=Path(args.places_train) if args.places_train else None,
                         base_frame=args.base_frame, camera_height=args.camera_height,
                         camera_tilt=args.camera_tilt, camera_x=args.camera_x, **topics)


def cmd_ingest(args: argparse.Namespace) -> int:
    """The ``ingest`` handler (see :mod:`semmap.ros.ingest`)."""
    from semmap.ros.ingest import StageProgress, ingest

    opts = _options(args)
    progress = StageProgress()
    with open_world(args) as kb:
        report = ingest(kb, args.bag, opts, progress)
    progress.done()
    if args.json:
        print_json(report.to_json())
    else:
        print("\n".join(report.lines()))
    return 0


def cmd_ros(args: argparse.Namespace) -> int:
    """The ``ros`` handler: runs the node until ROS shuts it down (Ctrl-C)."""
    from semmap.ros.node import run_node

    return run_node(Path(args.world), name=args.name, log=sys.stderr)
