"""Consistency check of the taxonomy with owlready2's HermiT reasoner (needs Java).

The packaged taxonomy declares its top classes (``Agent``, ``BuildingElement``,
``PhysicalObject``, ``Place``) pairwise disjoint, so a class put under two of
them (``add-class Kiosk --parent Room --parent Furniture``) is unsatisfiable
and the check names it.  The reasoner runs on a private copy of the ontology:
the taxonomy and ``domain.owl`` are never changed by it.
"""

from __future__ import annotations

import contextlib
import io
import os
import shutil
import time
from dataclasses import dataclass

import owlready2

from ontology.errors import OntologyError
from ontology.taxonomy import Taxonomy
from ontology.vocabulary import DOMAIN_IRI, DOMAIN_NS

__all__ = ["CheckResult", "java_executable", "check_consistency"]


@dataclass(frozen=True)
class CheckResult:
    """What the reasoner found.

    Attributes:
        consistent: the ontology as a whole has a model.
        unsatisfiable: classes that can have no instance (empty when inconsistent).
        seconds: how long the reasoner took.
    """

    consistent: bool
    unsatisfiable: tuple[str, ...]
    seconds: float

    @property
    def ok(self) -> bool:
        """Consistent with no unsatisfiable class."""
        return self.consistent and not self.unsatisfiable


def java_executable() -> str | None:
    """The Java owlready2 will run (``owlready2.JAVA_EXE``), or None when there is none."""
    exe = owlready2.JAVA_EXE
    if os.path.sep in exe:
        return exe if os.access(exe, os.X_OK) else None
    return shutil.which(exe)


def check_consistency(taxonomy: Taxonomy) -> CheckResult:
    """Run HermiT over a copy of the taxonomy.

    Raises:
        OntologyError: Java is missing, or the reasoner failed to run.
    """
    if java_executable() is None:
        raise OntologyError(
            f"the consistency check needs Java for the HermiT reasoner, and {owlready2.JAVA_EXE!r} "
            "was not found: install a Java runtime (e.g. apt-get install default-jre-headless)"
        )
    world = owlready2.World()
    onto = world.get_ontology(DOMAIN_IRI).load(fileobj=io.BytesIO(taxonomy.to_bytes("ntriples")))
    start = time.perf_counter()
    sink = io.StringIO()
    try:
        with contextlib.redirect_stdout(sink), contextlib.redirect_stderr(sink):
            owlready2.sync_reasoner_hermit(world, infer_property_values=False, debug=0)
    except owlready2.OwlReadyInconsistentOntologyError:
        return CheckResult(False, (), time.perf_counter() - start)
    except Exception as e:
        first = " ".join(str(e).split())[:300] or type(e).__name__
        raise OntologyError(f"the HermiT reasoner failed: {first}") from None
    seconds = time.perf_counter() - start
    bad = sorted(
        c.name for c in world.inconsistent_classes()
        if getattr(c, "iri", "").startswith(DOMAIN_NS)
    )
    del onto
    return CheckResult(True, tuple(bad), seconds)
