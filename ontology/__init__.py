"""The domain knowledge of semmap: an OWL is-a taxonomy with typical properties.

``taxonomy`` loads, queries (with inheritance) and edits ``domain.owl``;
``bridge`` turns it into the world KB's domain facts; ``semweb`` gives the
RDF/SPARQL view; ``reasoner`` checks consistency with HermiT.
"""

from ontology.errors import OntologyError
from ontology.taxonomy import (
    DEFAULT_DOMAIN,
    ROOT,
    Resolution,
    SourceKind,
    Taxonomy,
    load_taxonomy,
    load_world_taxonomy,
)
from ontology.vocabulary import DOMAIN_NS, PropertyKey, ValueKind

__all__ = [
    "OntologyError",
    "DEFAULT_DOMAIN",
    "ROOT",
    "Resolution",
    "SourceKind",
    "Taxonomy",
    "load_taxonomy",
    "load_world_taxonomy",
    "DOMAIN_NS",
    "PropertyKey",
    "ValueKind",
]
