"""Reader of RobCoG/USemLog semantic maps (RDF/XML), both layouts.

Legacy USemLog (``SemanticMap.owl``): per object ``log:<Name>_<id>`` with its class,
``depth/width/heightOfObject`` (metres), a CAD model path, a ``knowrob_u:dynamicEntity``
flag and ``knowrob:describedInMap``, plus a ``SemanticMapPerception`` at ``timepoint_0``
whose ``eventOccursAt`` ``Transformation`` carries ``knowrob:translation`` "x y z"
(metres, map frame, right-handed) and ``knowrob:quaternion`` in the order **"w x y z"**.

USemLog 2021 (``<id>_SM.owl``, the maps of knowrob_ameva): each object's ``knowrob:pose``
names a ``knowrob:Pose`` with "x y z" and **"x y z w"** strings in Unreal units
(centimetres, left-handed), its sizes are restrictions on its class in centimetres;
both are converted (:mod:`kb.readers._map_poses`). See FORMATS.md 2.1.
"""
from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Optional, Union

import numpy as np
import rdflib
from rdflib import RDF, URIRef

from kb.errors import InvalidLog
from kb.model import PoseTable
from kb.readers._map_poses import (DIMENSIONS, KNOWROB, UNREAL_UNITS_PER_METRE, class_dimensions, local_name,
                                   perception_poses, pose_individual_poses)
from kb.readers._rdfxml import parse_rdfxml, source_of_file

__all__ = ["SemanticMap", "read_semantic_map", "map_object_poses", "KNOWROB", "KNOWROB_U"]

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
        Short name to ``(depth, width, height)``, metres, for objects that give all three
        (or whose class restricts all three, as the 2021 maps do).
    dynamic : dict of str to bool
        Short name to its ``knowrob_u:dynamicEntity`` flag, where given.
    initial_poses : PoseTable
        One sample per object with a pose, at t = 0.0 s; metres, map frame,
        quaternion x-y-z-w (reordered from the legacy file's w-x-y-z, or converted
        from the 2021 file's Unreal values).
    convention : str or None
        ``"unreal"`` if the map's values were converted from Unreal units (the 2021
        layout); None if the file gives metres, right-handed, and nothing was converted.
    """

    graph: rdflib.Graph
    map_iri: Optional[str]
    objects: dict[str, str] = field(default_factory=dict)
    dimensions: dict[str, tuple[float, float, float]] = field(default_factory=dict)
    dynamic: dict[str, bool] = field(default_factory=dict)
    initial_poses: PoseTable = field(default_factory=PoseTable.empty)
    convention: Optional[str] = None


def _dimensions(path: str, name: str, dims: list[Optional[rdflib.term.Node]]) -> tuple[float, float, float]:
    """Depth, width and height of object ``name``: finite, non-negative metres."""
    out: list[float] = []
    for prop, d in zip(DIMENSIONS, dims):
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
        number, or a transformation or pose individual whose translation/quaternion
        is not 3/4 finite numbers or whose quaternion is zero.
    """
    path = Path(path)
    try:
        size = path.stat().st_size
    except OSError as e:
        raise InvalidLog(str(path), "byte 0", f"expected a readable semantic map file, got {e.strerror}") from None
    graph = parse_rdfxml(path, source_of_file(path), size, "well-formed XML")

    maps = sorted(str(s) for s in graph.subjects(RDF.type, KNOWROB.SemanticEnvironmentMap))
    result = SemanticMap(graph=graph, map_iri=maps[0] if maps else None)
    unreal = _is_unreal(graph)
    if unreal:
        result.convention = "unreal"
    by_class = class_dimensions(graph, UNREAL_UNITS_PER_METRE if unreal else 1.0)

    for obj in sorted(set(graph.subjects(KNOWROB.describedInMap, None)), key=str):
        name = local_name(str(obj))
        classes = sorted(str(c) for c in graph.objects(obj, RDF.type) if c != _OWL_NAMED_INDIVIDUAL)
        # The map gives one class per object; sorting makes the pick stable if a file gives more.
        result.objects[name] = classes[0] if classes else str(_OWL_NAMED_INDIVIDUAL)
        dims: list[Optional[rdflib.term.Node]] = [graph.value(obj, KNOWROB[p]) for p in DIMENSIONS]
        if not all(d is not None for d in dims):
            dims = next((by_class[c] for c in classes if c in by_class), dims)
        if all(d is not None for d in dims):
            result.dimensions[name] = _dimensions(str(path), name, dims)
        flag = graph.value(obj, KNOWROB_U.dynamicEntity)
        if flag is not None:
            result.dynamic[name] = str(flag).strip().lower() in ("1", "true")

    names: list[str] = []
    poses: list[list[float]] = []
    for obj_iri, (_map, pose) in map_object_poses(graph, str(path)).items():
        names.append(local_name(obj_iri))
        poses.append(pose)
    if names:
        result.initial_poses = PoseTable.from_samples(names, np.zeros(len(names)), np.asarray(poses))
    return result


def _is_unreal(graph: rdflib.Graph) -> bool:
    """Tell whether the map is of the 2021 layout (``knowrob:pose`` individuals, Unreal units)."""
    return any(True for _ in graph.triples((None, KNOWROB.pose, None)))


def map_object_poses(graph: rdflib.Graph, path: str = "") -> dict[str, tuple[Optional[str], list[float]]]:
    """Pose of every object a semantic map in ``graph`` places, in either layout.

    Returns
    -------
    dict
        Object IRI to ``(map IRI or None, [x, y, z, qx, qy, qz, qw])``: metres, map
        frame, quaternion x-y-z-w (reordered from the legacy file's w-x-y-z; converted
        from the 2021 file's Unreal centimetres, left-handed); sorted by IRI. An object
        placed by a ``SemanticMapPerception`` keeps that pose.

    Raises
    ------
    InvalidLog
        A transformation or pose individual without both translation and quaternion, with
        other than 3/4 finite numbers, or with a zero quaternion (``path`` names the file).
    """
    out = pose_individual_poses(graph, path) if _is_unreal(graph) else {}
    out.update(perception_poses(graph, path))
    return dict(sorted(out.items()))
