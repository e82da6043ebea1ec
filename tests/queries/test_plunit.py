"""Run every plunit file ``queries/<name>.plt`` and ``queries/params/<name>.plt`` beside its ``.pl``.

Each .plt is loaded after its .pl in a fresh ``swipl`` and its tests run;
the pytest test fails with plunit's output if any test fails or errs, or
if the file does not load cleanly. Tests marked ``blocked(Reason)`` in a
.plt (known bugs) are reported by plunit and do not fail the run.
"""
from __future__ import annotations

import shutil
import subprocess
from pathlib import Path

import pytest

QUERIES = Path(__file__).resolve().parents[2] / "queries"
PLT_FILES = sorted(QUERIES.glob("*.plt")) + sorted(QUERIES.glob("params/*.plt"))

pytestmark = pytest.mark.prolog


def _goal(plt: Path) -> str:
    pl = plt.with_suffix(".pl")
    return (f"load_files({str(pl)!r}, [silent(true)]), "
            f"load_files({str(plt)!r}, [silent(true)]), run_tests").replace('"', "'")


def test_every_plt_has_a_pl() -> None:
    assert PLT_FILES, f"expected .plt files in {QUERIES}"
    assert [p.name for p in PLT_FILES if not p.with_suffix(".pl").exists()] == []


@pytest.mark.parametrize("plt", PLT_FILES, ids=[p.relative_to(QUERIES).with_suffix("").as_posix() for p in PLT_FILES])
def test_plunit(plt: Path) -> None:
    swipl = shutil.which("swipl")
    if swipl is None:
        pytest.fail("SWI-Prolog (swipl) is not installed")
    proc = subprocess.run(
        [swipl, "-g", _goal(plt), "-t", "halt"],
        capture_output=True, text=True, timeout=120, cwd=QUERIES.parent,
    )
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"plunit failed for {plt.name} (exit {proc.returncode}):\n{out}"
    # A clause that does not load (syntax error, undefined in a directive) is
    # only a warning/error line, not a failed test: catch it too.
    bad = [line for line in out.splitlines() if line.startswith(("ERROR", "Warning"))]
    assert bad == [], f"{plt.name} loaded or ran with errors/warnings:\n{out}"
    assert "passed" in out, out
