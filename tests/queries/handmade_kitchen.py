"""A HAND-MADE VR episode and robot kitchen whose motion parameters are computed by hand.

VR kitchen (map ``SemanticEnvironmentMap_hv1``), all yaw 0:

* ``SinkArea_v``  centre (2.0, 0.0, 0.45), depth 0.6, width 1.2, height 0.9 (top 0.9)
* ``DiningTable_v`` centre (0.0, 2.0, 0.375), 0.8 x 1.2 x 0.75 (top 0.75)
* ``Floor_v`` centre (1.0, 1.0, 0.0), 8 x 8 x 0.01

Episode ``hv1`` (the person is right-handed):

* bowl grasped 2.0-6.0 s by ``RightHand_v``; it touched the sink until 1.95 s (0.05 s
  before the grasp: the lookback case) and touches the table from 5.8 s; at 2.0 s it
  stands at (2.1, 0.3, 0.935) with the wrist 0.095 m above it (a top grasp), the head at
  (1.3, 0.3, 1.7) looking along +x pitched 30 degrees down; at 7.0 s it stands on the
  table at (-0.18, 2.05, 0.785) while the head is at (-0.75, 2.1, 1.7), at the table's
  -x side; from 7.5 s the head is back at the sink, at (1.4, -0.2, 1.7), from 10.5 s at
  the table again;
* spoon grasped 8.0-11.0 s, on the table from 10.9 s at (-0.16, 1.90, 0.76): 0.15 m to
  the right of the bowl and 0.02 m further into the table.

Robot kitchen (environment ``rk``): ``SinkArea_r`` centre (-1.0, 0.5, 0.46), yaw 90
degrees, 0.6 x 2.4 x 0.92; ``DiningTable_r`` centre (1.0, -1.5, 0.36), yaw 0,
1.0 x 1.6 x 0.72; ``Floor_r`` centre (0, 0, 0), 8 x 8 x 0.01.
"""
from __future__ import annotations

import math

import rdflib
from rdflib import RDF, Literal, URIRef
from rdflib.namespace import XSD

from kb.model import Episode, PoseTable

KR = "http://knowrob.org/kb/knowrob.owl#"
KU = "http://knowrob.org/kb/knowrob_u.owl#"
LOG = "http://knowrob.org/kb/unreal_log.owl#"
UMAP = "http://knowrob.org/kb/u_map.owl#"

S45 = math.sin(math.pi / 4)
YAW90 = [0.0, 0.0, S45, S45]
PITCH30 = [0.0, math.sin(math.pi / 12), 0.0, math.cos(math.pi / 12)]  # about +y: the view axis tilts down
IDENTITY = [0.0, 0.0, 0.0, 1.0]


def add_map(g: rdflib.Graph, map_id: str, objects: list[tuple[str, str, list[float], list[float]]]) -> str:
    """Add a semantic map: objects as (local name, class, pose x-y-z-qx-qy-qz-qw, dims)."""
    m = URIRef(UMAP + f"SemanticEnvironmentMap_{map_id}")
    g.add((m, RDF.type, URIRef(KR + "SemanticEnvironmentMap")))
    for name, cls, pose, dims in objects:
        o = URIRef(LOG + name)
        g.add((o, RDF.type, URIRef(KR + cls)))
        g.add((o, URIRef(KR + "describedInMap"), m))
        for p, v in zip(("depthOfObject", "widthOfObject", "heightOfObject"), dims):
            g.add((o, URIRef(KR + p), Literal(repr(float(v)), datatype=XSD.double)))
        perc, tr = URIRef(UMAP + f"SemanticMapPerception_{name}"), URIRef(UMAP + f"Transformation_{name}")
        g.add((perc, RDF.type, URIRef(KR + "SemanticMapPerception")))
        g.add((perc, URIRef(KR + "objectActedOn"), o))
        g.add((perc, URIRef(KR + "eventOccursAt"), tr))
        g.add((perc, URIRef(KR + "startTime"), URIRef(UMAP + "timepoint_0")))
        g.add((tr, RDF.type, URIRef(KR + "Transformation")))
        x, y, z, qx, qy, qz, qw = pose
        g.add((tr, URIRef(KR + "translation"), Literal(f"{x!r} {y!r} {z!r}", datatype=XSD.string)))
        g.add((tr, URIRef(KR + "quaternion"), Literal(f"{qw!r} {qx!r} {qy!r} {qz!r}", datatype=XSD.string)))
    return str(m)


VR_FURNITURE = [
    ("SinkArea_v", "SinkArea", [2.0, 0.0, 0.45, *IDENTITY], [0.6, 1.2, 0.9]),
    ("DiningTable_v", "DiningTable", [0.0, 2.0, 0.375, *IDENTITY], [0.8, 1.2, 0.75]),
    ("Floor_v", "Floor", [1.0, 1.0, 0.0, *IDENTITY], [8.0, 8.0, 0.01]),
]
ROBOT_FURNITURE = [
    ("SinkArea_r", "SinkArea", [-1.0, 0.5, 0.46, *YAW90], [0.6, 2.4, 0.92]),
    ("DiningTable_r", "DiningTable", [1.0, -1.5, 0.36, *IDENTITY], [1.0, 1.6, 0.72]),
    ("Floor_r", "Floor", [0.0, 0.0, 0.0, *IDENTITY], [8.0, 8.0, 0.01]),
]


