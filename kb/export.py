"""Exports of a stored episode: its graph in RDF formats, its poses as CSV or Parquet, a directory of both.

An exported directory ``<out>/<id>/`` holds ``graph.trig`` (the episode's named graph),
``poses.csv`` (or ``poses.parquet``), ``episode.json`` (id, IRI, generation, convention) and,
when the episode has them, its objects' clouds and views as a demonstration holds them
(``PointClouds/<Object>.ply``, ``Images/<Object>_<k>.png``);
:func:`kb.readers.exported.read_exported` reads it back, and ``kb ingest`` finds it.
Parquet goes through pyarrow, an optional dependency (``pip install 'episodic-kb[parquet]'``).
"""
from __future__ import annotations

import io
import json
from pathlib import Path
from typing import Any

import numpy as np

from kb._mongo_poses import LazyPoseTable
from kb.memory import Memory, graph_iri
from kb.model import PoseTable
from kb.readers.ply import ply_bytes
from kb.sparql import serialize_ntriples

__all__ = ["GRAPH_EXPORTS", "POSE_COLUMNS", "POSE_EXPORTS", "export_episode_dir", "export_graph",
           "export_poses", "poses_csv", "require_pyarrow"]

#: RDF export formats: name -> media type.
GRAPH_EXPORTS: dict[str, str] = {"turtle": "text/turtle", "trig": "application/trig",
                                 "nquads": "application/n-quads", "jsonld": "application/ld+json"}
#: Pose export formats: name -> media type.
POSE_EXPORTS: dict[str, str] = {"csv": "text/csv", "parquet": "application/vnd.apache.parquet"}
#: Columns of a pose export: track, seconds since the episode's start, metres (map frame), quaternion x-y-z-w.
POSE_COLUMNS = ("track", "t", "x", "y", "z", "qx", "qy", "qz", "qw")


def export_graph(memory: Memory, episode: str, fmt: str = "turtle") -> bytes:
    """The episode's graph in ``fmt`` (a key of :data:`GRAPH_EXPORTS`), every literal as stored.

    Turtle holds the triples; TriG, N-Quads and JSON-LD name the graph ``graph_iri(id)``.
    """
    if fmt not in GRAPH_EXPORTS:
        raise ValueError(f"expected a graph format among {sorted(GRAPH_EXPORTS)!r}, got {fmt!r}")
    info = memory.info(episode)
    return serialize_ntriples(memory.episode_dir(info.id) / "graph.nt", fmt, graph_iri(info.id))


def _track_column(poses: PoseTable) -> np.ndarray:
    return np.repeat(np.asarray(poses.tracks, dtype=object), np.diff(poses.offsets))


def poses_csv(poses: PoseTable) -> bytes:
    """Pose samples as CSV with the header :data:`POSE_COLUMNS`, values exact to float32/float64."""
    out = io.StringIO()
    out.write(",".join(POSE_COLUMNS) + "\n")
    for name, t, row in zip(_track_column(poses), poses.times.tolist(), poses.poses):
        quoted = f'"{name}"' if ("," in name or '"' in name) else name
        out.write(f"{quoted},{t!r}," + ",".join("%.9g" % v for v in row) + "\n")
    return out.getvalue().encode()


def require_pyarrow() -> Any:
    """The pyarrow module; raises :class:`ImportError` naming what to install when it is missing."""
    try:
        import pyarrow
        import pyarrow.parquet  # noqa: F401
    except ImportError:
        raise ImportError("expected pyarrow for Parquet, got none; pip install 'episodic-kb[parquet]' "
                          "or export CSV") from None
    return pyarrow


def export_poses(memory: Memory, episode: str, fmt: str = "csv") -> bytes:
    """The episode's pose samples as ``csv`` or ``parquet`` (columns :data:`POSE_COLUMNS`)."""
    poses = memory.poses(episode)
    if isinstance(poses, LazyPoseTable):  # MongoDB: an export reads every sample
        poses = poses.read_all()
    if fmt == "csv":
        return poses_csv(poses)
    if fmt != "parquet":
        raise ValueError(f"expected a pose format among {sorted(POSE_EXPORTS)!r}, got {fmt!r}")
    pa = require_pyarrow()
    cols: dict[str, Any] = {"track": pa.array(_track_column(poses).tolist(), pa.string()),
                            "t": pa.array(poses.times, pa.float64())}
    for k, name in enumerate(POSE_COLUMNS[2:]):
        cols[name] = pa.array(np.ascontiguousarray(poses.poses[:, k]), pa.float32())
    sink = pa.BufferOutputStream()
    pa.parquet.write_table(pa.table(cols), sink)
    return bytes(sink.getvalue().to_pybytes())


def export_episode_dir(memory: Memory, episode: str, out: Path, poses_format: str = "csv") -> Path:
    """Write ``<out>/<id>/`` (``graph.trig``, ``poses.<fmt>``, ``episode.json``, clouds, images); returns it."""
    info = memory.info(episode)
    d = Path(out) / info.id
    d.mkdir(parents=True, exist_ok=True)
    (d / "graph.trig").write_bytes(export_graph(memory, info.id, "trig"))
    (d / f"poses.{poses_format}").write_bytes(export_poses(memory, info.id, poses_format))
    meta = {"id": info.id, "iri": info.iri, "generation": info.generation, "convention": info.convention}
    (d / "episode.json").write_text(json.dumps(meta, indent=1) + "\n")
    _export_perception(memory, info.id, d)
    return d


def _export_perception(memory: Memory, episode: str, d: Path) -> None:
    """The episode's clouds as binary PLY under ``PointClouds/`` and its views under ``Images/``."""
    for folder, files in (("PointClouds", {f"{name}.ply": ply_bytes(points)
                                            for name, points in memory.point_clouds(episode).items()}),
                          ("Images", {f"{name}.png": data for name, data in memory.images(episode).items()})):
        if files:
            (d / folder).mkdir(exist_ok=True)
        for name, data in files.items():
            (d / folder / name).write_bytes(data)
