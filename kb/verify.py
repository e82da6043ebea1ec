"""Checks a data dir against what was recorded at ingest, without changing it (``kb verify``).

The catalog and each committed episode version are the system of record: the
catalog must parse, every version directory it names must exist, and every file
whose sha256 ``meta.json`` records must still have it. Data dirs written before
checksums were recorded stay readable: their episodes are reported as "not
recorded" (a note, not a problem), and their pose columns are still checked for
consistency with the catalog. Derived files (``facts/``) are not checked: the
engine regenerates them when they are missing or torn.
"""
from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path

from kb.errors import CorruptStore
from kb.memory import EpisodeInfo, read_catalog
from kb.posestore import EmbeddedPoseStore, file_sha256

__all__ = ["Finding", "verify_data_dir"]


@dataclass(frozen=True)
class Finding:
    """One result of a check: ``ok``, ``note`` (nothing wrong) or ``problem``."""

    level: str
    episode: str
    path: str
    detail: str

    def __str__(self) -> str:
        where = f"{self.episode}: " if self.episode else ""
        return f"{self.level}: {where}{self.path}: {self.detail}" if self.path else f"{self.level}: {where}{self.detail}"


def _check_sums(d: Path, info: EpisodeInfo, sums: dict[str, str]) -> list[Finding]:
    found = []
    for rel, want in sorted(sums.items()):
        path = d / rel
        if not path.is_file():
            found.append(Finding("problem", info.id, str(path), "expected a file recorded at ingest, it is missing"))
            continue
        got = file_sha256(path)
        if got != want:
            found.append(Finding("problem", info.id, str(path), f"expected sha256 {want} as recorded at ingest, "
                                                                f"got {got}"))
    return found


def _check_episode(root: Path, info: EpisodeInfo) -> list[Finding]:
    d = root / "episodes" / info.dirname
    if not d.is_dir():
        return [Finding("problem", info.id, str(d), "expected the committed version directory, it is missing")]
    try:
        meta = json.loads((d / "meta.json").read_text())
        sums = meta.get("sha256") if isinstance(meta, dict) else None
    except (OSError, ValueError) as e:
        return [Finding("problem", info.id, str(d / "meta.json"), f"expected a JSON object, got: {e}")]
    found = []
    if sums is None:
        found.append(Finding("note", info.id, str(d), "checksums not recorded (ingested before they were)"))
    else:
        found += _check_sums(d, info, sums)
    if not found or found[0].level == "note":
        try:
            n = len(EmbeddedPoseStore().read(info.id, info.version, d))
        except CorruptStore as e:
            return found + [Finding("problem", info.id, e.path, e.detail)]
        if n != info.samples and (d / "poses").exists():
            found.append(Finding("problem", info.id, str(d / "poses"),
                                 f"expected {info.samples} pose samples as ingested, got {n}"))
    return found or [Finding("ok", info.id, "", f"{len(sums or {})} files match their checksums")]


def verify_data_dir(root: Path) -> list[Finding]:
    """Findings for the data dir ``root``; any with level ``problem`` means it is damaged."""
    root = Path(root)
    catalog = root / "catalog.json"
    if not catalog.exists():
        return [Finding("problem", "", str(catalog), "expected a catalog, it is missing")]
    try:
        infos = read_catalog(catalog)
    except CorruptStore as e:
        return [Finding("problem", "", e.path, e.detail)]
    found = []
    for key in sorted(infos):
        found += _check_episode(root, infos[key])
    return found
