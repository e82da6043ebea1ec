"""The alias rule: one canonical spelling per KnowRob term.

RobCoG/USemLog loggers of different years write the same term in three namespaces
(``knowrob_sim:``, ``knowrob_u:``, ``knowrob:``), and USemLog iros20 writes
``knowrob:Timepoint`` for ``knowrob:TimePoint``. :func:`canonical_iri` maps every spelling to
the ``knowrob:`` one, which is what the TBox closures and the Prolog facts use.
"""

from __future__ import annotations

from ontology.namespaces import KNOWROB, KNOWROB_SIM, KNOWROB_U

__all__ = ["ALIAS_NAMESPACES", "TERM_ALIASES", "canonical_iri"]

ALIAS_NAMESPACES: tuple[str, ...] = (KNOWROB_SIM, KNOWROB_U)
"""Namespaces whose terms mean the term of the same local name in the knowrob namespace."""

TERM_ALIASES: dict[str, str] = {
    KNOWROB + "Timepoint": KNOWROB + "TimePoint",
}
"""Single-term aliases inside the knowrob namespace: alias IRI → canonical IRI."""


def canonical_iri(iri: str) -> str:
    """Return the canonical spelling of an IRI used for reasoning.

    ``knowrob_sim:X`` and ``knowrob_u:X`` become ``knowrob:X``; ``knowrob:Timepoint``
    (also reached from ``knowrob_u:Timepoint``) becomes ``knowrob:TimePoint``; every other
    IRI is returned unchanged. It costs two prefix tests and one dict lookup, as it runs on
    every ingested term.
    """
    for ns in ALIAS_NAMESPACES:
        if iri.startswith(ns):
            iri = KNOWROB + iri[len(ns):]
            break
    return TERM_ALIASES.get(iri, iri)
