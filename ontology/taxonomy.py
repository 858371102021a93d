"""The domain taxonomy: load, query with inheritance, edit, save (owlready2).

A :class:`Taxonomy` is one OWL ontology (``domain.owl``, RDF/XML) held in its
own ``owlready2.World``, so several taxonomies live in one process.  Classes
are named by their IRI fragment (``EmergencyDoor``); ``Thing`` stands for
``owl:Thing``, the parent of the top classes.

**Inheritance rule** (the same in Python and in ``property/3`` of the KB): an
instance's own value comes first.  Otherwise the classes are searched
breadth-first upwards, starting from the class itself (for an instance: its
classes, in the order of its ``instance_of/2`` facts), each class's parents
queued in alphabetical order of name (code points, as Prolog orders atoms;
the bridge asserts ``subclass_of/2`` facts in that order); each class is
visited once.  The first class visited that has an own value for the key gives
it, with all its values for a multi-valued key (``typicalLocation``).  So the
nearest class wins, and among equally near ones, the one reached through the
alphabetically first parent.

Every edit checks everything first and raises :class:`OntologyError` naming
the problem, changing nothing; :meth:`Taxonomy.save` writes atomically
(temporary file, fsync, rename), so ``domain.owl`` is either the old or the
new file.

Examples:
    >>> tax = load_taxonomy()
    >>> tax.property("EmergencyDoor", "canBeOpened")
    True
    >>> tax.resolve_class("the emergency doors"), tax.label("PhdRoom")
    ('EmergencyDoor', 'phd room')
"""

from __future__ import annotations

import builtins
import enum
import io
import os
import tempfile
import types
import xml.parsers.expat
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable, Mapping

import owlready2
from owlready2 import AnnotationProperty, Thing, ThingClass, locstr

from kb.files import apply_umask
from ontology.errors import OntologyError
from ontology.naming import is_class_name, label_of_name, normalise_phrase, singular_forms
from ontology.vocabulary import (
    DOMAIN_IRI,
    DOMAIN_NS,
    SIZE_PARTS,
    SKOS_NS,
    PropertyKey,
    ValueKind,
    check_value,
    parse_key,
    parse_value,
)

__all__ = [
    "OntologyError",
    "ROOT",
    "DEFAULT_DOMAIN",
    "SourceKind",
    "Resolution",
    "Taxonomy",
    "load_taxonomy",
    "load_world_taxonomy",
    "atomic_write_bytes",
]

ROOT = "Thing"
"""The name that stands for ``owl:Thing`` as a parent."""

DEFAULT_DOMAIN = Path(__file__).resolve().with_name("domain.owl")
"""The packaged taxonomy, copied into a world that has none."""

_ANNOTATION_NAMES = (
    [k.value for k in PropertyKey if k is not PropertyKey.SIZE] + list(SIZE_PARTS)
)


class SourceKind(enum.Enum):
    """Where a resolved property value comes from."""

    INSTANCE = "instance"
    """The instance's own value (its ``object/3`` property list)."""
    CLASS = "class"
    """A class of the taxonomy: the class itself or an ancestor."""


@dataclass(frozen=True)
class Resolution:
    """A property value and where it comes from.

    Attributes:
        key: the property key name (``"color"``; an instance may have keys
            outside :class:`PropertyKey`).
        value: the value (canonical Python form for a class value; the Prolog
            term for an instance's own value).
        source: the instance or class whose own value it is.
        kind: instance or class.
        distance: is-a steps from the asked name to ``source`` (0: its own).
    """

    key: str
    value: Any
    source: str
    kind: SourceKind
    distance: int


def atomic_write_bytes(path: Path, data: bytes) -> None:
    """Write ``data`` to ``path`` atomically: temporary file, fsync, rename, fsync dir.

    Raises:
        OntologyError: the file cannot be written (the old one is untouched).
    """
    path = Path(path)
    tmp = None
    try:
        fd, tmp = tempfile.mkstemp(prefix="." + path.name + ".", suffix=".tmp", dir=path.parent)
        apply_umask(fd)  # mkstemp makes it 0600: as the user's umask says
        with os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
        tmp = None
        dfd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dfd)
        finally:
            os.close(dfd)
    except OSError as e:
        raise OntologyError(f"cannot write {path}: {e.strerror or e}") from None
    finally:
        if tmp is not None and os.path.exists(tmp):
            os.unlink(tmp)


