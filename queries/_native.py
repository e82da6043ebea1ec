"""Pose lookups in C (queries/native/kb_pose.c), when the library has been built.

``make native`` (part of ``make setup``) compiles ``queries/native/_build/kb_pose.so``.
Without it the engine uses the ctypes version in :mod:`queries._foreign`.
"""
from __future__ import annotations

import ctypes
from pathlib import Path
from typing import Any, Callable, Iterable

import numpy as np

from kb.model import PoseTable

__all__ = ["NativePoses", "NATIVE_LIB"]

NATIVE_LIB = Path(__file__).resolve().parent / "native" / "_build" / "kb_pose.so"


class NativePoses:
    """Registers the C pose predicates and feeds them the memory's pose columns.

    Parameters
    ----------
    tables : callable
        Maps an episode tag to its :class:`kb.model.PoseTable`.
    path : Path
        The compiled library.
    """

    def __init__(self, tables: Callable[[str], PoseTable], path: Path = NATIVE_LIB) -> None:
        self.tables = tables
        self.lib = ctypes.CDLL(str(path), mode=ctypes.RTLD_GLOBAL)
        self.lib.kb_pose_register.argtypes = [ctypes.c_char_p, ctypes.c_char_p, ctypes.c_void_p,
                                              ctypes.c_void_p, ctypes.c_size_t]
        self.lib.kb_pose_register.restype = ctypes.c_int
        self.lib.kb_pose_count.restype = ctypes.c_size_t
        self._alive: list[Any] = []   # the arrays whose memory C points into
        if not self.lib.kb_pose_install():
            raise RuntimeError(f"expected {path} to register its foreign predicates, SWI-Prolog refused")

    def clear(self) -> None:
        """Drop every registration, then the arrays (in that order)."""
        self.lib.kb_pose_clear()
        self._alive = []

    def register(self, tags: Iterable[str]) -> int:
        """Register every track of the given episodes; returns the number of tracks registered."""
        n = 0
        for tag in tags:
            table = self.tables(tag)
            times = np.ascontiguousarray(table.times, dtype="<f8")
            poses = np.ascontiguousarray(table.poses, dtype="<f4")
            self._alive += [times, poses]
            for k, track in enumerate(table.tracks):
                a, b = int(table.offsets[k]), int(table.offsets[k + 1])
                if b <= a:
                    continue
                ok = self.lib.kb_pose_register(tag.encode(), track.encode(),
                                               times.ctypes.data + 8 * a, poses.ctypes.data + 28 * a, b - a)
                if not ok:
                    raise MemoryError("expected room for another pose track in the C table, allocation failed")
                n += 1
        return n

    def count(self) -> int:
        """Tracks registered."""
        return int(self.lib.kb_pose_count())
