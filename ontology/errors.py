"""The ontology part's error (also importable as ``ontology.taxonomy.OntologyError``)."""

from __future__ import annotations

from kb.errors import SemmapError

__all__ = ["OntologyError"]


class OntologyError(SemmapError):
    """A bad taxonomy edit, an unreadable ``domain.owl``, a bad SPARQL query, a missing reasoner.

    The message names the bad value; the operation that raised it changed
    nothing, in memory or on disk.
    """
