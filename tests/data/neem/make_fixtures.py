"""Write the hand-made KnowRob-2 NEEMs of the tests (run: ``python tests/data/neem/make_fixtures.py``).

Each NEEM is a mongodump layout ``<name>/{triples,tf,annotations}/roslog/<coll>.bson`` with
``<coll>.metadata.json``, documents as KnowRob 2 writes them; the expected values are in each
NEEM's README.md. The output is deterministic (no random ids, fixed ObjectIds), so rerunning
the script reproduces the committed files byte for byte.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

import bson

HERE = Path(__file__).resolve().parent
T0_MS = 1_700_000_000_000  # 2023-11-14T22:13:20Z, the first stamp of every fixture
SOMA = "http://www.ease-crc.org/ont/SOMA.owl#"
DUL = "http://www.ontologydesignpatterns.org/ont/dul/DUL.owl#"
RDF_TYPE = "http://www.w3.org/1999/02/22-rdf-syntax-ns#type"
SUBCLASS = "http://www.w3.org/2000/01/rdf-schema#subClassOf"
EX = "http://example.org/kitchen.owl#"
INDEXES = {
    "tf": [{"v": 2, "key": {"_id": 1}, "name": "_id_"}, {"v": 2, "key": {"header.stamp": 1}, "name": "header.stamp_1"},
           {"v": 2, "key": {"header.stamp": 1, "child_frame_id": 1}, "name": "header.stamp_1_child_frame_id_1"}],
    "triples": [{"v": 2, "key": {"_id": 1}, "name": "_id_"}, {"v": 2, "key": {"s": 1, "p": 1}, "name": "s_1_p_1"}],
    "annotations": [{"v": 2, "key": {"_id": 1}, "name": "_id_"}, {"v": 2, "key": {"s": 1}, "name": "s_1"}],
}


def yaw(deg: float) -> dict[str, float]:
    """A rotation about +Z by ``deg`` degrees, x-y-z-w."""
    h = math.radians(deg) / 2
    return {"x": 0.0, "y": 0.0, "z": math.sin(h), "w": math.cos(h)}


def tf_doc(k: int, ms: int, parent: str, child: str, xyz: tuple[float, float, float],
           rot: dict[str, float]) -> dict[str, Any]:
    """One tf document as KnowRob 2's tf logger stores it."""
    return {
        "_id": bson.ObjectId(f"{k:024x}"),
        "header": {"seq": k, "stamp": bson.DatetimeMS(T0_MS + ms), "frame_id": parent},
        "child_frame_id": child,
        "transform": {"translation": dict(zip("xyz", map(float, xyz))), "rotation": rot},
        "__recorded": bson.DatetimeMS(T0_MS + ms),
        "__topic": "/tf",
    }


def write_collection(neem: Path, coll: str, docs: list[dict[str, Any]]) -> None:
    d = neem / coll / "roslog"
    d.mkdir(parents=True, exist_ok=True)
    (d / f"{coll}.bson").write_bytes(b"".join(bson.encode(doc) for doc in docs))
    meta = {"options": {}, "indexes": INDEXES[coll], "uuid": f"{len(coll):032x}", "collectionName": coll}
    (d / f"{coll}.metadata.json").write_text(json.dumps(meta, indent=1) + "\n")


def frame_tree_docs() -> list[dict[str, Any]]:
    """map -> odom -> base_link -> gripper, plus a cup under map; odom moves at 1 s, base_link at 2 s.

    Stamps are ms after T0; docs are in stamp order except the gripper's first, written last.
    """
    return [
        tf_doc(1, 0, "map", "odom", (1, 0, 0), yaw(90)),
        tf_doc(2, 0, "odom", "base_link", (2, 0, 0), yaw(0)),
        tf_doc(3, 0, "map", "cup", (0.5, 0.25, 0.75), yaw(0)),
        tf_doc(4, 1000, "/map", "odom", (1, 1, 0), yaw(90)),
        tf_doc(5, 2000, "odom", "base_link", (2, 0, 0), yaw(90)),
        tf_doc(6, 0, "base_link", "gripper", (0, 0.5, 1), yaw(-90)),
    ]


def triples_docs() -> list[dict[str, Any]]:
    """An episode with one action and its sub-action, typed and timed as KnowRob 2 stores them."""
    ep, act, sub = SOMA + "Episode_K7", EX + "PickingUp_A1", EX + "Grasping_B2"
    rows: list[tuple[str, str, Any]] = [
        (ep, RDF_TYPE, SOMA + "Episode"),
        (ep, DUL + "includesAction", act),
        (act, RDF_TYPE, SOMA + "PickingUp"),
        (act, DUL + "hasConstituent", sub),
        (act, DUL + "hasTimeInterval", EX + "TimeInterval_A1"),
        (EX + "TimeInterval_A1", SOMA + "hasIntervalBegin", (T0_MS + 500) / 1000),
        (EX + "TimeInterval_A1", SOMA + "hasIntervalEnd", (T0_MS + 2500) / 1000),
        (sub, RDF_TYPE, SOMA + "Grasping"),
        (sub, DUL + "hasTimeInterval", EX + "TimeInterval_B2"),
        (EX + "TimeInterval_B2", SOMA + "hasIntervalBegin", (T0_MS + 1000) / 1000),
        (act, DUL + "hasParticipant", EX + "Cup_C3"),
        (EX + "Cup_C3", RDF_TYPE, EX + "Cup"),
        (EX + "Cup", SUBCLASS, DUL + "PhysicalObject"),
        (SOMA + "PickingUp", SUBCLASS, DUL + "Action"),
        (SOMA + "Grasping", SUBCLASS, DUL + "Action"),
        (act, SOMA + "hasExecutionState", SOMA + "ExecutionState_Succeeded"),
        (act, EX + "attempts", 2),
        (act, EX + "succeeded", True),
        (act, EX + "note", "first try slipped"),
        ("_:genid42", RDF_TYPE, DUL + "Situation"),
    ]
    return [{"_id": bson.ObjectId(f"{0x100 + k:024x}"), "s": s, "p": p, "o": o, "graph": "user"}
            for k, (s, p, o) in enumerate(rows)]


def annotation_docs() -> list[dict[str, Any]]:
    rows = [(EX + "Cup_C3", "http://www.w3.org/2000/01/rdf-schema#label", "the blue cup"),
            (EX + "PickingUp_A1", "comment", "picks the cup from the table")]
    return [{"_id": bson.ObjectId(f"{0x200 + k:024x}"), "s": s, "p": p, "v": v} for k, (s, p, v) in enumerate(rows)]


def main() -> None:
    full = HERE / "kitchen_full"
    write_collection(full, "tf", frame_tree_docs())
    write_collection(full, "triples", triples_docs())
    write_collection(full, "annotations", annotation_docs())
    write_collection(HERE / "tf_only", "tf", frame_tree_docs())


if __name__ == "__main__":
    main()
