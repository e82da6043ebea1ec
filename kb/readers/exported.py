"""Reading back an episode directory that ``kb export`` wrote (:func:`kb.export.export_episode_dir`).

``<dir>/graph.trig`` holds the episode's named graph, ``poses.csv`` or ``poses.parquet`` its
pose samples (track, t, x, y, z, qx, qy, qz, qw), ``episode.json`` its id, IRI, generation and
convention, and ``PointClouds/`` / ``Images/`` the objects' clouds and views when the episode
has them (read as a demonstration's, :mod:`kb.readers.perception`). Each file is checked as the memory needs it: a malformed one raises one
:class:`InvalidLog` naming the file and the line or field.
"""
from __future__ import annotations

import contextlib
import csv
import io
import json
import math
import warnings
from pathlib import Path
from typing import Any, Callable, Iterator, Optional

import rdflib
from rdflib.plugins.parsers.notation3 import BadSyntax

from kb.errors import InvalidLog
from kb.model import CONVENTIONS, EPISODE_ID, MAX_POSE_VALUE, Episode, PoseTable
from kb.readers._jsonstream import decode_text, position
from kb.readers._rdfxml import bad_iri, check_iris
from kb.readers.eventdata import time_from_timepoint
from kb.readers.perception import read_perception

__all__ = ["EXPORTED_GRAPH", "is_exported_graph", "read_exported"]

EXPORTED_GRAPH = "graph.trig"
_KR = "http://knowrob.org/kb/knowrob.owl#"
_TIMES = (rdflib.URIRef(_KR + "startTime"), rdflib.URIRef(_KR + "endTime"))
_HEADER = ["track", "t", "x", "y", "z", "qx", "qy", "qz", "qw"]


