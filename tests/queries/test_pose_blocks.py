"""actor_pose/4 and actor_trajectory/5 across the C lookup's blocks of 64 samples.

The C lookup searches every 64th time (kept in RAM) before the block of the mapped column:
the answers at and around block boundaries, with equal times across a boundary, must be
those of a plain search. A track of 200 samples: sample k at time k/2 s (x = k), except
samples 63 and 64 (either side of the first boundary), both at 31.5 s, and 127, 128, 129
at 63.5 s; the later of equal samples wins (kb.model.PoseTable).
"""
from __future__ import annotations

from typing import Any

import numpy as np
import pytest
import rdflib
from rdflib import RDF, Literal, URIRef

from kb.model import Episode, PoseTable

pytestmark = pytest.mark.prolog
KR = "http://knowrob.org/kb/knowrob.owl#"
LOG = "http://knowrob.org/kb/unreal_log.owl#"


def _times() -> np.ndarray:
    t = np.arange(200) / 2.0
    t[64] = t[63] = 31.5
    t[128] = t[129] = t[127] = 63.5
    return t


def _episode() -> Episode:
    g = rdflib.Graph()
    ep = URIRef(LOG + "UnrealExperiment_blk")
    g.add((ep, RDF.type, URIRef(KR + "UnrealExperiment")))
    g.add((ep, URIRef(KR + "experiment"), Literal("blk")))
    g.add((URIRef(LOG + "Cup_blk"), RDF.type, URIRef(KR + "Cup")))
    t = _times()
    poses = np.zeros((200, 7))
    poses[:, 0] = np.arange(200)
    poses[:, 6] = 1.0
    table = PoseTable.from_samples(["Cup_blk"] * 200, t, poses)
    return Episode(id="blk", iri=str(ep), generation="2016", graph=g, poses=table, convention="ros")


@pytest.fixture
def blk_engine(memory: Any) -> Any:
    from queries.engine import Engine

    memory.ingest(_episode())
    e = Engine(memory)
    yield e
    e.close()


#: Time -> index (x) of the latest sample at or before it, worked out from _times().
EXPECTED = {
    -0.5: None, 0.0: 0, 0.25: 0, 31.0: 62, 31.49: 62, 31.5: 64, 31.75: 64, 32.0: 64, 32.5: 65,
    63.0: 126, 63.5: 129, 64.0: 129, 64.5: 129, 65.0: 130, 99.0: 198, 99.5: 199, 1000.0: 199,
}


def test_latest_sample_at_or_before_across_blocks(blk_engine: Any) -> None:
    goal = ("member(T, [" + ", ".join(repr(t) for t in EXPECTED) + "]), "
            "(actor_pose(blk, 'Cup_blk', T, [X|_]) -> true ; X = none)")
    got = {r["T"]: r["X"] for r in blk_engine.query(goal)}
    assert got == {t: ("none" if k is None else float(k)) for t, k in EXPECTED.items()}


def test_trajectory_bounds_across_blocks(blk_engine: Any) -> None:
    rows = blk_engine.query("member(A-B, [31.5-63.5, 31.6-63.4, 0.0-0.0, 99.5-200.0, -5.0-(-1.0)]), "
                            "actor_trajectory(blk, 'Cup_blk', A, B, Tr), "
                            "findall(X, member(_-[X|_], Tr), Xs)")
    # [31.5, 63.5]: samples 63..129; (31.5, 63.5) open at both ends: 65..126.
    assert [r["Xs"] for r in rows] == [
        [float(k) for k in range(63, 130)], [float(k) for k in range(65, 127)], [0.0], [199.0], []]
