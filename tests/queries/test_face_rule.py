"""The face rule's two twins agree: ``kb.pose.face_of_vector`` and ``face_of_vector/2`` of
``queries/transform.pl``, on a grid with exact ties, zeros and signed zeros."""
from __future__ import annotations

import itertools
import shutil
import subprocess
from pathlib import Path

import pytest

from kb.pose import FACES, face_of_vector, faces_of_vectors

pytestmark = pytest.mark.prolog

TRANSFORM = Path(__file__).resolve().parents[2] / "queries" / "transform.pl"

# Every vector of {-1, -0.5, -0, 0, 0.5, 1}^3 but the (signed) zero ones: 208 directions.
VALUES = (-1.0, -0.5, -0.0, 0.0, 0.5, 1.0)
GRID = [list(v) for v in itertools.product(VALUES, repeat=3) if any(v)]


def _prolog(goal: str) -> subprocess.CompletedProcess[str]:
    swipl = shutil.which("swipl")
    if swipl is None:
        pytest.fail("SWI-Prolog (swipl) is not installed")
    load = f"load_files({str(TRANSFORM)!r}, [silent(true)])".replace('"', "'")
    return subprocess.run([swipl, "-g", f"{load}, {goal}", "-t", "halt"],
                          capture_output=True, text=True, timeout=60)


def _prolog_faces(vectors: list[list[float]]) -> list[str]:
    text = "[" + ", ".join("[" + ", ".join(repr(c) for c in v) + "]" for v in vectors) + "]"
    proc = _prolog(f"forall(member(V, {text}), (kb_transform:face_of_vector(V, F), format('~w~n', [F])))")
    assert proc.returncode == 0 and proc.stderr == "", proc.stdout + proc.stderr
    return proc.stdout.split()


def test_the_grid_has_ties_and_zeros() -> None:
    assert len(GRID) == 208
    assert [1.0, 1.0, 1.0] in GRID and [-0.0, 0.5, -0.5] in GRID and [0.0, -0.0, 1.0] in GRID


def test_python_and_prolog_name_the_same_face_for_every_vector() -> None:
    python = [face_of_vector(v) for v in GRID]
    assert _prolog_faces(GRID) == python
    assert faces_of_vectors(GRID) == python
    assert set(python) == set(FACES)


def test_ties_go_to_x_then_y_in_both() -> None:
    vectors = [[1.0, 1.0, 1.0], [-0.5, 0.5, -0.5], [0.0, -1.0, 1.0], [1.0, -0.0, -1.0], [0.0, -0.0, -2.0]]
    want = ["back", "front", "right-side", "back", "bottom"]
    assert [face_of_vector(v) for v in vectors] == want
    assert _prolog_faces(vectors) == want


def test_both_reject_the_zero_vector() -> None:
    with pytest.raises(ValueError, match="non-zero and finite"):
        face_of_vector([0.0, -0.0, 0.0])
    proc = _prolog("catch(kb_transform:face_of_vector([0.0, -0.0, 0.0], _), error(E, _), "
                   "(print(E), nl))")
    assert proc.stdout.strip() == "domain_error(non_zero_vector,[0.0,-0.0,0.0])", proc.stdout + proc.stderr
