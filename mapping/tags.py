"""Area and object tags: the user's annotations of a metric map (``tags.yaml``).

The format::

    areas:   [{name: phdRoom, label: phd room, x: 3.2, y: 4.1}]      # label, theta optional
    objects: [{name: door1, type: Door, x: 5.0, y: 2.0, theta: 1.57,
               size: [0.9, 0.1, 2.1], properties: {color: brown}}]   # size: w, d, h (m)

Coordinates are metres in the map frame (REP-103).  An object's ``theta`` is the
direction its front faces (its outward normal); its width runs across that direction,
its depth along it.  ``label`` (optional, both kinds) is the phrase users say.

Validation happens in two steps: :func:`parse_tags` checks the document alone (keys,
types, names, duplicates, known classes); :func:`check_tags_on_map` checks it against a
map (every tag on the map; an area tag on a free pixel, where a robot could stand).
"""

from __future__ import annotations

import math
import os
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable, Mapping

import yaml

from mapping.occupancy import MapError, OccupancyMap

__all__ = [
    "AreaTag",
    "ObjectTag",
    "Tags",
    "load_tags",
    "parse_tags",
    "check_tags_on_map",
    "dump_tags",
    "words",
]

_NAME_RE = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
_TYPE_RE = re.compile(r"[A-Z][A-Za-z0-9]*")
_AREA_KEYS = {"name", "label", "x", "y", "theta"}
_OBJECT_KEYS = {"name", "type", "label", "x", "y", "theta", "size", "properties"}
_RESERVED_PROPERTIES = {"size"}


@dataclass(frozen=True)
class AreaTag:
    """An area named by the user where the robot stood.

    Attributes:
        name: the area's symbol (``phdRoom``).
        x: metres, map frame.
        y: metres, map frame.
        theta: heading of the robot when tagging (radians), 0 when not given.
        label: the phrase users say (``phd room``); ``None``: words of the name.
    """

    name: str
    x: float
    y: float
    theta: float = 0.0
    label: str | None = None

    @property
    def phrase(self) -> str:
        """The phrase for this area: its label, else the words of its name."""
        return self.label if self.label else words(self.name)


@dataclass(frozen=True)
class ObjectTag:
    """An object's instance signature as tagged on the map.

    Attributes:
        name: unique symbol (``door1``).
        type: its class, UpperCamelCase (``Door``).
        x: centre, metres, map frame.
        y: centre, metres, map frame.
        theta: direction its front faces (radians, counter-clockwise from x).
        size: (width, depth, height) in metres; width across ``theta``.
        properties: attribute -> value (atom text, number or boolean).
        label: the unique phrase users say for this one object, if any.
    """

    name: str
    type: str
    x: float
    y: float
    theta: float
    size: tuple[float, float, float]
    properties: tuple[tuple[str, Any], ...] = ()
    label: str | None = None

    @property
    def props(self) -> dict[str, Any]:
        """The properties as a dict."""
        return dict(self.properties)

    @property
    def class_phrase(self) -> str:
        """The words of the class name: ``CoffeeMachine`` -> ``coffee machine``."""
        return words(self.type)

    @property
    def is_door(self) -> bool:
        """Whether the Room Map Builder draws a wall line across it (paper 000: its name
        contains "door", any case), so ``emergencyDoor1`` and ``door2`` are doors."""
        return "door" in self.name.lower()


@dataclass(frozen=True)
class Tags:
    """All tags of one map.

    Attributes:
        areas: area tags in file order (the i-th is area index i + 1).
        objects: object tags in file order.
        source: where they were read from (for messages).
    """

    areas: tuple[AreaTag, ...] = ()
    objects: tuple[ObjectTag, ...] = ()
    source: str = field(default="tags", compare=False)

    def area(self, name: str) -> AreaTag | None:
        """The area tag called ``name``, or None."""
        return next((a for a in self.areas if a.name == name), None)

    def object(self, name: str) -> ObjectTag | None:
        """The object tag called ``name``, or None."""
        return next((o for o in self.objects if o.name == name), None)

    def names(self) -> set[str]:
        """Every symbol the tags define."""
        return {a.name for a in self.areas} | {o.name for o in self.objects}

    def with_object(self, obj: ObjectTag) -> "Tags":
        """These tags plus ``obj`` (a new name) or with ``obj`` replacing its namesake."""
        others = tuple(o for o in self.objects if o.name != obj.name)
        if obj.name in {a.name for a in self.areas}:
            raise MapError(f"{self.source}: {obj.name!r} is already an area name")
        if len(others) == len(self.objects):
            return Tags(self.areas, self.objects + (obj,), self.source)
        return Tags(self.areas, tuple(obj if o.name == obj.name else o for o in self.objects),
                    self.source)

    def with_area(self, area: AreaTag) -> "Tags":
        """These tags plus a new area tag."""
        if area.name in self.names():
            raise MapError(f"{self.source}: name {area.name!r} is already used")
        return Tags(self.areas + (area,), self.objects, self.source)


