"""Pose lookups as raw SWI-Prolog foreign predicates (ctypes, no pyswip term conversion).

pyswip's generic foreign wrapper converts every argument to Python objects and
builds the 7-float answer term by term: about 31 µs a call. Going through the C
API directly (read two atoms and a float, answer with one ``PL_unify_term``
call) costs a few µs, which matters for joins that call ``actor_pose/4``
thousands of times.
"""
from __future__ import annotations

import ctypes
from typing import Any, Callable, Optional

import numpy as np

from kb.model import PoseTable

__all__ = ["PoseForeign"]

_term_t = ctypes.c_size_t
_atom_t = ctypes.c_size_t
_PL_FLOAT = 5
_PL_LIST = 12


class PoseForeign:
    """Registers ``user:kb_pose_at/4`` and ``user:kb_pose_range/5``.

    Parameters
    ----------
    lib : ctypes.CDLL
        The loaded libswipl (pyswip's ``core._lib``).
    tables : callable
        Maps an episode tag (str) to its :class:`kb.model.PoseTable`.
    """

    def __init__(self, lib: Any, tables: Callable[[str], PoseTable]) -> None:
        # A handle of our own: setting argtypes must not change the function objects pyswip uses.
        lib = ctypes.CDLL(lib._name, mode=ctypes.RTLD_GLOBAL)
        self.lib = lib
        self.tables = tables
        self._cache: dict[tuple[int, int], Optional[tuple[np.ndarray, np.ndarray]]] = {}
        lib.PL_get_atom.argtypes = [_term_t, ctypes.POINTER(_atom_t)]
        lib.PL_get_atom.restype = ctypes.c_int
        lib.PL_atom_chars.argtypes = [_atom_t]
        lib.PL_atom_chars.restype = ctypes.c_char_p
        lib.PL_get_float.argtypes = [_term_t, ctypes.POINTER(ctypes.c_double)]
        lib.PL_get_float.restype = ctypes.c_int
        lib.PL_unify_term.restype = ctypes.c_int
        lib.PL_unify_nil.argtypes = [_term_t]
        lib.PL_unify_nil.restype = ctypes.c_int
        self._a1 = _atom_t()
        self._a2 = _atom_t()
        self._f = ctypes.c_double()
        proto4 = ctypes.CFUNCTYPE(ctypes.c_size_t, _term_t, _term_t, _term_t, _term_t)
        proto5 = ctypes.CFUNCTYPE(ctypes.c_size_t, _term_t, _term_t, _term_t, _term_t, _term_t)
        self._at = proto4(self._pose_at)
        self._range = proto5(self._pose_range)
        lib.PL_register_foreign_in_module.restype = ctypes.c_int
        for name, arity, fn in (("kb_pose_at", 4, self._at), ("kb_pose_range", 5, self._range)):
            ok = lib.PL_register_foreign_in_module(b"user", name.encode(), ctypes.c_int(arity),
                                                   ctypes.cast(fn, ctypes.c_void_p), ctypes.c_int(0))
            if not ok:
                raise RuntimeError(f"expected to register foreign predicate {name}/{arity}, SWI-Prolog refused")

    def clear(self) -> None:
        """Forget cached tracks (atom handles may be reused after facts are unloaded)."""
        self._cache.clear()

    def _track(self, tag_t: int, track_t: int) -> Optional[tuple[np.ndarray, np.ndarray]]:
        lib = self.lib
        if not lib.PL_get_atom(tag_t, ctypes.byref(self._a1)) or not lib.PL_get_atom(track_t, ctypes.byref(self._a2)):
            return None
        key = (self._a1.value, self._a2.value)
        try:
            return self._cache[key]
        except KeyError:
            pass
        tag = lib.PL_atom_chars(self._a1).decode()
        track = lib.PL_atom_chars(self._a2).decode()
        try:
            table = self.tables(tag)
        except Exception:
            return None
        k = table.track_index(track)
        found = None
        if k is not None:
            a, b = int(table.offsets[k]), int(table.offsets[k + 1])
            found = (table.times[a:b], table.poses[a:b])
        self._cache[key] = found
        return found

    def _pose_at(self, tag_t: int, track_t: int, time_t: int, pose_t: int) -> int:
        try:
            found = self._track(tag_t, track_t)
            if found is None or not self.lib.PL_get_float(time_t, ctypes.byref(self._f)):
                return 0
            times, poses = found
            i = int(times.searchsorted(self._f.value, side="right")) - 1
            if i < 0:
                return 0
            x, y, z, qx, qy, qz, qw = poses[i].tolist()
            d = ctypes.c_double
            return int(self.lib.PL_unify_term(
                _term_t(pose_t), ctypes.c_int(_PL_LIST), ctypes.c_int(7),
                ctypes.c_int(_PL_FLOAT), d(x), ctypes.c_int(_PL_FLOAT), d(y), ctypes.c_int(_PL_FLOAT), d(z),
                ctypes.c_int(_PL_FLOAT), d(qx), ctypes.c_int(_PL_FLOAT), d(qy), ctypes.c_int(_PL_FLOAT), d(qz),
                ctypes.c_int(_PL_FLOAT), d(qw)))
        except Exception:  # an exception must not cross into C
            return 0

    def _pose_range(self, tag_t: int, track_t: int, t0_t: int, t1_t: int, flat_t: int) -> int:
        try:
            found = self._track(tag_t, track_t)
            if found is None:
                return int(self.lib.PL_unify_nil(flat_t))
            f0, f1 = ctypes.c_double(), ctypes.c_double()
            if not self.lib.PL_get_float(t0_t, ctypes.byref(f0)) or not self.lib.PL_get_float(t1_t, ctypes.byref(f1)):
                return 0
            times, poses = found
            lo = int(times.searchsorted(f0.value, side="left"))
            hi = int(times.searchsorted(f1.value, side="right"))
            rows = np.concatenate([np.asarray(times[lo:hi])[:, None], np.asarray(poses[lo:hi], dtype=np.float64)], axis=1)
            values = rows.ravel().tolist()
            if not values:
                return int(self.lib.PL_unify_nil(flat_t))
            args: list[Any] = [_term_t(flat_t), ctypes.c_int(_PL_LIST), ctypes.c_int(len(values))]
            for v in values:
                args += [ctypes.c_int(_PL_FLOAT), ctypes.c_double(v)]
            if len(args) > 4000:  # keep the varargs call small; build long lists in chunks instead
                return self._unify_long(flat_t, values)
            return int(self.lib.PL_unify_term(*args))
        except Exception:
            return 0

    def _unify_long(self, flat_t: int, values: list[float]) -> int:
        lib = self.lib
        lib.PL_new_term_ref.restype = _term_t
        lib.PL_copy_term_ref.argtypes = [_term_t]
        lib.PL_copy_term_ref.restype = _term_t
        lib.PL_unify_list.argtypes = [_term_t, _term_t, _term_t]
        lib.PL_unify_float.argtypes = [_term_t, ctypes.c_double]
        tail = lib.PL_copy_term_ref(flat_t)
        head = lib.PL_new_term_ref()
        for v in values:
            if not lib.PL_unify_list(tail, head, tail) or not lib.PL_unify_float(head, v):
                return 0
        return int(lib.PL_unify_nil(tail))
