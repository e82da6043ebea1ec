"""Both implementations of the pose predicates (C and ctypes) give the same answers."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from queries._native import NATIVE_LIB

pytestmark = pytest.mark.prolog
ROOT = Path(__file__).resolve().parents[2]
GOAL = ("member(T, [0.0, 0.05, 0.1, 'timepoint_5.742653', -1.0]), "
        "(actor_pose('RvYS', 'RightHand_uNGy', T, P) -> true ; P = none), "
        "actor_trajectory('RvYS', 'LeftHand_xyrY', 0.0, 0.05, Tr), length(Tr, N)")


def _answers(data_dir: Path, native: bool) -> list:
    env = dict(os.environ, KB_NATIVE_POSES="1" if native else "0")
    out = subprocess.run([sys.executable, "-m", "server.cli", "--data-dir", str(data_dir), "query", "--json", GOAL],
                         capture_output=True, text=True, env=env, cwd=ROOT, check=True)
    return json.loads(out.stdout)


def test_native_library_is_built() -> None:
    assert NATIVE_LIB.exists(), "run 'make native' (part of make setup)"


def test_engine_uses_native_by_default(engine: object) -> None:
    assert engine._pt.native is not None  # type: ignore[attr-defined]
    assert engine._pt.native.count() > 0  # type: ignore[attr-defined]


def test_c_and_ctypes_agree(real_memory: object) -> None:
    data_dir = Path(real_memory.root)  # type: ignore[attr-defined]
    native, fallback = _answers(data_dir, True), _answers(data_dir, False)
    assert native == fallback
    poses = [a["P"] for a in native]
    assert poses[4] == "none"  # before the first sample
    assert [round(v, 5) for v in poses[0]] == [-2.77, -1.71, 0.97, -0.68301, 0.18301, -0.68301, 0.18302]
    assert native[0]["N"] == 3  # ticks 0, 0.0223, 0.0491 lie in [0, 0.05]
