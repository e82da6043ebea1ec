"""The perception files of a stored episode version: point clouds and images.

Inside ``episodes/<id>.<version>/``::

    clouds/<Object>.npy      float32, shape (N, 3), metres, map frame at t = 0
    images/<Object>_<k>.png  the PNG bytes as ingested

They are written into the version directory while it is staged, so they commit (and are
deleted) with the episode, and their sha256 goes into ``meta.json`` beside the graph's and the
poses', so ``kb verify`` checks them. The names a version holds are the ``clouds/`` and
``images/`` keys of its recorded checksums: a file missing from disk is a
:class:`~kb.errors.CorruptStore`, never a silently shorter answer.
"""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from kb.errors import CorruptStore
from kb.model import Episode
from kb.posestore import _save_npy, write_durably

__all__ = ["write_perception", "recorded_names", "load_cloud", "load_image"]


def write_perception(episode: Episode, staging: Path) -> dict[str, str]:
    """Write the episode's clouds and images under ``staging``; their sha256 by relative path."""
    sums: dict[str, str] = {}
    if episode.clouds:
        (staging / "clouds").mkdir()
    for name, points in sorted(episode.clouds.items()):
        arr = np.ascontiguousarray(np.asarray(points, dtype="<f4").reshape(-1, 3))
        sums[f"clouds/{name}.npy"] = _save_npy(staging / "clouds" / f"{name}.npy", arr)
    if episode.images:
        (staging / "images").mkdir()
    for name, data in sorted(episode.images.items()):
        sums[f"images/{name}.png"] = write_durably(staging / "images" / f"{name}.png", data)
    return sums


def recorded_names(version_dir: Path, folder: str) -> list[str]:
    """Stems of the files under ``folder`` (``clouds`` or ``images``) that ``meta.json`` records."""
    path = version_dir / "meta.json"
    try:
        sums = json.loads(path.read_text()).get("sha256") or {}
    except (OSError, ValueError, AttributeError) as e:
        raise CorruptStore(str(path), f"expected the JSON metadata of the version, got: {e}") from None
    prefix = folder + "/"
    return sorted(k[len(prefix):].rsplit(".", 1)[0] for k in sums if k.startswith(prefix))


def load_cloud(version_dir: Path, name: str) -> np.ndarray:
    """The stored cloud ``name``: shape (N, 3), float32 (memory-mapped); CorruptStore if damaged."""
    path = version_dir / "clouds" / f"{name}.npy"
    try:
        arr = np.load(path, mmap_mode="r", allow_pickle=False)
    except (OSError, ValueError) as e:
        raise CorruptStore(str(path), f"expected a float32 (N, 3) array, got: {e}") from None
    if arr.dtype != np.dtype("<f4") or arr.ndim != 2 or arr.shape[1] != 3:
        raise CorruptStore(str(path), f"expected a float32 (N, 3) array, got {arr.dtype} {arr.shape}")
    return arr


def load_image(version_dir: Path, name: str) -> bytes:
    """The stored PNG ``name``'s bytes; CorruptStore if it is missing."""
    path = version_dir / "images" / f"{name}.png"
    try:
        return path.read_bytes()
    except OSError as e:
        raise CorruptStore(str(path), f"expected the PNG recorded at ingest, got: {e.strerror}") from None
