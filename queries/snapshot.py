"""Snapshots of the compiled facts: one ``.qlf`` pair for the first of the catalog's episode files.

Each episode's facts are compiled into two ``.qlf`` files of their own (queries/mirror.py), so
that an ingest or a delete touches one episode's files only. Loading 1,800 small files costs
about a fifth more than loading the same clauses from one file per part (1.33 s against 1.08 s
for the 1.65 M triples of 900 episodes). ``kb compact`` (:func:`build`) compiles the episodes'
fact files of the current catalog, in its order (by episode id), into one pair:
``snapshot-<digest>.qlf`` (the rest) and ``snapshot-<digest>.t.qlf`` (the ``triple/3``
clauses), each with its checksum, and a manifest ``snapshot-<digest>.json`` naming the files it
covers.

An engine that opens a memory loads the TBox file, then the snapshot that covers the longest
prefix of the episode files it wants (:func:`find`), then the files after that prefix one by
one: every predicate's clauses come in the same order as from the files alone. (The TBox file is
in no snapshot: it is made from every episode's schema, so each ingest changes it.) Episodes
ingested after a compaction whose ids sort after the covered ones come after the prefix, and the
snapshot stays in use; an episode whose id sorts among the covered ones, a delete or a new
version of a covered episode ends it: the engine then loads the files alone and removes the
snapshot (:func:`collect`), until the next ``kb compact``.

A snapshot is written as the episodes' files are: to private names first, its checksums recorded
before its ``.qlf`` files are renamed into place. The manifest comes first, so that a concurrent
:func:`collect` keeps the files being renamed; a snapshot whose ``.qlf`` files are missing or do
not match their checksums is not used.
"""
from __future__ import annotations

import hashlib
import json
import os
import subprocess
from dataclasses import dataclass
from pathlib import Path
from typing import Iterable, Optional

from kb.errors import QueryError
from queries import _plterm as pt
from queries.mirror import (SNAPSHOT_PREFIX as PREFIX, atomic_write, fact_compile_goal, place_parts, qlf_matches,
                            triple_part)

__all__ = ["Snapshot", "build", "find", "collect", "is_prefix"]


@dataclass(frozen=True)
class Snapshot:
    """A snapshot in ``dir``: its stem and the names of the fact files it covers, in their order."""

    dir: Path
    stem: str
    covers: tuple[str, ...]

    @property
    def source(self) -> Path:
        """The name its rest part is recorded under (``.qlf``, ``.qlfsum``); never written itself."""
        return self.dir / f"{self.stem}.pl"

    @property
    def parts(self) -> tuple[Path, Path]:
        """The two compiled files: the rest and the ``triple/3`` clauses."""
        return self.source.with_suffix(".qlf"), triple_part(self.source).with_suffix(".qlf")


def _stem(names: Iterable[str]) -> str:
    return PREFIX + hashlib.sha256("\n".join(names).encode()).hexdigest()[:16]


def _manifests(dir: Path) -> list[Snapshot]:
    """Every snapshot in ``dir`` whose manifest reads and names it (complete or not)."""
    out = []
    for m in dir.glob(f"{PREFIX}*.json"):
        try:
            covers = tuple(json.loads(m.read_text())["covers"])
        except (OSError, ValueError, KeyError, TypeError):
            continue
        if covers and all(isinstance(c, str) for c in covers) and m.stem == _stem(covers):
            out.append(Snapshot(dir, m.stem, covers))
    return out


def is_prefix(snap: Snapshot, wanted: list[Path]) -> bool:
    """Whether the files ``snap`` covers are the first of ``wanted``, in their order."""
    names = tuple(f.name for f in wanted[:len(snap.covers)])
    return names == snap.covers and all(f.parent == snap.dir for f in wanted[:len(snap.covers)])


def find(dir: Path, wanted: list[Path]) -> Optional[Snapshot]:
    """The complete snapshot in ``dir`` that covers the longest prefix of ``wanted``, or None."""
    fits = [s for s in _manifests(dir) if is_prefix(s, wanted)]
    for snap in sorted(fits, key=lambda s: -len(s.covers)):
        if qlf_matches(snap.source) and qlf_matches(triple_part(snap.source)):
            return snap
    return None


def collect(dir: Path, wanted: list[Path]) -> None:
    """Remove the files of every snapshot in ``dir`` that covers no prefix of ``wanted`` (it can never be used
    again: a covered episode is gone or has a new version), and those without a manifest that reads."""
    keep = {s.stem for s in _manifests(dir) if is_prefix(s, wanted)}
    for f in dir.glob(f"{PREFIX}*"):
        if f.name.split(".", 1)[0] not in keep:
            f.unlink(missing_ok=True)


def build(dir: Path, files: list[Path]) -> Snapshot:
    """Compile the fact files ``files`` (sources in ``dir``, in their order) into one snapshot; return it."""
    if not files:
        raise ValueError("expected fact files to compile into a snapshot, got none")
    snap = Snapshot(dir, _stem(f.name for f in files), tuple(f.name for f in files))
    atomic_write(dir / f"{snap.stem}.json", json.dumps({"covers": list(snap.covers)}))
    stub, tstub = dir / f".{snap.stem}.{os.getpid()}.pl", dir / f".{snap.stem}.t.{os.getpid()}.pl"
    goal = fact_compile_goal(f"fact_compile:compile_fact_union([{', '.join(pt.atom(str(f)) for f in files)}], "
                             f"{pt.atom(str(stub))}, {pt.atom(str(tstub))})")
    try:
        proc = subprocess.run(["swipl", "-q", "--nosignals", "-g", goal, "-t", "halt"],
                              capture_output=True, text=True, check=False)
        if proc.returncode != 0:
            raise QueryError(goal[:200], f"expected the snapshot to compile, swipl said: {proc.stderr.strip()[:2000]}")
        place_parts(snap.source, stub, tstub)
    finally:
        for compiled in (stub, tstub):
            compiled.unlink(missing_ok=True)
            compiled.with_suffix(".qlf").unlink(missing_ok=True)
    return snap
