"""Benchmark: property inheritance through the world KB vs owlready2, and the cost of one edit.

A generated taxonomy of 2,000 classes, 12 levels deep (about one class in ten
has a second parent), typical values on about one class in seven per key,
and 100,000 instances in the world KB (a third with an own colour).

Figures:
  * ``kb_property_us``: median time of one ``property(I, K, V)`` query through
    ``WorldKB.query`` (goal: <= 100 us), with ``kb_trivial_us`` (an
    ``instance_of(I, C)`` query: the pyswip round trip alone) beside it;
  * ``owlready2_us``: the same lookups done directly on owlready2 (breadth-first
    over ``is_a``, reading the annotation on each class), the baseline;
  * ``taxonomy_us``: the same through :class:`Taxonomy` (its Python index);
  * ``edit_ms``: one class-property edit saved to ``domain.owl`` (atomic
    RDF/XML) and reflected in the KB (goal: <= 50 ms).

Run: ``.venv/bin/python bench/ontology.py [--instances N] [--lookups N]``; the
last line is one JSON object with every figure.
"""

from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
import tempfile
import time
import types
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import owlready2  # noqa: E402
from owlready2 import AnnotationProperty, Thing  # noqa: E402

from kb.store import WorldKB  # noqa: E402
from kb.terms import Compound, Var, pair  # noqa: E402
from ontology.bridge import commit_edit, resolution_value, sync_domain  # noqa: E402
from ontology.taxonomy import load_taxonomy  # noqa: E402
from ontology.vocabulary import DOMAIN_IRI, PropertyKey  # noqa: E402

LEVELS = [1, 3, 6, 12, 25, 50, 100, 150, 250, 350, 450, 603]  # 2,000 classes, depth 12
COLORS = ["red", "green", "blue", "white", "black", "grey", "brown"]
KEYS = [k.value for k in PropertyKey]


def generate_owl(path: Path, rng: random.Random) -> list[list[str]]:
    """Write a generated taxonomy to ``path`` (RDF/XML); returns the class names per level."""
    world = owlready2.World()
    onto = world.get_ontology(DOMAIN_IRI)
    levels: list[list[str]] = []
    ents = {}
    with onto:
        for n in ("canBeOpened", "isPassage", "movable", "graspable", "color", "typicalLocation", "width", "depth", "height"):
            types.new_class(n, (AnnotationProperty,))
        for depth, count in enumerate(LEVELS):
            names = []
            for i in range(count):
                name = f"C{depth}x{i}"
                if depth == 0:
                    bases = (Thing,)
                else:
                    ps = {rng.choice(levels[depth - 1])}
                    if rng.random() < 0.1:
                        ps.add(rng.choice(levels[rng.randrange(depth)]))
                    bases = tuple(ents[p] for p in sorted(ps))
                ents[name] = types.new_class(name, bases)
                names.append(name)
            levels.append(names)
    places = levels[1]
    for depth, names in enumerate(levels):
        for name in names:
            e = ents[name]
            p = 1.0 if depth == 0 else 0.15
            for key in ("canBeOpened", "isPassage", "movable", "graspable"):
                if rng.random() < p:
                    setattr(e, key, [rng.random() < 0.5])
            if rng.random() < p:
                e.color = [rng.choice(COLORS)]
            if rng.random() < p:
                e.width, e.depth, e.height = [round(rng.uniform(0.05, 2), 2)], [round(rng.uniform(0.05, 2), 2)], [round(rng.uniform(0.05, 2), 2)]
            if rng.random() < p:
                e.typicalLocation = [ents[c] for c in rng.sample(places, 2)]
    onto.save(str(path), format="rdfxml")
    return levels


def owlready2_lookup(cls: owlready2.ThingClass, key: str, aps: dict) -> list:
    """The inheritance rule done directly on owlready2: breadth-first over is_a, parents by name."""
    names = ("width", "depth", "height") if key == "size" else (key,)
    queue = [cls]
    seen = set()
    i = 0
    while i < len(queue):
        c = queue[i]
        i += 1
        if c in seen:
            continue
        seen.add(c)
        values = [aps[n][c] for n in names]
        if all(values):
            return values
        queue.extend(sorted((p for p in c.is_a if isinstance(p, owlready2.ThingClass) and p is not Thing),
                            key=lambda p: p.name))
    return []