class Taxonomy:
    """An is-a taxonomy of classes with typical properties. Use :func:`load_taxonomy`.

    Attributes:
        path: the file :meth:`save` writes by default (None for an in-memory one).
    """

    def __init__(self, world: owlready2.World, onto: owlready2.Ontology, path: Path | None):
        self._world = world
        self._onto = onto
        self.path = Path(path) if path is not None else None
        with onto:
            self._ap = {name: types.new_class(name, (AnnotationProperty,)) for name in _ANNOTATION_NAMES}
        with onto.get_namespace(SKOS_NS):
            self._alt = types.new_class("altLabel", (AnnotationProperty,))
        self._index()

    # ------------------------------------------------------------------ loading

    @classmethod
    def empty(cls, path: Path | None = None) -> "Taxonomy":
        """A taxonomy with no class (a new ontology ``DOMAIN_IRI``)."""
        world = owlready2.World()
        return cls(world, world.get_ontology(DOMAIN_IRI), path)

    @classmethod
    def from_bytes(cls, data: bytes, path: Path | None = None, name: str = "domain.owl") -> "Taxonomy":
        """Read a taxonomy from RDF/XML (or N-Triples) bytes.

        Raises:
            OntologyError: not readable, or a class value of the wrong type.
        """
        if not data.strip():
            raise OntologyError(f"{name}: an empty file, not an OWL taxonomy: restore it from a backup, "
                                "or delete it to start again from the packaged taxonomy")
        _check_xml(data, name)
        world = owlready2.World()
        try:
            onto = world.get_ontology(DOMAIN_IRI).load(fileobj=io.BytesIO(data), reload=True)
        except OntologyError:
            raise
        except Exception as e:  # owlready2 raises many kinds for a bad file
            first = str(e).strip().splitlines()[0] if str(e).strip() else type(e).__name__
            raise OntologyError(f"{name}: not a readable OWL file (RDF/XML): {first}") from None
        return cls(world, onto, path)

    def _index(self) -> None:
        """Build the Python index (parents, own values, labels) from the OWL world."""
        parents: dict[str, tuple[str, ...]] = {}
        own: dict[str, dict[PropertyKey, Any]] = {}
        labels: dict[str, str] = {}
        alts: dict[str, tuple[str, ...]] = {}
        entities: dict[str, ThingClass] = {}
        for c in self._world.classes():
            if not c.iri.startswith(DOMAIN_NS):
                continue
            entities[c.name] = c
        for name, c in entities.items():
            ps = sorted({p.name for p in c.is_a if isinstance(p, ThingClass) and p.name in entities})
            parents[name] = tuple(ps)
            own[name] = self._read_own(name, c, entities)
            lab = [str(x) for x in c.label]
            labels[name] = normalise_phrase(lab[0]) if lab else label_of_name(name)
            alts[name] = tuple(sorted({normalise_phrase(str(x)) for x in self._alt[c]}))
        self._entities = entities
        self._parents = parents
        self._own = own
        self._labels = labels
        self._alts = alts
        self._rebuild_derived()

    def _rebuild_derived(self) -> None:
        children: dict[str, list[str]] = {n: [] for n in self._parents}
        for n, ps in self._parents.items():
            for p in ps:
                children[p].append(n)
        self._children = {n: tuple(sorted(cs)) for n, cs in children.items()}
        phrases: dict[str, str] = {}
        # primary labels beat alternative ones; then names in order
        for n in sorted(self._labels):
            phrases.setdefault(self._labels[n], n)
        for n in sorted(self._alts):
            for a in self._alts[n]:
                phrases.setdefault(a, n)
        for n in sorted(self._labels):
            phrases.setdefault(n.lower(), n)
        self._phrases = phrases

    def _read_own(self, name: str, c: ThingClass, entities: Mapping[str, ThingClass]) -> dict[PropertyKey, Any]:
        out: dict[PropertyKey, Any] = {}
        for key in PropertyKey:
            if key is PropertyKey.SIZE:
                parts = [list(self._ap[p][c]) for p in SIZE_PARTS]
                present = [p for p, v in zip(SIZE_PARTS, parts) if v]
                if not present:
                    continue
                if len(present) != 3:
                    missing = [p for p in SIZE_PARTS if p not in present]
                    raise OntologyError(f"class {name}: size needs width, depth and height; missing {', '.join(missing)}")
                vals = [v[0] for v in parts]
                try:
                    out[key] = check_value(key, [float(v) if not isinstance(v, bool) else v for v in vals])
                except (TypeError, ValueError):
                    raise OntologyError(f"class {name}: size values must be numbers, got {vals!r}") from None
                continue
            values = list(self._ap[key.value][c])
            if not values:
                continue
            if key.kind is ValueKind.CLASSES:
                names = []
                for v in values:
                    if not isinstance(v, ThingClass) or v.name not in entities:
                        raise OntologyError(f"class {name}: {key.value} must point at classes of the taxonomy, got {v!r}")
                    names.append(v.name)
                out[key] = check_value(key, names)
            elif len(values) > 1:
                raise OntologyError(f"class {name}: {key.value} has several values {values!r}; keep one")
            else:
                v = values[0]
                if key.kind is ValueKind.ATOM:
                    v = str(v)
                try:
                    out[key] = check_value(key, v)
                except OntologyError as e:
                    raise OntologyError(f"class {name}: {e}") from None
        return out

    # ------------------------------------------------------------------ queries

    def classes(self) -> list[str]:
        """Every class name, sorted."""
        return sorted(self._parents)

    def __len__(self) -> int:
        return len(self._parents)

    def __contains__(self, name: object) -> bool:
        return isinstance(name, str) and name in self._parents

    def is_class(self, name: str) -> bool:
        """True when ``name`` is a class of the taxonomy (exact name)."""
        return name in self

    def _need(self, name: str) -> str:
        if name not in self._parents:
            hint = self.resolve_class(name) if isinstance(name, str) else None
            extra = f" (did you mean {hint}?)" if hint and hint != name else ""
            raise OntologyError(f"unknown class {name!r}{extra}")
        return name

    def roots(self) -> list[str]:
        """The top classes (whose only parent is ``Thing``), sorted."""
        return sorted(n for n, ps in self._parents.items() if not ps)

    def parents(self, cls: str) -> tuple[str, ...]:
        """The direct parents of ``cls``, sorted (empty for a top class)."""
        return self._parents[self._need(cls)]

    def children(self, cls: str) -> tuple[str, ...]:
        """The direct subclasses of ``cls``, sorted."""
        return self._children[self._need(cls)]

    def distances(self, classes: Iterable[str]) -> dict[str, int]:
        """Each class reachable upwards from ``classes`` with its is-a distance (theirs: 0)."""
        level = sorted({self._need(c) for c in classes})
        seen = {c: 0 for c in level}
        d = 0
        while level:
            d += 1
            nxt = sorted({p for c in level for p in self._parents[c] if p not in seen})
            for p in nxt:
                seen[p] = d
            level = nxt
        return seen

    def ancestors(self, cls: str) -> list[str]:
        """The ancestors of ``cls`` (not itself), nearest first, ties by name.

        Examples:
            >>> load_taxonomy().ancestors("EmergencyDoor")
            ['Door', 'Opening', 'BuildingElement']
        """
        return [c for c, _ in self._bfs([self._need(cls)])][1:]

    def descendants(self, cls: str) -> list[str]:
        """Every class below ``cls`` (not itself), sorted by name."""
        out: set[str] = set()
        stack = [self._need(cls)]
        while stack:
            for ch in self._children[stack.pop()]:
                if ch not in out:
                    out.add(ch)
                    stack.append(ch)
        return sorted(out)

    def is_subclass(self, cls: str, sup: str) -> bool:
        """True when ``cls`` is ``sup`` or below it (``sup`` may be ``Thing``)."""
        if sup == ROOT:
            self._need(cls)
            return True
        self._need(sup)
        return sup in self.distances([cls])

    def label(self, cls: str) -> str:
        """The label of ``cls`` (``"emergency door"``)."""
        return self._labels[self._need(cls)]

    def alt_labels(self, cls: str) -> tuple[str, ...]:
        """Other phrases for ``cls`` (``Television``: ``tv``, ...), sorted."""
        return self._alts[self._need(cls)]

    def resolve_class(self, phrase: str) -> str | None:
        """The class a phrase names, or None.

        Tries, in order: the exact class name; the phrase (lower case, no
        leading article) against labels, then alternative labels, then class
        names without spaces; then the same for singular forms of its last word.

        Examples:
            >>> tax = load_taxonomy()
            >>> [tax.resolve_class(p) for p in ("emergency door", "emergency doors", "EmergencyDoor", "a tv")]
            ['EmergencyDoor', 'EmergencyDoor', 'EmergencyDoor', 'Television']
        """
        if not isinstance(phrase, str):
            return None
        if phrase in self._parents:
            return phrase
        norm = normalise_phrase(phrase)
        if not norm:
            return None
        for cand in [norm] + singular_forms(norm):
            hit = self._phrases.get(cand) or self._phrases.get(cand.replace(" ", "").replace("-", ""))
            if hit:
                return hit
        return None

    def own_properties(self, cls: str) -> dict[str, Any]:
        """The values set on ``cls`` itself, keyed by key name."""
        return {k.value: v for k, v in self._own[self._need(cls)].items()}

    def resolve(self, cls: str, key: str | PropertyKey) -> Resolution | None:
        """The inherited value of ``key`` for ``cls`` and the class it comes from."""
        return self.resolve_for([cls], key)

    def resolve_for(
        self, classes: Iterable[str], key: str | PropertyKey, own: Mapping[str, Any] | None = None, name: str | None = None
    ) -> Resolution | None:
        """Resolve ``key`` for an instance of ``classes`` with its own values ``own``.

        Args:
            classes: the instance's classes in the order of their ``instance_of/2``
                facts; classes not in the taxonomy are skipped.
            key: the property key.
            own: the instance's own values keyed by key name (its ``object/3`` list).
            name: the instance's name, reported as the source of an own value.
        """
        key = self._key(key)
        if own and key.value in own:
            return Resolution(key.value, own[key.value], name or "?", SourceKind.INSTANCE, 0)
        for c, d in self._bfs(c for c in classes if c in self._parents):
            v = self._own[c].get(key)
            if v is not None:
                return Resolution(key.value, v, c, SourceKind.CLASS, d)
        return None

    def _bfs(self, start: Iterable[str]) -> Iterable[tuple[str, int]]:
        """Classes upwards from ``start`` (in its order) with their distance, breadth-first.

        Each class's parents are queued in name order; a class is visited once,
        at its first place in the queue.  This is the order of ``isa/2``.
        """
        queue = [(c, 0) for c in start]
        seen: set[str] = set()
        i = 0
        while i < len(queue):
            c, d = queue[i]
            i += 1
            if c in seen:
                continue
            seen.add(c)
            yield c, d
            queue.extend((p, d + 1) for p in self._parents[c] if p not in seen)

    def property(self, cls: str, key: str | PropertyKey) -> Any:
        """The inherited value of ``key`` for ``cls``, or None."""
        self._need(cls)
        r = self.resolve_for([cls], key)
        return None if r is None else r.value

    def properties(self, cls: str) -> dict[str, Any]:
        """Every key with its inherited value for ``cls``, keyed by key name."""
        self._need(cls)
        out = {}
        for key in PropertyKey:
            r = self.resolve_for([cls], key)
            if r is not None:
                out[key.value] = r.value
        return out

    def class_size(self, cls: str) -> tuple[float, float, float] | None:
        """The typical (width, depth, height) of ``cls`` in metres, inherited, or None."""
        return self.property(cls, PropertyKey.SIZE)

    def referrers(self, cls: str) -> list[str]:
        """Classes whose own ``typicalLocation`` names ``cls``."""
        return sorted(n for n, own in self._own.items() if cls in own.get(PropertyKey.TYPICAL_LOCATION, ()))

    @staticmethod
    def _key(key: str | PropertyKey) -> PropertyKey:
        return parse_key(key)

    # ------------------------------------------------------------------ edits

    def _check_parents(self, parents: Iterable[str], for_cls: str | None) -> list[str]:
        parents = list(parents) if not isinstance(parents, str) else [parents]
        if not parents:
            raise OntologyError("a class needs at least one parent (use Thing for a top class)")
        out = []
        for p in parents:
            if p == ROOT:
                continue
            if for_cls is not None and p == for_cls:
                raise OntologyError(f"{for_cls} cannot be its own parent")
            self._need(p)
            out.append(p)
        if for_cls is not None and for_cls in self._parents:
            below = set(self.descendants(for_cls))
            for p in out:
                if p in below:
                    raise OntologyError(f"moving {for_cls} under {p} makes a cycle: {p} is below {for_cls}")
        return sorted(set(out))

    def add_class(self, name: str, parents: Iterable[str] | str, label: str | None = None,
                  alt_labels: Iterable[str] = ()) -> None:
        """Add class ``name`` under ``parents`` (``"Thing"`` for a top class).

        Raises:
            OntologyError: a bad name, an existing name or label, an unknown parent.
        """
        if not is_class_name(name) or name == ROOT:
            raise OntologyError(f"a class name is UpperCamelCase letters and digits such as EmergencyDoor, got {name!r}")
        if name in self._parents:
            raise OntologyError(f"class {name} already exists (under {', '.join(self._parents[name]) or ROOT})")
        clash = next((c for c in self._parents if c.lower() == name.lower()), None)
        if clash:
            raise OntologyError(f"class name {name} clashes with existing class {clash}")
        ps = self._check_parents(parents, name)
        lab = normalise_phrase(label) if label else label_of_name(name)
        alts = sorted({normalise_phrase(a) for a in alt_labels if normalise_phrase(a)} - {lab})
        for phrase in [lab] + alts:
            other = self._phrases.get(phrase)
            if other and other != name:
                raise OntologyError(f"label {phrase!r} of {name} is already used by class {other}")
        with self._onto:
            bases = tuple(self._entities[p] for p in ps) or (Thing,)
            ent = types.new_class(name, bases)
        ent.label = [locstr(lab, "en")]
        if alts:
            setattr(ent, self._alt.python_name, [locstr(a, "en") for a in alts])
        self._entities[name] = ent
        self._parents[name] = tuple(ps)
        self._own[name] = {}
        self._labels[name] = lab
        self._alts[name] = tuple(alts)
        self._rebuild_derived()

    def remove_class(self, name: str) -> None:
        """Remove a class that has no subclass and that no ``typicalLocation`` names.

        Raises:
            OntologyError: unknown class, or one that other classes still use.
        """
        self._need(name)
        if self._children[name]:
            raise OntologyError(f"class {name} has subclasses {', '.join(self._children[name])}: remove or move them first")
        refs = [r for r in self.referrers(name) if r != name]
        if refs:
            raise OntologyError(f"class {name} is the typicalLocation of {', '.join(refs)}: unset it there first")
        owlready2.destroy_entity(self._entities[name])
        for d in (self._entities, self._parents, self._own, self._labels, self._alts):
            del d[name]
        self._rebuild_derived()

    def move_class(self, name: str, parents: Iterable[str] | str) -> None:
        """Give ``name`` new parents (replacing the old ones).

        Raises:
            OntologyError: unknown class or parent, or a cycle.
        """
        self._need(name)
        ps = self._check_parents(parents, name)
        ent = self._entities[name]
        keep = [x for x in ent.is_a if not isinstance(x, ThingClass)]
        ent.is_a = [self._entities[p] for p in ps] + keep if ps else [Thing] + keep
        self._parents[name] = tuple(ps)
        self._rebuild_derived()

    def set_property(self, cls: str, key: str | PropertyKey, value: Any) -> None:
        """Set the own value of ``key`` on ``cls``; text is parsed as a user types it.

        Raises:
            OntologyError: unknown class or key, a value of the wrong type, an
                unknown class in ``typicalLocation``.
        """
        self._need(cls)
        key = self._key(key)
        value = parse_value(key, value) if isinstance(value, str) and key.kind is not ValueKind.ATOM else check_value(key, value)
        if key.kind is ValueKind.CLASSES:
            for c in value:
                if c not in self._parents:
                    raise OntologyError(f"{key.value} of {cls}: unknown class {c!r}")
        ent = self._entities[cls]
        if key is PropertyKey.SIZE:
            for part, v in zip(SIZE_PARTS, value):
                setattr(ent, self._ap[part].python_name, [float(v)])
        elif key.kind is ValueKind.CLASSES:
            setattr(ent, self._ap[key.value].python_name, [self._entities[c] for c in value])
        else:
            setattr(ent, self._ap[key.value].python_name, [value])
        self._own[cls][key] = value

    def unset_property(self, cls: str, key: str | PropertyKey) -> None:
        """Remove the own value of ``key`` from ``cls`` (inheritance then applies).

        Raises:
            OntologyError: unknown class or key, or ``cls`` has no own value for it.
        """
        self._need(cls)
        key = self._key(key)
        if key not in self._own[cls]:
            raise OntologyError(f"class {cls} has no own value for {key.value}")
        ent = self._entities[cls]
        names = SIZE_PARTS if key is PropertyKey.SIZE else (key.value,)
        for part in names:
            setattr(ent, self._ap[part].python_name, [])
        del self._own[cls][key]

    def set_label(self, cls: str, label: str, alt_labels: Iterable[str] | None = None) -> None:
        """Change the label (and optionally the alternative labels) of ``cls``.

        Raises:
            OntologyError: unknown class, or a phrase another class uses.
        """
        self._need(cls)
        lab = normalise_phrase(label)
        if not lab:
            raise OntologyError(f"label of {cls} must not be empty")
        alts = self._alts[cls] if alt_labels is None else tuple(sorted({normalise_phrase(a) for a in alt_labels} - {lab, ""}))
        for phrase in (lab, *alts):
            other = self._phrases.get(phrase)
            if other and other != cls:
                raise OntologyError(f"label {phrase!r} of {cls} is already used by class {other}")
        ent = self._entities[cls]
        ent.label = [locstr(lab, "en")]
        setattr(ent, self._alt.python_name, [locstr(a, "en") for a in alts])
        self._labels[cls] = lab
        self._alts[cls] = alts
        self._rebuild_derived()

    # ------------------------------------------------------------------ output

    def to_bytes(self, fmt: str = "rdfxml") -> bytes:
        """The ontology serialised by owlready2 (``rdfxml`` or ``ntriples``)."""
        buf = io.BytesIO()
        self._onto.save(buf, format=fmt)
        return buf.getvalue()

    def save(self, path: Path | str | None = None) -> Path:
        """Write the ontology as RDF/XML, atomically, to ``path`` or :attr:`path`.

        Raises:
            OntologyError: no path, or the file cannot be written (the old one stays).
        """
        target = Path(path) if path is not None else self.path
        if target is None:
            raise OntologyError("this taxonomy has no file: give a path to save it to")
        atomic_write_bytes(target, self.to_bytes("rdfxml"))
        return target

    def reload(self) -> None:
        """Drop unsaved edits: read :attr:`path` again."""
        if self.path is None:
            raise OntologyError("this taxonomy has no file to reload")
        fresh = load_taxonomy(self.path)
        self.__dict__.update(fresh.__dict__)

    @builtins.property
    def owl_world(self) -> owlready2.World:
        """The owlready2 World holding this ontology (for the reasoner, benchmarks)."""
        return self._world

    @builtins.property
    def owl_ontology(self) -> owlready2.Ontology:
        """The owlready2 Ontology."""
        return self._onto

    def owl_class(self, cls: str) -> ThingClass:
        """The owlready2 class of ``cls``."""
        return self._entities[self._need(cls)]