def words(name: str) -> str:
    """The words of a camelCase or UpperCamelCase symbol, lower case.

    Examples:
        >>> words("CoffeeMachine")
        'coffee machine'
        >>> words("phdRoom")
        'phd room'
        >>> words("door1")
        'door 1'
    """
    text = re.sub(r"(?<=[a-z0-9])(?=[A-Z])|(?<=[A-Za-z])(?=[0-9])|(?<=[A-Z])(?=[A-Z][a-z])", " ",
                  name.replace("_", " "))
    return " ".join(text.lower().split())


# ---------------------------------------------------------------------------- parsing
def _number(v: Any, where: str) -> float:
    if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v):
        raise MapError(f"{where} must be a finite number, got {v!r}")
    return float(v)


def _name(v: Any, where: str) -> str:
    if not isinstance(v, str) or not _NAME_RE.fullmatch(v):
        raise MapError(f"{where} must be a symbol (letters, digits, _; e.g. phdRoom), got {v!r}")
    return v


def _label(v: Any, where: str) -> str | None:
    if v is None:
        return None
    if not isinstance(v, str) or not v.strip():
        raise MapError(f"{where} must be non-empty text, got {v!r}")
    return " ".join(v.split())


def _check_keys(item: Any, allowed: set[str], required: Iterable[str], where: str) -> Mapping:
    if not isinstance(item, Mapping):
        raise MapError(f"{where} must be a mapping with keys {', '.join(sorted(allowed))}, "
                       f"got {item!r}")
    unknown = sorted(str(k) for k in item if k not in allowed)
    if unknown:
        raise MapError(f"{where}: unknown key {unknown[0]!r} (known: {', '.join(sorted(allowed))})")
    for key in required:
        if key not in item:
            raise MapError(f"{where}: missing key {key!r}")
    return item


def _area(item: Any, where: str) -> AreaTag:
    item = _check_keys(item, _AREA_KEYS, ("name", "x", "y"), where)
    name = _name(item["name"], f"{where}.name")
    where = f"{where} ({name})"
    return AreaTag(name=name, x=_number(item["x"], f"{where}.x"), y=_number(item["y"], f"{where}.y"),
                   theta=_number(item.get("theta", 0.0), f"{where}.theta"),
                   label=_label(item.get("label"), f"{where}.label"))


def _property_value(v: Any, where: str) -> Any:
    if isinstance(v, bool):
        return v
    if isinstance(v, (int, float)):
        if not math.isfinite(v):
            raise MapError(f"{where} must be finite, got {v!r}")
        return v
    if isinstance(v, str) and v.strip():
        return v
    raise MapError(f"{where} must be text, a number or true/false, got {v!r}")


def _object(item: Any, where: str, known_types: set[str] | None) -> ObjectTag:
    item = _check_keys(item, _OBJECT_KEYS, ("name", "type", "x", "y", "size"), where)
    name = _name(item["name"], f"{where}.name")
    where = f"{where} ({name})"
    otype = item["type"]
    if not isinstance(otype, str) or not _TYPE_RE.fullmatch(otype):
        raise MapError(f"{where}.type must be an UpperCamelCase class name (e.g. CoffeeMachine), "
                       f"got {otype!r}")
    if known_types is not None and otype not in known_types:
        raise MapError(f"{where}.type: unknown class {otype!r} (not in the ontology; add it with "
                       f"'semmap ontology add-class {otype} --parent ...')")
    size = item["size"]
    if not isinstance(size, (list, tuple)) or len(size) != 3:
        raise MapError(f"{where}.size must be [width, depth, height] in metres, got {size!r}")
    dims = tuple(_number(s, f"{where}.size") for s in size)
    if min(dims) <= 0:
        raise MapError(f"{where}.size must be 3 numbers > 0, got {list(size)!r}")
    props = item.get("properties") or {}
    if not isinstance(props, Mapping):
        raise MapError(f"{where}.properties must be a mapping key: value, got {props!r}")
    clean = []
    for key, value in props.items():
        if not isinstance(key, str) or not _NAME_RE.fullmatch(key):
            raise MapError(f"{where}.properties: key must be a symbol, got {key!r}")
        if key in _RESERVED_PROPERTIES:
            raise MapError(f"{where}.properties.{key}: reserved, give it as the object's own key")
        clean.append((key, _property_value(value, f"{where}.properties.{key}")))
    return ObjectTag(name=name, type=otype, x=_number(item["x"], f"{where}.x"),
                     y=_number(item["y"], f"{where}.y"),
                     theta=_number(item.get("theta", 0.0), f"{where}.theta"),
                     size=dims, properties=tuple(clean), label=_label(item.get("label"), f"{where}.label"))


