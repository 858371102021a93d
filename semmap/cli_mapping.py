"""``semmap build`` and ``semmap render``, and building a world from a bundled example.

``semmap build -w W MAP.yaml TAGS.yaml`` loads and checks everything first (a bad map or
tag is a one-line error and the world stays as it was), builds the semantic map, then
writes into the world folder ``map.yaml`` + ``map.pgm``, ``tags.yaml``, ``cellmap.json``,
``topology.graphml``, ``rooms.png`` (16-bit, same size and row order as the map image,
each pixel the 1-based index of its area, 0 = none) and ``rooms.json``
(``{"1": "phdRoom", ...}``), and replaces the world's mapping facts in one transaction.

``semmap render -w W [--out DIR] [--route FROM TO]`` draws the world's semantic map.
"""

from __future__ import annotations

import argparse
import json
import os
import shutil
from pathlib import Path
from typing import TYPE_CHECKING

from kb.store import WorldKB
from kb.terms import Var, term
from semmap.cli_common import add_world_option, open_world, world_path

if TYPE_CHECKING:
    from mapping.build import SemanticMap, Update

# The mapping part (cv2, numpy, scipy, networkx) is imported by the functions that use
# it, not here: `semmap query` and `semmap --help` build this module's parsers too.

__all__ = ["register", "init_example", "write_world_map", "update_world_map", "load_world_map",
           "EXAMPLES_DIR", "ARTEFACTS"]

EXAMPLES_DIR = Path(__file__).resolve().parent / "examples"
"""Where the bundled examples live: package data (``semmap/examples/office`` with ``frames/``, ``.../home``)."""

ARTEFACTS = ("map.pgm", "map.png", "map.bmp", "map.jpg", "map.jpeg", "map.tif", "map.tiff",
             "map.yaml", "tags.yaml", "cellmap.json", "topology.graphml", "rooms.png",
             "rooms.json")
"""The files a build writes into the world folder (the map's image keeps its own format:
one of the ``map.*`` names); the image before the yaml that names it."""


def _stage(sm: SemanticMap, tags_text: str, staging: Path) -> None:
    """Write every artefact of ``sm`` into ``staging``."""
    import cv2
    import numpy as np
    from mapping.cellmap import cell_map_json
    from mapping.occupancy import MapError, save_map
    from mapping.topology import write_graphml

    save_map(sm.map, staging / "map.yaml", image_name="map.pgm")  # keeps the original image
    (staging / "tags.yaml").write_text(tags_text, encoding="utf-8")
    (staging / "cellmap.json").write_text(cell_map_json(sm.cells, sm.map), encoding="utf-8")
    write_graphml(sm.topology, staging / "topology.graphml")
    labels = sm.rooms.labels
    if len(sm.rooms.names) > 65535:
        raise MapError(f"rooms.png: {len(sm.rooms.names)} areas do not fit a 16-bit image")
    if not cv2.imwrite(str(staging / "rooms.png"), labels.astype(np.uint16)):
        raise MapError(f"cannot write {staging / 'rooms.png'}")
    (staging / "rooms.json").write_text(
        json.dumps({str(i + 1): n for i, n in enumerate(sm.rooms.names)}, indent=1), encoding="utf-8")


def write_world_map(kb, sm: SemanticMap, tags_text: str | None = None) -> int:
    """Store a built semantic map in an open world: artefacts and facts, as one step.

    The artefacts are written to a staging folder inside the world first; the facts
    replace the world's mapping facts in one transaction whose journal record also
    publishes the staged files (:meth:`kb.store.WorldKB.transaction`): a crash before
    it leaves the world as it was, one after it is finished when the world next opens.
    Then the snapshot is saved.

    Args:
        kb: the open :class:`kb.store.WorldKB`.
        sm: the semantic map.
        tags_text: the text for ``tags.yaml`` (default: the tags written out).

    Returns:
        The number of facts asserted.
    """
    from mapping.facts import store_world_map
    from mapping.tags import dump_tags

    world = Path(kb.path)
    staging = kb.staging_folder("build")
    try:
        _stage(sm, tags_text if tags_text is not None else dump_tags(sm.tags), staging)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    with kb.transaction(publish=staging):  # removes the folder when it fails
        n = store_world_map(kb, sm)
        n += _type_areas(kb, world, sm)
    kb.save()
    return n