def _mul(a: list[float], b: list[float]) -> list[float]:
    x1, y1, z1, w1 = a
    x2, y2, z2, w2 = b
    return [w1 * x2 + x1 * w2 + y1 * z2 - z1 * y2, w1 * y2 - x1 * z2 + y1 * w2 + z1 * x2,
            w1 * z2 + x1 * y2 - y1 * x2 + z1 * w2, w1 * w2 - x1 * x2 - y1 * y2 - z1 * z2]


HEAD_Q = PITCH30


def vr_episode(tag: str = "hv1") -> Episode:
    """The VR episode described in the module docstring."""
    g = rdflib.Graph()
    ep = URIRef(LOG + f"UnrealExperiment_{tag}")
    tp = lambda s: URIRef(LOG + f"timepoint_{s}")  # noqa: E731
    g.add((ep, RDF.type, URIRef(KR + "UnrealExperiment")))
    g.add((ep, URIRef(KR + "experiment"), Literal(tag)))
    g.add((ep, URIRef(KR + "startTime"), tp("0.0")))
    g.add((ep, URIRef(KR + "endTime"), tp("12.0")))
    add_map(g, tag, VR_FURNITURE)
    things = {"Bowl_v": "Bowl", "Spoon_v": "Spoon", "RightHand_v": "RightHand", "CharacterCamera_v": "CharacterCamera"}
    for name, cls in things.items():
        g.add((URIRef(LOG + name), RDF.type, URIRef(KR + cls)))

    def event(name: str, cls: str, ns: str, s: float, e: float, **links: object) -> None:
        ev = URIRef(LOG + name)
        g.add((ep, URIRef(KR + "subAction"), ev))
        g.add((ev, RDF.type, URIRef(ns + cls)))
        g.add((ev, URIRef(KR + "startTime"), tp(s)))
        g.add((ev, URIRef(KR + "endTime"), tp(e)))
        for prop, values in links.items():
            ns_p = KU if prop == "inContact" else KR
            for v in values if isinstance(values, list) else [values]:
                g.add((ev, URIRef(ns_p + prop), URIRef(LOG + str(v))))

    event("GraspingSomething_b", "GraspingSomething", KR, 2.0, 6.0, objectActedOn="Bowl_v", performedBy="RightHand_v")
    event("GraspingSomething_s", "GraspingSomething", KR, 8.0, 11.0, objectActedOn="Spoon_v", performedBy="RightHand_v")
    event("TouchingSituation_1", "TouchingSituation", KU, 0.0, 1.95, inContact=["Bowl_v", "SinkArea_v"])
    event("TouchingSituation_2", "TouchingSituation", KU, 5.8, 12.0, inContact=["Bowl_v", "DiningTable_v"])
    event("TouchingSituation_3", "TouchingSituation", KU, 2.0, 6.0, inContact=["Bowl_v", "RightHand_v"])
    event("TouchingSituation_4", "TouchingSituation", KU, 0.0, 8.0, inContact=["Spoon_v", "SinkArea_v"])
    event("TouchingSituation_5", "TouchingSituation", KU, 10.9, 12.0, inContact=["Spoon_v", "DiningTable_v"])

    rows = [(n, 0.0, p) for n, _, p, _ in VR_FURNITURE] + [
        ("Bowl_v", 0.0, [2.1, 0.3, 0.935, *IDENTITY]),
        ("Bowl_v", 4.0, [1.0, 1.0, 1.2, *IDENTITY]),
        ("Bowl_v", 6.5, [-0.18, 2.05, 0.785, *IDENTITY]),
        ("Spoon_v", 0.0, [2.2, -0.2, 0.91, *IDENTITY]),
        ("Spoon_v", 10.0, [1.0, 1.0, 1.2, *IDENTITY]),
        ("Spoon_v", 11.5, [-0.16, 1.90, 0.76, *IDENTITY]),
        ("RightHand_v", 0.0, [1.5, 0.0, 1.0, *IDENTITY]),
        ("RightHand_v", 2.0, [2.1, 0.3, 1.03, *IDENTITY]),
        ("RightHand_v", 8.0, [2.1, -0.2, 0.93, *IDENTITY]),
        ("CharacterCamera_v", 0.0, [1.3, 0.3, 1.7, *HEAD_Q]),
        ("CharacterCamera_v", 5.0, [-0.75, 2.1, 1.7, *HEAD_Q]),
        ("CharacterCamera_v", 7.5, [1.4, -0.2, 1.7, *HEAD_Q]),
        ("CharacterCamera_v", 10.5, [-0.75, 2.1, 1.7, *HEAD_Q]),
    ]
    poses = PoseTable.from_samples([r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows])
    return Episode(id=tag, iri=str(ep), generation="2017", graph=g, poses=poses, convention="ros")


def robot_kitchen(env_id: str = "rk") -> Episode:
    """The robot kitchen as an environment (a semantic map on its own)."""
    g = rdflib.Graph()
    iri = add_map(g, env_id, ROBOT_FURNITURE)
    rows = [(n, 0.0, p) for n, _, p, _ in ROBOT_FURNITURE]
    poses = PoseTable.from_samples([r[0] for r in rows], [r[1] for r in rows], [r[2] for r in rows])
    return Episode(id=env_id, iri=iri, generation="map", graph=g, poses=poses)