def _check_xml(data: bytes, name: str) -> None:
    """Refuse malformed XML before owlready2 reads it: its parser prints a traceback
    on stderr (through ``sys.excepthook``) before it raises."""
    if not data.lstrip(b"\xef\xbb\xbf \t\r\n").startswith(b"<"):
        return  # not XML: owlready2 reads it as N-Triples and raises cleanly
    try:
        xml.parsers.expat.ParserCreate().Parse(data, True)
    except xml.parsers.expat.ExpatError as e:
        raise OntologyError(f"{name}: not a readable OWL file (RDF/XML): {e}") from None


def load_taxonomy(path: Path | str | None = None) -> Taxonomy:
    """Load ``domain.owl`` from ``path`` (default: the packaged one).

    Raises:
        OntologyError: missing or unreadable file, or class values of the wrong type.
    """
    p = Path(path) if path is not None else DEFAULT_DOMAIN
    try:
        data = p.read_bytes()
    except OSError as e:
        raise OntologyError(f"cannot read taxonomy {p}: {e.strerror or e}") from None
    return Taxonomy.from_bytes(data, path=p if path is not None else None, name=str(p))


def load_world_taxonomy(world_path: Path | str) -> Taxonomy:
    """The taxonomy of a world: ``<world>/domain.owl``, copied from the packaged one if missing.

    Raises:
        OntologyError: the world folder does not exist, or its ``domain.owl`` is bad.
    """
    world = Path(world_path)
    if not world.is_dir():
        raise OntologyError(f"world folder {world} does not exist")
    target = world / "domain.owl"
    if not target.exists():
        atomic_write_bytes(target, DEFAULT_DOMAIN.read_bytes())
    tax = load_taxonomy(target)
    return tax
