"""Namespace constants and conversions between full IRIs and ``prefix:Local`` names.

Every prefix in :data:`PREFIXES` is a valid unquoted Prolog atom, so ``prefix:Local`` names
can be written as Prolog terms (the local part may still need quoting).
"""

from __future__ import annotations

__all__ = [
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
    "U_MAP",
    "XSD",
    "expand_name",
    "local_name",
    "short_name",
]

KNOWROB = "http://knowrob.org/kb/knowrob.owl#"
"""Main KnowRob namespace; the canonical spelling of every term (see :mod:`ontology.aliases`)."""
KNOWROB_SIM = "http://knowrob.org/kb/knowrob_sim.owl#"
"""Namespace of the 2016 knowrob_robcog sample logs (an alias of :data:`KNOWROB`)."""
KNOWROB_U = "http://knowrob.org/kb/knowrob_u.owl#"
"""Namespace of legacy USemLog logs (an alias of :data:`KNOWROB`)."""
LOG = "http://knowrob.org/kb/unreal_log.owl#"
"""Individuals of RobCoG/USemLog event logs (events, objects, time points)."""
U_MAP = "http://knowrob.org/kb/u_map.owl#"
"""Individuals of RobCoG semantic maps."""
AMEVA_LOG = "http://knowrob.org/kb/ameva_log.owl#"
"""Individuals of 2021 knowrob_ameva episodes."""
ROBOT_LOG = "http://knowrob.org/kb/robot_log.owl#"
"""Individuals of this project's robot episodes."""
RDF = "http://www.w3.org/1999/02/22-rdf-syntax-ns#"
RDFS = "http://www.w3.org/2000/01/rdf-schema#"
OWL = "http://www.w3.org/2002/07/owl#"
XSD = "http://www.w3.org/2001/XMLSchema#"

PREFIXES: dict[str, str] = {
    "knowrob": KNOWROB,
    "knowrob_sim": KNOWROB_SIM,
    "knowrob_u": KNOWROB_U,
    "log": LOG,
    "u_map": U_MAP,
    "ameva_log": AMEVA_LOG,
    "robot_log": ROBOT_LOG,
    "rdf": RDF,
    "rdfs": RDFS,
    "owl": OWL,
    "xsd": XSD,
}
"""Prefix → namespace IRI, for Turtle output, Prolog facts and name resolution."""

# Longest namespace first, so that a namespace that is a prefix of another never wins.
_BY_LENGTH: tuple[tuple[str, str], ...] = tuple(
    sorted(((ns, p) for p, ns in PREFIXES.items()), key=lambda item: -len(item[0]))
)


def short_name(iri: str) -> str:
    """Return ``prefix:Local`` for an IRI in a known namespace, else the IRI unchanged.

    The longest matching namespace wins; an IRI equal to a bare namespace stays unchanged.
    """
    for ns, prefix in _BY_LENGTH:
        if iri.startswith(ns) and len(iri) > len(ns):
            return f"{prefix}:{iri[len(ns):]}"
    return iri


def expand_name(prefixed: str) -> str:
    """Return the full IRI of a ``prefix:Local`` name.

    Raises :class:`ValueError` when the text has no ``:`` or the prefix is not in
    :data:`PREFIXES`.
    """
    prefix, sep, local = prefixed.partition(":")
    if not sep:
        raise ValueError(f"expected a name of the form prefix:Local, got {prefixed!r}")
    try:
        namespace = PREFIXES[prefix]
    except KeyError:
        known = ", ".join(sorted(PREFIXES))
        raise ValueError(
            f"expected one of the prefixes {known}, got {prefix!r} in {prefixed!r}"
        ) from None
    return namespace + local


def local_name(iri: str) -> str:
    """Return the text after the last ``#`` or ``/`` of an IRI (the whole text if neither occurs)."""
    return iri[max(iri.rfind("#"), iri.rfind("/")) + 1 :]
