"""Object poses and sizes in semantic maps, in the two layouts the loggers write.

* Legacy USemLog (2017-19, ``SemanticMap.owl``): a ``knowrob:SemanticMapPerception``
  per object whose ``eventOccursAt`` ``Transformation`` carries ``knowrob:translation``
  "x y z" and ``knowrob:quaternion`` "w x y z", already metres and right-handed.
* USemLog 2021 (the maps of ``robcog-iai/knowrob_ameva``, ``<id>_SM.owl``): each object's
  ``knowrob:pose`` names a ``knowrob:Pose`` individual with ``knowrob:translation``
  "x y z" and ``knowrob:quaternion`` "x y z w" written as Unreal Engine gives them
  (centimetres, left-handed); the sizes are ``depth/width/heightOfObject`` ``owl:hasValue``
  restrictions on the object's class, in centimetres.

Every pose returned here is ``[x, y, z, qx, qy, qz, qw]``: metres, map frame,
right-handed, quaternion x-y-z-w (:mod:`kb.pose`).
"""
from __future__ import annotations

from typing import Optional

import numpy as np
import rdflib
from rdflib import OWL, RDF, RDFS, URIRef

from kb.errors import InvalidLog
from kb.model import MAX_POSE_VALUE
from kb.pose import MIN_QUATERNION_NORM, pose_from_unreal, quaternion_xyzw_from_wxyz

__all__ = ["KNOWROB", "DIMENSIONS", "local_name", "numbers", "perception_poses", "pose_individual_poses",
           "class_dimensions", "UNREAL_UNITS_PER_METRE"]

KNOWROB = rdflib.Namespace("http://knowrob.org/kb/knowrob.owl#")

#: The three size properties, in the order the readers return them.
DIMENSIONS = ("depthOfObject", "widthOfObject", "heightOfObject")

#: Unreal length units (centimetres) per metre.
UNREAL_UNITS_PER_METRE = 100.0

MapPoses = dict[str, tuple[Optional[str], list[float]]]


def local_name(iri: str) -> str:
    """The part of an IRI after its last ``#`` (or ``/``)."""
    return iri.rsplit("#", 1)[-1] if "#" in iri else iri.rsplit("/", 1)[-1]


def numbers(path: str, element: str, prop: str, value: object, count: int) -> list[float]:
    """The ``count`` finite numbers of the space-separated string ``value`` of ``knowrob:prop``.

    Raises
    ------
    InvalidLog
        Another count, a word that is no number, or a value float32 cannot hold.
    """
    parts = str(value).split()
    try:
        out = [float(p) for p in parts]
    except ValueError:
        out = []
    # NaN compares false; a pose value is stored as float32 (kb.model.MAX_POSE_VALUE).
    if len(out) != count or not all(abs(v) <= MAX_POSE_VALUE for v in out):
        raise InvalidLog(path, f"element <{element}>", f"expected {count} finite numbers as knowrob:{prop}, got {str(value)[:80]!r}")
    return out


def _strings(graph: rdflib.Graph, path: str, node: rdflib.term.Node) -> tuple[str, list[float], list[float]]:
    """Element name, translation and quaternion numbers (as written) of a transformation node."""
    element = local_name(str(node))
    translation = graph.value(node, KNOWROB.translation)
    quaternion = graph.value(node, KNOWROB.quaternion)
    if translation is None or quaternion is None:
        raise InvalidLog(path, f"element <{element}>", "expected knowrob:translation and knowrob:quaternion, got only one or neither")
    xyz = numbers(path, element, "translation", translation, 3)
    q = numbers(path, element, "quaternion", quaternion, 4)
    if np.linalg.norm(q) < MIN_QUATERNION_NORM:
        raise InvalidLog(path, f"element <{element}>", f"expected a non-zero knowrob:quaternion, got {str(quaternion)!r}")
    return element, xyz, q


def _in_map(graph: rdflib.Graph, obj: rdflib.term.Node) -> Optional[str]:
    in_map = graph.value(obj, KNOWROB.describedInMap)
    return str(in_map) if in_map is not None else None


def perception_poses(graph: rdflib.Graph, path: str = "") -> MapPoses:
    """Object IRI to ``(map IRI or None, pose)`` for every object a ``SemanticMapPerception`` places.

    The file's w-x-y-z quaternion is reordered; the values are already metres, right-handed.
    """
    out: MapPoses = {}
    for perception in sorted(graph.subjects(RDF.type, KNOWROB.SemanticMapPerception), key=str):
        target = graph.value(perception, KNOWROB.objectActedOn)
        transform = graph.value(perception, KNOWROB.eventOccursAt)
        if target is None or transform is None:
            continue
        _element, xyz, wxyz = _strings(graph, path, transform)
        out[str(target)] = (_in_map(graph, target), xyz + [float(v) for v in quaternion_xyzw_from_wxyz(wxyz)])
    return out


def pose_individual_poses(graph: rdflib.Graph, path: str = "") -> MapPoses:
    """Object IRI to ``(map IRI or None, pose)`` for every object whose ``knowrob:pose`` names a pose individual.

    The values are Unreal's (centimetres, left-handed, x-y-z-w) and converted with
    :func:`kb.pose.pose_from_unreal`.
    """
    out: MapPoses = {}
    for obj, node in sorted(graph.subject_objects(KNOWROB.pose), key=lambda so: (str(so[0]), str(so[1]))):
        if str(obj) in out:
            continue  # one pose per object; sorting makes the pick stable if a file gives more
        _element, xyz, xyzw = _strings(graph, path, node)
        out[str(obj)] = (_in_map(graph, obj), [float(v) for v in pose_from_unreal(xyz + xyzw)])
    return out


def class_dimensions(graph: rdflib.Graph, per_metre: float) -> dict[str, list[Optional[rdflib.term.Node]]]:
    """Class IRI to its ``[depth, width, height]`` ``owl:hasValue`` restrictions in metres.

    ``per_metre`` is the file's length units per metre (1 for metres, 100 for Unreal's centimetres).

    Only classes that restrict all three appear; a value that is no number stays as written
    (the caller's check reports it).
    """
    found: dict[str, dict[str, rdflib.term.Node]] = {}
    wanted = {KNOWROB[p]: p for p in DIMENSIONS}
    for sub, restriction in graph.subject_objects(RDFS.subClassOf):
        prop = graph.value(restriction, OWL.onProperty)
        value = graph.value(restriction, OWL.hasValue)
        if isinstance(prop, URIRef) and prop in wanted and value is not None:
            found.setdefault(str(sub), {})[wanted[prop]] = value
    out: dict[str, list[Optional[rdflib.term.Node]]] = {}
    for cls, dims in found.items():
        if len(dims) == len(DIMENSIONS):
            out[cls] = [_in_metres(dims[p], per_metre) for p in DIMENSIONS]
    return out


def _in_metres(value: rdflib.term.Node, per_metre: float) -> rdflib.term.Node:
    try:
        return rdflib.Literal(float(str(value)) / per_metre)
    except ValueError:
        return value
