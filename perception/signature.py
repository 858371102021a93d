"""The instance signature of a tagged object (paper 000, III-B and IV).

When the user points the laser at an object and says "this is the emergency
door", the robot builds an instance signature: a unique name
(``emergencyDoor1``), the object's class in the taxonomy (``EmergencyDoor``),
its pose (x, y, theta) in the map frame, its size and its properties
(inherited from the class).  Once the user confirms, it becomes world facts.

Examples:
    >>> lower_camel("EmergencyDoor")
    'emergencyDoor'
    >>> unique_name("EmergencyDoor", lambda n: n == "emergencyDoor1")
    'emergencyDoor2'
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field
from typing import Any, Callable

from kb.terms import Compound, pair, term

from perception.camera import PerceptionError

__all__ = ["InstanceSignature", "lower_camel", "unique_name", "category_phrase"]

_ARTICLES = ("the ", "a ", "an ", "this ", "that ", "my ", "our ")


def lower_camel(cls: str) -> str:
    """The lowerCamelCase symbol stem of an UpperCamelCase class name."""
    if not cls or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", cls):
        raise PerceptionError(f"not a class name: {cls!r} (letters and digits, starting with a letter)")
    return cls[0].lower() + cls[1:]


def unique_name(cls: str, taken: Callable[[str], bool], limit: int = 100000) -> str:
    """The class in lowerCamelCase plus the first integer (from 1) that ``taken`` refuses."""
    stem = lower_camel(cls)
    for i in range(1, limit + 1):
        name = f"{stem}{i}"
        if not taken(name):
            return name
    raise PerceptionError(f"no free name {stem}1..{stem}{limit}")


def category_phrase(text: str) -> str:
    """The category span without its leading article ("the emergency door" -> "emergency door")."""
    phrase = " ".join(str(text).split()).strip()
    low = phrase.lower()
    for art in _ARTICLES:
        if low.startswith(art):
            return phrase[len(art):].strip()
    return phrase


@dataclass(frozen=True)
class InstanceSignature:
    """A new object instance, ready to be told to the world.

    Attributes:
        name: unique Prolog symbol (``emergencyDoor1``).
        cls: its class in the taxonomy (``EmergencyDoor``).
        label: the phrase the user said for it ("emergency door").
        x, y, theta: pose in the map frame (m, rad); theta: where its tagged surface faces.
        size: (width, depth, height) in metres: the class's, else the measured one.
        size_source: ``"class"`` (from the taxonomy) or ``"measured"`` (from the segment).
        properties: the class's properties (inherited), for display; the world's
            ``property/3`` inherits them from the taxonomy itself.
        area: the area it is in, when the cell map knows.
    """

    name: str
    cls: str
    label: str
    x: float
    y: float
    theta: float
    size: tuple[float, float, float]
    size_source: str = "class"
    properties: dict[str, Any] = field(default_factory=dict, compare=False)
    area: str | None = None

    def __post_init__(self) -> None:
        for key in ("x", "y", "theta"):
            if not math.isfinite(getattr(self, key)):
                raise PerceptionError(f"signature {key} must be finite, got {getattr(self, key)}")
        if len(self.size) != 3 or not all(s > 0 for s in self.size):
            raise PerceptionError(f"signature size must be three positive numbers, got {self.size}")

    def facts(self) -> list[Compound]:
        """The world facts: object/3, instance_of/2, label/2 and in_area/2 when known."""
        props = [pair("size", term("size", *(float(s) for s in self.size)))]
        out = [term("object", self.name, term("pose", float(self.x), float(self.y), float(self.theta)), props),
               term("instance_of", self.name, self.cls)]
        if self.label:
            out.append(term("label", self.name, self.label))
        if self.area:
            out.append(term("in_area", self.name, self.area))
        return out

    def to_json(self) -> dict[str, Any]:
        """A JSON-ready dict (properties rendered as text where not plain values)."""
        def plain(v: Any) -> Any:
            if isinstance(v, (str, int, float, bool)) or v is None:
                return v
            if isinstance(v, (list, tuple)):
                return [plain(a) for a in v]
            return str(v)
        return {"name": self.name, "class": self.cls, "label": self.label,
                "pose": {"x": round(self.x, 4), "y": round(self.y, 4), "theta": round(self.theta, 4)},
                "size": [round(s, 4) for s in self.size], "size_source": self.size_source,
                "properties": {k: plain(v) for k, v in self.properties.items()}, "area": self.area}

    def describe(self) -> str:
        """Several lines for a user."""
        w, d, h = self.size
        lines = [f"name:       {self.name}",
                 f"class:      {self.cls}",
                 f"label:      {self.label}",
                 f"pose:       x={self.x:.3f} m  y={self.y:.3f} m  theta={self.theta:.3f} rad "
                 f"({math.degrees(self.theta):.1f} deg)",
                 f"size:       {w:.2f} x {d:.2f} x {h:.2f} m ({self.size_source})",
                 f"area:       {self.area or '(unknown)'}"]
        if self.properties:
            lines.append("properties: " + ", ".join(f"{k}={_show(v)}" for k, v in sorted(self.properties.items())))
        return "\n".join(lines)


def _show(v: Any) -> str:
    if isinstance(v, float):
        return f"{v:g}"
    if isinstance(v, (list, tuple)):
        return "(" + ", ".join(_show(a) for a in v) + ")"
    return str(v)