def _type_areas(kb, world: Path, sm: SemanticMap) -> int:
    """``instance_of(Area, Class)`` for each area whose label (or name) names an ontology
    class ("phd room" -> PhdRoom, "lab" -> Laboratory), so areas take part in isa/2,
    property/3 and SPARQL like objects do.  Areas no class names stay untyped."""
    if not (world / "domain.owl").exists():
        return 0
    try:
        from ontology.taxonomy import load_world_taxonomy
    except ImportError:
        return 0
    tax = load_world_taxonomy(world)
    n = 0
    for area in sm.tags.areas:
        label = getattr(area, "label", None)
        cls = (tax.resolve_class(label) if label else None) or tax.resolve_class(area.name)
        kb.retract_all(term("instance_of", area.name, Var("_")))
        if cls:
            kb.assert_(term("instance_of", area.name, cls))
            n += 1
    return n


def update_world_map(kb, update: Update) -> None:
    """Apply an incremental update (:func:`mapping.build.add_object` / ``add_area``) to an
    open world: its facts in one transaction, then ``tags.yaml`` and the derived files."""
    from mapping.facts import apply_update
    from mapping.tags import dump_tags

    staging = kb.staging_folder("update")
    try:
        _stage(update.map, dump_tags(update.map.tags), staging)
        for name in ("map.yaml", "map.pgm"):  # the map itself does not change
            (staging / name).unlink(missing_ok=True)
    except BaseException:
        shutil.rmtree(staging, ignore_errors=True)
        raise
    with kb.transaction(publish=staging):  # inside an open transaction: published with it
        apply_update(kb, update)


def load_world_map(world: Path, known_types=None, progress=None) -> SemanticMap:
    """Rebuild the semantic map of a built world from its ``map.yaml`` and ``tags.yaml``.

    Raises:
        MapError: the world has not been built (no map or tags in it).
    """
    from mapping.build import build_world_map
    from mapping.occupancy import MapError, load_map
    from mapping.tags import load_tags

    for name in ("map.yaml", "tags.yaml"):
        if not (world / name).is_file():
            raise MapError(f"{world} has no {name}: build it first with "
                           f"`semmap build -w {world} MAP.yaml TAGS.yaml`")
    return build_world_map(load_map(world / "map.yaml"), load_tags(world / "tags.yaml", known_types),
                           progress=progress)


def _known_types(world: Path):
    """The ontology's class names for tag validation, once the world has a taxonomy."""
    try:
        from ontology.taxonomy import load_world_taxonomy  # type: ignore
    except ImportError:
        return None
    if not (world / "domain.owl").exists():
        return None
    try:
        tax = load_world_taxonomy(world)
        classes = getattr(tax, "classes", None)
        names = classes() if callable(classes) else classes
        return set(names) if names else None
    except Exception:  # the ontology part reports its own errors on its own commands
        return None


def cmd_build(args: argparse.Namespace) -> int:
    from mapping.build import build_world_map, terminal_progress
    from mapping.occupancy import load_map
    from mapping.tags import load_tags

    world = world_path(args)
    m = load_map(args.map)
    created = _create_missing_world(world)
    try:
        tags_path = Path(args.tags)
        tags = load_tags(tags_path, _known_types(world) if world.is_dir() else None)
        tags_text = tags_path.read_text(encoding="utf-8")
        with open_world(args) as kb:  # a locked world is said before the map is built
            sm = build_world_map(m, tags, robot_radius=args.robot_radius, progress=terminal_progress())
            n = write_world_map(kb, sm, tags_text)
    except BaseException:
        if created:  # the folder did not exist: leave none behind
            shutil.rmtree(world, ignore_errors=True)
        raise
    if created:
        print(f"created world {world} (there was none; `semmap init -w {world}` does the same)")
    _print_build(world, sm, n, as_json=args.json)
    return 0


def _print_build(world: Path, sm: SemanticMap, n_facts: int, *, as_json: bool) -> None:
    """The build's warnings on stderr, then its summary line (or, with ``--json``, the
    whole report as one JSON document) on stdout.  Empty areas are not counted."""
    import sys

    report = sm.report
    for w in report.warnings:
        print(f"warning: {w.message}", file=sys.stderr)
    empty = len(report.areas) - report.non_empty
    if as_json:
        doc = {"world": str(world), **report.to_json(), "objects": len(sm.tags.objects),
               "cells": len(sm.cells.cells), "topological_nodes": sm.topology.number_of_nodes(),
               "facts": n_facts}
        print(json.dumps(doc, ensure_ascii=False))
        return
    print(f"built {world}: {report.non_empty} areas{f' ({empty} empty)' if empty else ''}, "
          f"{len(sm.tags.objects)} objects, {len(sm.cells.cells)} cells "
          f"({sm.grid.x_min:.2f} x {sm.grid.y_min:.2f} m minimum), "
          f"{sm.topology.number_of_nodes()} topological nodes, {n_facts} facts"
          f"{_count(len(report.warnings), 'warning') if report.warnings else ''}")