def median_us(samples: list[float]) -> float:
    return statistics.median(samples) * 1e6


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--instances", type=int, default=100_000)
    ap.add_argument("--lookups", type=int, default=3000)
    ap.add_argument("--edits", type=int, default=15)
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args(argv)
    rng = random.Random(args.seed)
    figures: dict[str, float] = {}

    with tempfile.TemporaryDirectory() as tmp:
        world_dir = Path(tmp) / "world"
        world_dir.mkdir()
        t = time.perf_counter()
        levels = generate_owl(world_dir / "domain.owl", rng)
        figures["generate_s"] = time.perf_counter() - t
        t = time.perf_counter()
        tax = load_taxonomy(world_dir / "domain.owl")
        figures["load_taxonomy_s"] = time.perf_counter() - t
        print(f"taxonomy: {len(tax)} classes, depth {len(levels)}, loaded in {figures['load_taxonomy_s']:.2f} s")

        kb = WorldKB.open(world_dir, create=True)
        t = time.perf_counter()
        figures["domain_facts"] = sync_domain(kb, tax)
        figures["sync_domain_s"] = time.perf_counter() - t
        classes = [c for lvl in levels for c in lvl]
        deep = [c for lvl in levels[6:] for c in lvl]
        instances = []
        own_colour: dict[str, str] = {}
        t = time.perf_counter()
        chunk = 5000
        for start in range(0, args.instances, chunk):
            with kb.transaction():
                for i in range(start, min(start + chunk, args.instances)):
                    name = f"obj{i}"
                    cls = rng.choice(deep)
                    props = [pair("color", rng.choice(COLORS))] if rng.random() < 1 / 3 else []
                    if props:
                        own_colour[name] = props[0].args[1]
                    kb.assert_(Compound("object", (name, Compound("pose", (float(i % 100), float(i // 100), 0.0)), props)))
                    kb.assert_(Compound("instance_of", (name, cls)))
                    instances.append((name, cls))
        figures["load_instances_s"] = time.perf_counter() - t
        print(f"world: {len(instances)} instances asserted in {figures['load_instances_s']:.1f} s; "
              f"{figures['domain_facts']} domain facts synced in {figures['sync_domain_s']:.2f} s")

        probes = [(rng.choice(instances), rng.choice(KEYS)) for _ in range(args.lookups)]

        # 1. through the KB (property/3, with the instance's own value first)
        kb_t, trivial_t, kb_answers = [], [], []
        for (name, cls), key in probes:
            goal = Compound("property", (name, key, Var("V")))
            t0 = time.perf_counter()
            ans = kb.query(goal)
            kb_t.append(time.perf_counter() - t0)
            kb_answers.append(ans)
            goal = Compound("instance_of", (name, Var("C")))
            t0 = time.perf_counter()
            kb.query(goal)
            trivial_t.append(time.perf_counter() - t0)

        # 2. directly on owlready2 (class-level: the instances live in the KB, not in owlready2)
        aps = {n: tax.owl_ontology[n] for n in ["canBeOpened", "isPassage", "movable", "graspable", "color",
                                                  "typicalLocation", "width", "depth", "height"]}
        ents = {c: tax.owl_class(c) for c in classes}
        owl_t = []
        for (name, cls), key in probes:
            t0 = time.perf_counter()
            owlready2_lookup(ents[cls], key, aps)
            owl_t.append(time.perf_counter() - t0)

        # 3. through the Taxonomy's index; every KB answer is checked against it
        tax_t = []
        mismatches = 0
        for ((name, cls), key), ans in zip(probes, kb_answers):
            own = {"color": own_colour[name]} if name in own_colour else None
            t0 = time.perf_counter()
            r = tax.resolve_for([cls], key, own=own, name=name)
            tax_t.append(time.perf_counter() - t0)
            want = [] if r is None else resolution_value(r)
            want = want if isinstance(want, list) else [want]
            if [a["V"] for a in ans] != want:
                mismatches += 1

        figures["kb_property_us"] = median_us(kb_t)
        figures["kb_trivial_us"] = median_us(trivial_t)
        figures["owlready2_us"] = median_us(owl_t)
        figures["taxonomy_us"] = median_us(tax_t)
        figures["kb_property_p95_us"] = sorted(kb_t)[int(0.95 * len(kb_t))] * 1e6
        figures["answer_mismatches"] = mismatches

        # 4. one class-property edit, saved and reflected in the KB
        edit_t = []
        mid = levels[5]
        for i in range(args.edits):
            cls = rng.choice(mid)
            colour = COLORS[i % len(COLORS)]
            t0 = time.perf_counter()
            tax.set_property(cls, "color", colour)
            commit_edit(kb, tax, [cls])
            edit_t.append(time.perf_counter() - t0)
            got = kb.query_one(Compound("class_property", (cls, "color", Var("V"))))
            assert got == {"V": colour}, (cls, got)
        figures["edit_ms"] = statistics.median(edit_t) * 1e3
        t0 = time.perf_counter()
        tax.save()
        figures["save_only_ms"] = (time.perf_counter() - t0) * 1e3
        kb.close()

    print(f"property/3 through the KB : median {figures['kb_property_us']:8.1f} us  "
          f"(p95 {figures['kb_property_p95_us']:.1f} us; goal <= 100 us)")
    print(f"  baseline instance_of/2   : median {figures['kb_trivial_us']:8.1f} us  "
          f"(ratio property/instance_of {figures['kb_property_us'] / figures['kb_trivial_us']:.2f})")
    print(f"owlready2 directly         : median {figures['owlready2_us']:8.1f} us  "
          f"(ratio KB/owlready2 {figures['kb_property_us'] / figures['owlready2_us']:.2f})")
    print(f"Taxonomy index (Python)    : median {figures['taxonomy_us']:8.1f} us  "
          f"(ratio owlready2/index {figures['owlready2_us'] / figures['taxonomy_us']:.1f})")
    print(f"one edit, saved + in the KB: median {figures['edit_ms']:8.1f} ms  (goal <= 50 ms; "
          f"the save alone {figures['save_only_ms']:.1f} ms, ratio {figures['edit_ms'] / figures['save_only_ms']:.2f})")
    print(json.dumps({k: round(v, 3) if isinstance(v, float) else v for k, v in figures.items()}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
