"""The vocabulary of class properties: keys, their value types, their OWL form.

A class of the taxonomy carries *typical* values (a door can be opened, a
printer is usually in an office).  They are defaults that a world instance may
contradict, so they are OWL **annotation properties** on the class, not
``hasValue`` restrictions: OWL is monotonic, and a restriction would make "a
door of another colour" an inconsistency instead of an exception.

==================  ===========  ==========================================  =====================
key                 kind         Python value                                Prolog value
==================  ===========  ==========================================  =====================
``canBeOpened``     boolean      ``True`` / ``False``                        ``true`` / ``false``
``isPassage``       boolean      idem                                        idem
``movable``         boolean      idem                                        idem
``graspable``       boolean      idem                                        idem
``color``           atom         ``"red"`` (lowerCamelCase word)             ``red``
``size``            size         ``(w, d, h)`` metres, each > 0              ``size(W, D, H)``
``typicalLocation`` classes      ``("Office", "PrinterArea")`` (sorted)      one fact per class
==================  ===========  ==========================================  =====================

In ``domain.owl`` ``size`` is three annotations, ``width``, ``depth`` and
``height`` (``xsd:decimal``), so Protégé shows each number; ``typicalLocation``
points at class IRIs; booleans are ``xsd:boolean``; ``color`` is a string.
"""

from __future__ import annotations

import enum
import math
import re
from typing import Any

from ontology.errors import OntologyError
from kb.terms import Compound

__all__ = [
    "DOMAIN_IRI",
    "DOMAIN_NS",
    "SKOS_NS",
    "ValueKind",
    "PropertyKey",
    "SIZE_PARTS",
    "parse_key",
    "check_value",
    "parse_value",
    "value_to_prolog",
    "value_to_text",
    "value_to_json",
]

DOMAIN_IRI = "https://w3id.org/semmap/domain"
"""The IRI of the domain ontology."""

DOMAIN_NS = DOMAIN_IRI + "#"
"""Namespace of every class and property key (``sm:`` in SPARQL)."""

SKOS_NS = "http://www.w3.org/2004/02/skos/core#"

SIZE_PARTS = ("width", "depth", "height")
"""The three OWL annotations that together hold ``size`` (metres)."""

_ATOM_RE = re.compile(r"[a-z][A-Za-z0-9]*")
_CLASS_RE = re.compile(r"[A-Z][A-Za-z0-9]*")


class ValueKind(enum.Enum):
    """What a property key holds."""

    BOOLEAN = "boolean"
    """``True`` or ``False``; the Prolog atoms ``true`` / ``false``."""
    ATOM = "atom"
    """A lowerCamelCase word such as ``red`` or ``lightBlue``."""
    SIZE = "size"
    """Width, depth and height in metres, each a finite number > 0."""
    CLASSES = "classes"
    """One or more class names of the taxonomy (several values, several facts)."""


class PropertyKey(enum.Enum):
    """The closed set of class property keys (value = the Prolog key atom)."""

    CAN_BE_OPENED = "canBeOpened"
    """Has a door, lid or cover that can be opened (doors, fridges, boxes)."""
    IS_PASSAGE = "isPassage"
    """The robot can pass through it from one area to another (doors)."""
    MOVABLE = "movable"
    """Usually changes place in everyday life (so a mapped pose may go stale)."""
    GRASPABLE = "graspable"
    """Small and light enough for a hand to pick up."""
    COLOR = "color"
    """The typical colour, as a lowerCamelCase word."""
    SIZE = "size"
    """Typical width, depth, height in metres; perception stops segmenting at it."""
    TYPICAL_LOCATION = "typicalLocation"
    """The kinds of place where it usually is (``Printer`` -> ``Office``, ``PrinterArea``)."""

    @property
    def kind(self) -> ValueKind:
        """The value kind of this key."""
        return _KINDS[self]

    @property
    def doc(self) -> str:
        """One line saying what the key means."""
        return _DOCS[self]


_KINDS = {
    PropertyKey.CAN_BE_OPENED: ValueKind.BOOLEAN,
    PropertyKey.IS_PASSAGE: ValueKind.BOOLEAN,
    PropertyKey.MOVABLE: ValueKind.BOOLEAN,
    PropertyKey.GRASPABLE: ValueKind.BOOLEAN,
    PropertyKey.COLOR: ValueKind.ATOM,
    PropertyKey.SIZE: ValueKind.SIZE,
    PropertyKey.TYPICAL_LOCATION: ValueKind.CLASSES,
}

_DOCS = {
    PropertyKey.CAN_BE_OPENED: "has a door, lid or cover that can be opened",
    PropertyKey.IS_PASSAGE: "the robot can pass through it from one area to another",
    PropertyKey.MOVABLE: "usually changes place in everyday life",
    PropertyKey.GRASPABLE: "small and light enough to pick up",
    PropertyKey.COLOR: "typical colour (a lowerCamelCase word)",
    PropertyKey.SIZE: "typical width, depth, height in metres",
    PropertyKey.TYPICAL_LOCATION: "kinds of place where it usually is",
}


def parse_key(text: str | PropertyKey) -> PropertyKey:
    """The property key named ``text`` (its lowerCamelCase name).

    Raises:
        OntologyError: for an unknown key, listing the known ones.

    Examples:
        >>> parse_key("canBeOpened")
        <PropertyKey.CAN_BE_OPENED: 'canBeOpened'>
    """
    if isinstance(text, PropertyKey):
        return text
    for key in PropertyKey:
        if key.value == text:
            return key
    known = ", ".join(k.value for k in PropertyKey)
    raise OntologyError(f"unknown property key {text!r}; known keys: {known}")


