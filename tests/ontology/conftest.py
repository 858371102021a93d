"""Fixtures for the ontology tests: a small hand-made taxonomy and worlds in tmp_path."""

from __future__ import annotations

from pathlib import Path

import pytest

from kb.store import WorldKB
from ontology.bridge import sync_domain
from ontology.taxonomy import Taxonomy, load_taxonomy

DATA = Path(__file__).resolve().parents[2].parent / "shared" / "data"
EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


def small_taxonomy(path: Path | None = None) -> Taxonomy:
    """Thing > Artifact > Container > Cup > Teacup; Artifact > Tableware; Mug under Container and Tableware;
    Place > Room > Kitchen."""
    tax = Taxonomy.empty(path)
    tax.add_class("Artifact", ["Thing"])
    tax.add_class("Place", ["Thing"])
    tax.add_class("Room", ["Place"])
    tax.add_class("Kitchen", ["Room"])
    tax.add_class("Container", ["Artifact"])
    tax.add_class("Tableware", ["Artifact"])
    tax.add_class("Cup", ["Container"])
    tax.add_class("Teacup", ["Cup"], alt_labels=["tea cup"])
    tax.add_class("Mug", ["Tableware", "Container"])
    tax.set_property("Artifact", "movable", True)
    tax.set_property("Artifact", "color", "grey")
    tax.set_property("Container", "color", "white")
    tax.set_property("Tableware", "color", "blue")
    tax.set_property("Tableware", "typicalLocation", ["Kitchen"])
    tax.set_property("Cup", "size", (0.08, 0.08, 0.09))
    tax.set_property("Teacup", "color", "green")
    return tax


@pytest.fixture
def small(tmp_path: Path) -> Taxonomy:
    """The small taxonomy, saved to tmp_path/domain.owl."""
    tax = small_taxonomy(tmp_path / "domain.owl")
    tax.save()
    return load_taxonomy(tmp_path / "domain.owl")


@pytest.fixture
def world(tmp_path: Path):
    """A new world folder with the packaged taxonomy synced; yields (kb, taxonomy)."""
    from ontology.taxonomy import load_world_taxonomy

    path = tmp_path / "world"
    kb = WorldKB.open(path, create=True)
    tax = load_world_taxonomy(path)
    sync_domain(kb, tax)
    kb.save()
    try:
        yield kb, tax
    finally:
        kb.close()