def parse_tags(doc: Any, source: str = "tags", known_types: Iterable[str] | None = None) -> Tags:
    """Validate a tags document (already read from YAML) and build :class:`Tags`.

    Args:
        doc: ``{"areas": [...], "objects": [...]}``; either list may be absent.
        source: the file name, for messages.
        known_types: when given (the ontology's classes), an object type outside it is an
            error.

    Raises:
        MapError: naming the file, the entry and the field at fault.
    """
    if doc is None:
        doc = {}
    if not isinstance(doc, Mapping):
        raise MapError(f"{source}: must be a mapping with 'areas' and 'objects', got {type(doc).__name__}")
    unknown = sorted(str(k) for k in doc if k not in ("areas", "objects"))
    if unknown:
        raise MapError(f"{source}: unknown key {unknown[0]!r} (known: areas, objects)")
    known = set(known_types) if known_types is not None else None
    lists = {}
    for key in ("areas", "objects"):
        value = doc.get(key) or []
        if not isinstance(value, list):
            raise MapError(f"{source}: {key} must be a list, got {type(value).__name__}")
        lists[key] = value
    areas = tuple(_area(a, f"{source}: areas[{i}]") for i, a in enumerate(lists["areas"]))
    objects = tuple(_object(o, f"{source}: objects[{i}]", known) for i, o in enumerate(lists["objects"]))
    seen: dict[str, str] = {}
    for kind, items in (("areas", areas), ("objects", objects)):
        for i, t in enumerate(items):
            if t.name in seen:
                raise MapError(f"{source}: {kind}[{i}]: name {t.name!r} is used twice "
                               f"(also in {seen[t.name]})")
            seen[t.name] = f"{kind}[{i}]"
    return Tags(areas=areas, objects=objects, source=source)


def load_tags(path: str | os.PathLike, known_types: Iterable[str] | None = None) -> Tags:
    """Read and validate a ``tags.yaml`` file (see :func:`parse_tags`).

    Raises:
        MapError: an unreadable file, bad YAML, or a bad entry (named in the message).
    """
    p = Path(path)
    try:
        text = p.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise MapError(f"{p}: cannot read the tags file ({exc.__class__.__name__}: {exc})") from None
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError as exc:
        raise MapError(f"{p}: not valid YAML ({' '.join(str(exc).split())})") from None
    return parse_tags(doc, str(p), known_types)


def check_tags_on_map(tags: Tags, m: OccupancyMap) -> None:
    """Check every tag against the map it annotates.

    Every tag must lie on the map; an area tag must be on a free pixel (where the robot
    stood).  Objects may sit in walls (doors, windows).

    Raises:
        MapError: naming the tag and what is wrong with its position.
    """
    for i, a in enumerate(tags.areas):
        where = f"{tags.source}: areas[{i}] ({a.name})"
        if not m.contains(a.x, a.y):
            raise MapError(f"{where}: x={a.x}, y={a.y} is off the map ({_extent(m)})")
        row, col = m.world_to_pixel(a.x, a.y)
        if not m.free[row, col]:
            what = "a wall" if m.occupied[row, col] else "unknown space"
            raise MapError(f"{where}: x={a.x}, y={a.y} is inside {what}; tag a free point of the area")
    for i, o in enumerate(tags.objects):
        if not m.contains(o.x, o.y):
            raise MapError(f"{tags.source}: objects[{i}] ({o.name}): x={o.x}, y={o.y} is off the map "
                           f"({_extent(m)})")


def _extent(m: OccupancyMap) -> str:
    ox, oy, _ = m.origin
    return (f"x in [{ox:.2f}, {ox + m.width * m.resolution:.2f}), "
            f"y in [{oy:.2f}, {oy + m.height * m.resolution:.2f})")


def dump_tags(tags: Tags) -> str:
    """The tags as ``tags.yaml`` text (reads back with :func:`parse_tags` to equal tags)."""
    areas = []
    for a in tags.areas:
        d: dict[str, Any] = {"name": a.name}
        if a.label:
            d["label"] = a.label
        d.update(x=a.x, y=a.y)
        if a.theta:
            d["theta"] = a.theta
        areas.append(d)
    objects = []
    for o in tags.objects:
        d = {"name": o.name, "type": o.type}
        if o.label:
            d["label"] = o.label
        d.update(x=o.x, y=o.y, theta=o.theta, size=list(o.size))
        if o.properties:
            d["properties"] = dict(o.properties)
        objects.append(d)
    return yaml.safe_dump({"areas": areas, "objects": objects}, sort_keys=False,
                          default_flow_style=None, width=100)
