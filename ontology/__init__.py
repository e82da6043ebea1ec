"""KnowRob TBox, namespace constants and the alias rule for episodic-kb.

See ``README.md`` in this folder for the alias rule and how to add a class.
"""

from __future__ import annotations

from ontology.aliases import ALIAS_NAMESPACES, TERM_ALIASES, canonical_iri
from ontology.namespaces import (
    AMEVA_LOG,
    KNOWROB,
    KNOWROB_SIM,
    KNOWROB_U,
    LOG,
    OWL,
    PREFIXES,
    RDF,
    RDFS,
    ROBOT_LOG,
    U_MAP,
    XSD,
    expand_name,
    local_name,
    short_name,
)
from ontology.tbox import TBOX_PATH, class_closure, load_tbox, property_closure

__all__ = [
    "ALIAS_NAMESPACES",
    "AMEVA_LOG",
    "KNOWROB",
    "KNOWROB_SIM",
    "KNOWROB_U",
    "LOG",
    "OWL",
    "PREFIXES",
    "RDF",
    "RDFS",
    "ROBOT_LOG",
    "TBOX_PATH",
    "TERM_ALIASES",
    "U_MAP",
    "XSD",
    "canonical_iri",
    "class_closure",
    "expand_name",
    "load_tbox",
    "local_name",
    "property_closure",
    "short_name",
]