@contextlib.contextmanager
def _quiet_rdflib() -> Iterator[None]:
    """Silence the DeprecationWarnings rdflib 7.6's own Dataset parsers and serialisers raise."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", DeprecationWarning)
        yield


def is_exported_graph(path: Path) -> bool:
    """True for the ``graph.trig`` of an exported episode directory (with its ``episode.json``)."""
    return path.name == EXPORTED_GRAPH and (path.parent / "episode.json").is_file()


def _number(path: Path, line: int, column: int, text: str, limit: float) -> float:
    """A finite CSV number of at most ``limit`` in magnitude."""
    try:
        v = float(text)
    except ValueError:
        v = math.nan
    if not (math.isfinite(v) and abs(v) <= limit):
        raise InvalidLog(str(path), f"line {line}, column {column}",
                         f"expected a finite number of magnitude at most {limit:.4g}, got {text[:80]!r}")
    return v


def _csv_poses(path: Path) -> PoseTable:
    """The samples of a ``poses.csv`` (header :data:`kb.export.POSE_COLUMNS`)."""
    names, times, rows = [], [], []
    reader = csv.reader(io.StringIO(decode_text(path, path.read_bytes()), newline=""))
    try:
        header = next(reader, [])
        if header != _HEADER:
            raise InvalidLog(str(path), "line 1", f"expected the header {','.join(_HEADER)}, got {','.join(header)[:120]!r}")
        for r in reader:
            line = reader.line_num
            if len(r) != 9:
                raise InvalidLog(str(path), f"line {line}", f"expected 9 columns ({','.join(header)}), got {len(r)}")
            if not r[0]:
                raise InvalidLog(str(path), f"line {line}, column 1", "expected a track name, got ''")
            names.append(r[0])
            times.append(_number(path, line, 2, r[1], math.inf))
            rows.append([_number(path, line, k, v, MAX_POSE_VALUE) for k, v in enumerate(r[2:], start=3)])
    except csv.Error as e:
        raise InvalidLog(str(path), f"line {reader.line_num}", f"expected CSV, got: {e}") from None
    return PoseTable.from_samples(names, times, rows)


def _poses(d: Path) -> PoseTable:
    if (d / "poses.parquet").is_file():
        from kb.export import require_pyarrow

        table = require_pyarrow().parquet.read_table(d / "poses.parquet")
        cols = {n: table.column(n).to_numpy() for n in table.column_names if n != "track"}
        rows = [[cols[n][i] for n in ("x", "y", "z", "qx", "qy", "qz", "qw")] for i in range(table.num_rows)]
        return PoseTable.from_samples(table.column("track").to_pylist(), cols["t"], rows)
    if not (d / "poses.csv").is_file():
        return PoseTable.empty()
    return _csv_poses(d / "poses.csv")


def _meta(path: Path) -> dict[str, Any]:
    """The fields of ``episode.json``: an episode id, an IRI, a generation and a convention (or null)."""
    text = decode_text(path, path.read_bytes())
    try:
        meta = json.loads(text)
    except json.JSONDecodeError as e:
        raise InvalidLog(str(path), position(text, e.pos), f"expected JSON, got: {e.msg}") from None
    except (ValueError, RecursionError) as e:  # an integer of too many digits, arrays nested too deep
        raise InvalidLog(str(path), "line 1", f"expected JSON, got: {type(e).__name__}") from None
    if not isinstance(meta, dict):
        raise InvalidLog(str(path), "line 1", f"expected a JSON object, got {type(meta).__name__}")
    checks: dict[str, tuple[Callable[[Any], object], str]] = {
        "id": (lambda v: isinstance(v, str) and EPISODE_ID.match(v), "an episode id of 1-128 letters, digits, '_', '.', '-'"),
        "iri": (lambda v: isinstance(v, str) and not bad_iri(v), "an absolute IRI N-Triples can hold"),
        "generation": (lambda v: isinstance(v, str) and v.isprintable() and 0 < len(v) <= 64, "a generation name"),
        "convention": (lambda v: v is None or v in CONVENTIONS, f"null or one of {CONVENTIONS!r}"),
    }
    for key, (ok, what) in checks.items():
        v = meta.get(key, "exported" if key == "generation" else None if key == "convention" else ...)
        if not ok(v):
            got = "none" if v is ... else repr(v)[:120]
            raise InvalidLog(str(path), f"field {key}", f"expected {what}, got {got}")
    return {"convention": None, "generation": "exported", **meta}


def _graph(path: Path) -> rdflib.Graph:
    """The triples of the named graphs of a TriG file."""
    ds = rdflib.Dataset()
    text = decode_text(path, path.read_bytes())
    try:
        with _quiet_rdflib():
            ds.parse(data=text, format="trig", publicID=path.as_uri())
            quads = list(ds.quads((None, None, None, None)))
    except BadSyntax as e:
        raise InvalidLog(str(path), f"line {e.lines + 1}", f"expected TriG, got: {e._why}") from None
    except Exception as e:  # rdflib's parser raises BadSyntax and, on some input, AssertionError, IndexError ...
        raise InvalidLog(str(path), "line 1", f"expected TriG, got {type(e).__name__}: {str(e)[:200]}") from None
    graph = rdflib.Graph()
    for s, p, o, g in quads:
        if g is not None and g != rdflib.graph.DATASET_DEFAULT_GRAPH_ID:
            graph.add((s, p, o))
    if not len(graph):
        raise InvalidLog(str(path), "line 1", "expected a named graph with the episode's triples, got none")
    check_iris(graph, path)
    _check_times(path, graph)
    return graph


def _time(o: rdflib.term.Node) -> Optional[float]:
    """Seconds of a time literal or ``timepoint_<sec>`` IRI; None for another term; NaN when the literal is no usable number."""
    if isinstance(o, rdflib.URIRef):
        return time_from_timepoint(o)
    if not isinstance(o, rdflib.Literal):
        return None
    try:
        v = o.toPython()
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            return float(v)
    except (TypeError, ValueError, OverflowError):
        return math.nan
    try:  # a number written as a plain or ill-typed literal ("inf") is read as one downstream
        return float(str(o))
    except ValueError:
        return None


def _check_times(path: Path, graph: rdflib.Graph) -> None:
    """Every ``knowrob:startTime`` / ``endTime`` literal is a finite number (the catalog is JSON)."""
    for p in _TIMES:
        for s, o in graph.subject_objects(p):
            t = _time(o)
            if t is not None and not math.isfinite(t):
                raise InvalidLog(str(path), f"individual <{s}>",
                                 f"expected a finite time in seconds as knowrob:{p.rsplit('#', 1)[1]}, got {str(o)[:80]!r}")


def read_exported(graph_file: Path) -> Episode:
    """The episode of an exported directory, given its ``graph.trig``.

    Raises
    ------
    InvalidLog
        ``episode.json``, the TriG or ``poses.csv`` is malformed (file and line or field), or
        the TriG holds no named graph.
    """
    d = graph_file.parent
    try:
        meta = _meta(d / "episode.json")
        graph = _graph(graph_file)
    except OSError as e:
        raise InvalidLog(str(d), "", f"expected an exported episode (episode.json, graph.trig), got: {e}") from None
    seen = read_perception(graph_file, graph, meta["id"])
    return Episode(id=meta["id"], iri=meta["iri"], generation=meta["generation"], graph=graph,
                   poses=_poses(d), convention=meta["convention"], sources=[str(graph_file)],
                   warnings=seen.warnings, clouds=seen.clouds, images=seen.images)