def _number(x: Any, what: str) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)):
        raise OntologyError(f"{what} must be a number, got {x!r}")
    x = float(x)
    if not math.isfinite(x) or x <= 0:
        raise OntologyError(f"{what} must be a finite number > 0 (metres), got {x!r}")
    return x


def check_value(key: PropertyKey, value: Any) -> Any:
    """``value`` in the canonical Python form of ``key``, or an error naming it.

    Class names of ``typicalLocation`` are checked for form only here; the
    taxonomy checks that they exist.

    Raises:
        OntologyError: a value of the wrong type for the key.
    """
    kind = key.kind
    if kind is ValueKind.BOOLEAN:
        if not isinstance(value, bool):
            raise OntologyError(f"{key.value} takes true or false, got {value!r}")
        return value
    if kind is ValueKind.ATOM:
        if not isinstance(value, str) or not _ATOM_RE.fullmatch(value):
            raise OntologyError(f"{key.value} takes a lowerCamelCase word such as red or lightBlue, got {value!r}")
        return value
    if kind is ValueKind.SIZE:
        if not isinstance(value, (tuple, list)) or len(value) != 3:
            raise OntologyError(f"size takes three numbers (width, depth, height in metres), got {value!r}")
        return tuple(_number(v, f"size {part}") for v, part in zip(value, SIZE_PARTS))
    # CLASSES
    if isinstance(value, str):
        value = (value,)
    if not isinstance(value, (tuple, list, set, frozenset)) or not value:
        raise OntologyError(f"{key.value} takes one or more class names, got {value!r}")
    for name in value:
        if not isinstance(name, str) or not _CLASS_RE.fullmatch(name):
            raise OntologyError(f"{key.value} takes UpperCamelCase class names, got {name!r}")
    return tuple(sorted(set(value)))


def parse_value(key: PropertyKey, text: str) -> Any:
    """Read a value typed by a user (``true``, ``red``, ``0.9,0.05,2.1``, ``Office,PrinterArea``).

    ``size`` also accepts ``0.9x0.05x2.1``, spaces and ``size(0.9,0.05,2.1)``.

    Raises:
        OntologyError: text that is not a value of the key's type.

    Examples:
        >>> parse_value(PropertyKey.SIZE, "0.9x0.05x2.1")
        (0.9, 0.05, 2.1)
        >>> parse_value(PropertyKey.TYPICAL_LOCATION, "PrinterArea, Office")
        ('Office', 'PrinterArea')
        >>> parse_value(PropertyKey.TYPICAL_LOCATION, "kitchen, printer area")
        ('Kitchen', 'PrinterArea')
    """
    text = text.strip()
    kind = key.kind
    if kind is ValueKind.BOOLEAN:
        low = text.lower()
        if low in ("true", "yes", "1"):
            return True
        if low in ("false", "no", "0"):
            return False
        raise OntologyError(f"{key.value} takes true or false, got {text!r}")
    if kind is ValueKind.ATOM:
        return check_value(key, text)
    if kind is ValueKind.SIZE:
        inner = text
        m = re.fullmatch(r"size\((.*)\)", inner)
        if m:
            inner = m.group(1)
        parts = [p for p in re.split(r"[,x\s]+", inner) if p]
        try:
            numbers = tuple(float(p) for p in parts)
        except ValueError:
            raise OntologyError(f"size takes three numbers in metres such as 0.9,0.05,2.1, got {text!r}") from None
        if len(numbers) != 3:
            raise OntologyError(f"size takes three numbers (width, depth, height in metres) such as 0.9,0.05,2.1, got {text!r}")
        return check_value(key, numbers)
    # "kitchen, printer area" as a person types it: the class names Kitchen, PrinterArea
    names = [_camel(p) for p in text.split(",") if p.strip()]
    return check_value(key, names)


def _camel(words: str) -> str:
    """"printer area" -> "PrinterArea"; a name already in UpperCamelCase is kept."""
    parts = words.split()
    if len(parts) == 1 and _CLASS_RE.fullmatch(parts[0]):
        return parts[0]
    if parts and all(re.fullmatch(r"[A-Za-z][A-Za-z0-9]*", w) for w in parts):
        return "".join(w[:1].upper() + w[1:] for w in parts)
    return words.strip()


def value_to_prolog(key: PropertyKey, value: Any) -> list:
    """The Prolog value(s) of ``class_property(C, key, V)``: a list, one per fact."""
    kind = key.kind
    if kind is ValueKind.BOOLEAN:
        return ["true" if value else "false"]
    if kind is ValueKind.ATOM:
        return [value]
    if kind is ValueKind.SIZE:
        return [Compound("size", tuple(float(v) for v in value))]
    return list(value)


def value_to_text(key: PropertyKey, value: Any) -> str:
    """The value as a user would type it back to ``ontology set``."""
    kind = key.kind
    if kind is ValueKind.BOOLEAN:
        return "true" if value else "false"
    if kind is ValueKind.SIZE:
        return ",".join(_num_text(v) for v in value)
    if kind is ValueKind.CLASSES:
        return ",".join(value)
    return str(value)


def value_to_json(key: PropertyKey, value: Any) -> Any:
    """The JSON form: a bool, a string, ``[w, d, h]`` or a list of class names."""
    kind = key.kind
    if kind in (ValueKind.SIZE, ValueKind.CLASSES):
        return list(value)
    return value


def _num_text(x: float) -> str:
    text = repr(float(x))
    return text[:-2] if text.endswith(".0") else text