def _count(n: int, word: str) -> str:
    return f", {n} {word}{'' if n == 1 else 's'}"


def _create_missing_world(world: Path) -> bool:
    """Make ``world`` a new, empty world with its copy of the taxonomy when there is no
    folder there; True when it did."""
    if world.exists():
        return False
    with WorldKB.open(world, create=True) as kb:
        _sync_domain(kb, world)
        kb.save()
    return True


def _sync_domain(kb, world: Path) -> None:
    """Give the world its copy of the taxonomy and the domain facts (when the ontology part is there)."""
    try:
        from ontology.bridge import sync_domain  # type: ignore
        from ontology.taxonomy import load_world_taxonomy  # type: ignore
    except ImportError:
        return
    sync_domain(kb, load_world_taxonomy(world))


def _target(text: str):
    parts = text.split(",")
    if len(parts) in (2, 3):
        try:
            return tuple(float(p) for p in parts)
        except ValueError:
            pass
    return text


def cmd_render(args: argparse.Namespace) -> int:
    from mapping.build import terminal_progress
    from mapping.occupancy import MapError
    from mapping.planning import plan_route
    from mapping.render import render

    world = world_path(args)
    if not world.is_dir():
        raise MapError(f"no world at {world}: create one with `semmap init -w {world}`")
    sm = load_world_map(world, _known_types(world), progress=terminal_progress(label="render"))
    route = plan_route(sm, _target(args.route[0]), _target(args.route[1])) if args.route else None
    out = Path(args.out) if args.out else world / "render"
    for p in render(sm, out, route):
        print(p)
    if route is not None:
        for k, w in enumerate(route.waypoints):
            x, y, th = w.pose
            print(f"{k}: {w.behaviour} -> {w.name} ({x:.2f}, {y:.2f}, {th:.2f})")
        print(f"length {route.length:.2f} m")
    return 0


def init_example(world_path: str | os.PathLike, name: str) -> None:
    """Make ``world_path`` a world built from the bundled example ``name`` (office|home).

    Raises:
        MapError: an unknown example.
    """
    from mapping.build import build_world_map
    from mapping.occupancy import MapError, load_map
    from mapping.tags import load_tags

    src = EXAMPLES_DIR / name
    if not (src / "tags.yaml").is_file():
        known = sorted(p.name for p in EXAMPLES_DIR.iterdir() if (p / "tags.yaml").is_file()) \
            if EXAMPLES_DIR.is_dir() else []
        raise MapError(f"unknown example {name!r} (known: {', '.join(known) or 'none installed'})")

    world = Path(world_path)
    with WorldKB.open(world, create=True) as kb:
        _sync_domain(kb, world)
        tags = load_tags(src / "tags.yaml", _known_types(world))
        sm = build_world_map(load_map(src / "map.yaml"), tags)
        write_world_map(kb, sm, (src / "tags.yaml").read_text(encoding="utf-8"))
    for extra in ("scene.yaml", "README.md"):
        if (src / extra).is_file():
            shutil.copyfile(src / extra, world / extra)


def register(subparsers) -> None:
    """Add ``build`` and ``render`` to the ``semmap`` command line."""
    p = subparsers.add_parser("build", help="metric map + tags -> cells, rooms, topology, facts")
    add_world_option(p)
    p.add_argument("map", metavar="MAP.yaml", help="a ROS map_server map (yaml + pgm/png)")
    p.add_argument("tags", metavar="TAGS.yaml", help="the area and object tags")
    p.add_argument("--robot-radius", type=float, default=0.2, metavar="M",
                   help="robot radius in metres for free space (default 0.2)")
    p.add_argument("--json", action="store_true",
                   help="print the build report (areas with their m², warnings) as JSON")
    p.set_defaults(func=cmd_build)

    p = subparsers.add_parser("render", help="draw the semantic map (PNGs)")
    add_world_option(p)
    p.add_argument("--out", metavar="DIR", help="folder for the PNGs (default: WORLD/render)")
    p.add_argument("--route", nargs=2, metavar=("FROM", "TO"),
                   help="also draw the route between two areas, objects or X,Y points")
    p.set_defaults(func=cmd_render)
