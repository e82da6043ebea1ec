"""Reader of RobCoG/USemLog semantic maps (``SemanticMap.owl``, RDF/XML).

Per object the map holds ``log:<Name>_<id>`` with its class, ``depth/width/
heightOfObject`` (metres), a CAD model path, a ``knowrob_u:dynamicEntity``
flag and ``knowrob:describedInMap``, plus a ``SemanticMapPerception`` at
``timepoint_0`` whose ``eventOccursAt`` ``Transformation`` carries
``knowrob:translation`` "x y z" (metres, map frame, right-handed) and
``knowrob:quaternion`` in the order **"w x y z"** (see FORMATS.md 2.1).
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Union

import numpy as np
import rdflib
from rdflib import RDF, URIRef

from kb.errors import InvalidLog
from kb.model import MAX_POSE_VALUE, PoseTable
from kb.pose import MIN_QUATERNION_NORM, quaternion_xyzw_from_wxyz
from kb.readers._rdfxml import parse_rdfxml, source_of_file

__all__ = ["SemanticMap", "read_semantic_map", "map_object_poses", "KNOWROB", "KNOWROB_U"]

KNOWROB = rdflib.Namespace("http://knowrob.org/kb/knowrob.owl#")
KNOWROB_U = rdflib.Namespace("http://knowrob.org/kb/knowrob_u.owl#")
_OWL_NAMED_INDIVIDUAL = URIRef("http://www.w3.org/2002/07/owl#NamedIndividual")


@dataclass
class SemanticMap:
    """The objects of a semantic map and their poses at the episode's start.

    Attributes
    ----------
    graph : rdflib.Graph
        All triples of the file.
    map_iri : str or None
        IRI of the ``knowrob:SemanticEnvironmentMap`` individual.
    objects : dict of str to str
        Short name (``RightHand_uNGy``, the IRI's local name) to class IRI.
    dimensions : dict of str to (float, float, float)
        Short name to ``(depth, width, height)``, metres, for objects that give all three.
    dynamic : dict of str to bool
        Short name to its ``knowrob_u:dynamicEntity`` flag, where given.
    initial_poses : PoseTable
        One sample per object with a perception, at t = 0.0 s; metres, map
        frame, quaternion x-y-z-w (reordered from the file's w-x-y-z).
    """

    graph: rdflib.Graph
    map_iri: Optional[str]
    objects: dict[str, str] = field(default_factory=dict)
    dimensions: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    dynamic: dict[str, bool] = field(default_factory=dict)
    initial_poses: PoseTable = field(default_factory=PoseTable.empty)


def _local(iri: str) -> str:
    """The part of an IRI after its last ``#`` (or ``/``)."""
    return iri.rsplit("#", 1)[-1] if "#" in iri else iri.rsplit("/", 1)[-1]


def _numbers(path: str, element: str, prop: str, value: object, count: int) -> list[float]:
    parts = str(value).split()
    try:
        numbers = [float(p) for p in parts]
    except ValueError:
        numbers = []
    # NaN compares false; a pose value is stored as float32 (kb.model.MAX_POSE_VALUE).
    if len(numbers) != count or not all(abs(v) <= MAX_POSE_VALUE for v in numbers):
        raise InvalidLog(path, f"element <{element}>", f"expected {count} finite numbers as knowrob:{prop}, got {str(value)[:80]!r}")
    return numbers


_DIMENSIONS = ("depthOfObject", "widthOfObject", "heightOfObject")


def _dimensions(path: str, name: str, dims: list[Optional[rdflib.term.Node]]) -> tuple[float, float, float]:
    """Depth, width and height of object ``name``: finite, non-negative metres."""
    out: list[float] = []
    for prop, d in zip(_DIMENSIONS, dims):
        try:
            v = float(str(d))
        except ValueError:
            v = float("nan")
        if not (np.isfinite(v) and v >= 0):
            raise InvalidLog(path, f"element <{name}>", f"expected a finite non-negative number as knowrob:{prop}, got {str(d)[:40]!r}")
        out.append(v)
    return out[0], out[1], out[2]


def read_semantic_map(path: Union[str, Path]) -> SemanticMap:
    """Parse a semantic map file.

    Raises
    ------
    InvalidLog
        For malformed XML or RDF, an XML bomb or an IRI N-Triples cannot hold (with
        line and column), an object dimension that is not a finite non-negative
        number, or a transformation whose translation/quaternion is not 3/4 finite
        numbers or whose quaternion is zero.
    """
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as e:
        raise InvalidLog(str(path), "byte 0", f"expected a readable semantic map file, got {e.strerror}") from None
    graph = parse_rdfxml(path, source_of_file(path), size, "well-formed XML")

    maps = sorted(str(s) for s in graph.subjects(RDF.type, KNOWROB.SemanticEnvironmentMap))
    result = SemanticMap(graph=graph, map_iri=maps[0] if maps else None)

    for obj in sorted(set(graph.subjects(KNOWROB.describedInMap, None)), key=str):
        name = _local(str(obj))
        classes = sorted(str(c) for c in graph.objects(obj, RDF.type) if c != _OWL_NAMED_INDIVIDUAL)
        # The map gives one class per object; sorting makes the pick stable if a file gives more.
        result.objects[name] = classes[0] if classes else str(_OWL_NAMED_INDIVIDUAL)
        dims = [graph.value(obj, KNOWROB[p]) for p in _DIMENSIONS]
        if all(d is not None for d in dims):
            result.dimensions[name] = _dimensions(str(path), name, dims)
        flag = graph.value(obj, KNOWROB_U.dynamicEntity)
        if flag is not None:
            result.dynamic[name] = str(flag).strip().lower() in ("1", "true")

    names: list[str] = []
    poses: list[list[float]] = []
    for obj_iri, (_map, pose) in map_object_poses(graph, str(path)).items():
        names.append(_local(obj_iri))
        poses.append(pose)
    if names:
        result.initial_poses = PoseTable.from_samples(names, np.zeros(len(names)), np.asarray(poses))
    return result


def map_object_poses(graph: rdflib.Graph, path: str = "") -> dict[str, tuple[Optional[str], list[float]]]:
    """Pose of every object a ``SemanticMapPerception`` in ``graph`` places.

    Returns
    -------
    dict
        Object IRI to ``(map IRI or None, [x, y, z, qx, qy, qz, qw])``: metres, map
        frame, quaternion x-y-z-w (reordered from the file's w-x-y-z); sorted by IRI.

    Raises
    ------
    InvalidLog
        A transformation without both translation and quaternion, with other
        than 3/4 finite numbers, or with a zero quaternion (``path`` names the file).
    """
    out: dict[str, tuple[Optional[str], list[float]]] = {}
    for perception in sorted(graph.subjects(RDF.type, KNOWROB.SemanticMapPerception), key=str):
        target = graph.value(perception, KNOWROB.objectActedOn)
        transform = graph.value(perception, KNOWROB.eventOccursAt)
        if target is None or transform is None:
            continue
        element = _local(str(transform))
        translation = graph.value(transform, KNOWROB.translation)
        quaternion = graph.value(transform, KNOWROB.quaternion)
        if translation is None or quaternion is None:
            raise InvalidLog(path, f"element <{element}>", "expected knowrob:translation and knowrob:quaternion, got only one or neither")
        xyz = _numbers(path, element, "translation", translation, 3)
        wxyz = _numbers(path, element, "quaternion", quaternion, 4)
        if np.linalg.norm(wxyz) < MIN_QUATERNION_NORM:
            raise InvalidLog(path, f"element <{element}>", f"expected a non-zero knowrob:quaternion, got {str(quaternion)!r}")
        in_map = graph.value(target, KNOWROB.describedInMap)
        out[str(target)] = (str(in_map) if in_map is not None else None,
                            xyz + [float(v) for v in quaternion_xyzw_from_wxyz(wxyz)])
    return dict(sorted(out.items()))
