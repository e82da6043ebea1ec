"""Reading back an episode directory that ``kb export`` wrote (:func:`kb.export.export_episode_dir`).

``<dir>/graph.trig`` holds the episode's named graph, ``poses.csv`` or ``poses.parquet`` its
pose samples (track, t, x, y, z, qx, qy, qz, qw), ``episode.json`` its id, IRI, generation and
convention.
"""
from __future__ import annotations

import contextlib
import csv
import json
import warnings
from pathlib import Path
from typing import Iterator

import rdflib

from kb.errors import InvalidLog
from kb.model import Episode, PoseTable

__all__ = ["EXPORTED_GRAPH", "is_exported_graph", "read_exported"]

EXPORTED_GRAPH = "graph.trig"


@contextlib.contextmanager
def _quiet_rdflib() -> Iterator[None]:
    """Silence the DeprecationWarnings rdflib 7.6's own Dataset parsers and serialisers raise."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        yield


def is_exported_graph(path: Path) -> bool:
    """True for the ``graph.trig`` of an exported episode directory (with its ``episode.json``)."""
    return path.name == EXPORTED_GRAPH and (path.parent / "episode.json").is_file()


def _poses(d: Path) -> PoseTable:
    if (d / "poses.parquet").is_file():
        from kb.export import require_pyarrow

        table = require_pyarrow().parquet.read_table(d / "poses.parquet")
        cols = {n: table.column(n).to_numpy() for n in table.column_names if n != "track"}
        rows = [[cols[n][i] for n in ("x", "y", "z", "qx", "qy", "qz", "qw")] for i in range(table.num_rows)]
        return PoseTable.from_samples(table.column("track").to_pylist(), cols["t"], rows)
    if not (d / "poses.csv").is_file():
        return PoseTable.empty()
    names, times, rows = [], [], []
    with open(d / "poses.csv", newline="") as f:
        reader = csv.reader(f)
        header = next(reader, [])
        for line, r in enumerate(reader, start=2):
            if len(r) != 9:
                raise InvalidLog(str(d / "poses.csv"), f"line {line}",
                                 f"expected 9 columns ({','.join(header)}), got {len(r)}")
            names.append(r[0])
            times.append(float(r[1]))
            rows.append([float(v) for v in r[2:]])
    return PoseTable.from_samples(names, times, rows)


def read_exported(graph_file: Path) -> Episode:
    """The episode of an exported directory, given its ``graph.trig``.

    Raises
    ------
    InvalidLog
        ``episode.json`` or the TriG cannot be read, or the TriG holds no named graph.
    """
    d = graph_file.parent
    try:
        meta = json.loads((d / "episode.json").read_text())
        ds = rdflib.Dataset()
        with _quiet_rdflib():
            ds.parse(graph_file, format="trig")
            quads = list(ds.quads((None, None, None, None)))
    except (OSError, ValueError) as e:
        raise InvalidLog(str(d), "", f"expected an exported episode (episode.json, graph.trig), got: {e}") from None
    graph = rdflib.Graph()
    for s, p, o, g in quads:
        if g is not None and g != rdflib.graph.DATASET_DEFAULT_GRAPH_ID:
            graph.add((s, p, o))
    if not len(graph):
        raise InvalidLog(str(graph_file), "", "expected a named graph with the episode's triples, got none")
    return Episode(id=meta["id"], iri=meta["iri"], generation=meta.get("generation", "exported"), graph=graph,
                   poses=_poses(d), convention=meta.get("convention"), sources=[str(graph_file)])
