"""A torn or tampered data dir: a clear error naming the file, a rebuild of derived files, ``kb verify``;
and two fact formats (two code versions) on one data dir."""
from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

from kb.errors import CorruptStore
from kb.memory import Memory
from kb.settings import Settings
from kb.verify import verify_data_dir
from queries.mirror import STALE_FORMAT_S, Mirror
from tests.conftest import ROBCOG_2016, ROBCOG_RVYS, ingest_paths

ROOT = Path(__file__).resolve().parents[2]


def _kb(data_dir: Path, *args: str) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-m", "server.cli", "--data-dir", str(data_dir), *args],
                          capture_output=True, text=True, env=env, timeout=300)


@pytest.fixture
def stored(settings: Settings) -> Memory:
    m = Memory(settings)
    ingest_paths(m, ROBCOG_2016, ROBCOG_RVYS)
    return m


def _problems(root: Path) -> list[str]:
    return [str(f) for f in verify_data_dir(root) if f.level == "problem"]


def test_a_clean_data_dir_verifies(stored: Memory) -> None:
    findings = verify_data_dir(stored.root)
    assert [(f.level, f.episode) for f in findings] == [("ok", "RvYS"), ("ok", "u_0"), ("ok", "u_1")]
    assert "5 files match their checksums" in str(findings[0])


def test_cli_verify_exit_codes(stored: Memory) -> None:
    r = _kb(stored.root, "verify")
    assert r.returncode == 0, r.stdout + r.stderr
    assert "3 checks, 0 problems" in r.stdout
    poses = stored.episode_dir("RvYS") / "poses" / "poses.npy"
    data = bytearray(poses.read_bytes())
    data[-1] ^= 0xFF  # same size, one value changed: only the checksum sees it
    poses.write_bytes(bytes(data))
    r = _kb(stored.root, "verify")
    assert r.returncode == 1
    assert f"problem: RvYS: {poses}: expected sha256" in r.stdout
    assert "1 problems" in r.stdout


def test_truncated_catalog_is_a_clear_error(stored: Memory) -> None:
    cat = stored.catalog_path
    cat.write_bytes(cat.read_bytes()[:100])
    with pytest.raises(CorruptStore, match=r"catalog\.json: expected a JSON catalog") as e:
        Memory(stored.settings)
    assert e.value.path == str(cat)
    assert _problems(stored.root) == [f"problem: {cat}: {e.value.detail}"]
    assert len(list((stored.root / "episodes").iterdir())) == 3  # nothing collected


def test_tampered_catalog_entry_is_a_clear_error(stored: Memory) -> None:
    data = json.loads(stored.catalog_path.read_text())
    del data["episodes"]["u_0"]["version"]
    stored.catalog_path.write_text(json.dumps(data))
    with pytest.raises(CorruptStore, match=r"catalog\.json: expected catalog entries"):
        Memory(stored.settings)


def test_truncated_pose_column_is_a_clear_error(stored: Memory) -> None:
    d = stored.episode_dir("RvYS") / "poses"
    for name in ("poses.npy", "times.npy", "offsets.npy"):
        path = d / name
        whole = path.read_bytes()
        path.write_bytes(whole[: len(whole) - 20])
        with pytest.raises(CorruptStore, match=rf"{name}: expected a readable pose column") as e:
            Memory(stored.settings).poses("RvYS")
        assert e.value.path == str(path)
        assert any(str(path) in p for p in _problems(stored.root))
        path.write_bytes(whole)
    assert _problems(stored.root) == []


def test_pose_columns_that_disagree_with_the_catalog(stored: Memory) -> None:
    # Consistent columns of fewer samples than ingested (e.g. from another version): no silent answer.
    import numpy as np

    d = stored.episode_dir("RvYS") / "poses"
    offsets = np.load(d / "offsets.npy")
    n = int(offsets[-1])
    np.save(d / "times.npy", np.load(d / "times.npy")[: n - 1])
    np.save(d / "poses.npy", np.load(d / "poses.npy")[: n - 1])
    offsets[-1] = n - 1
    np.save(d / "offsets.npy", offsets)
    with pytest.raises(CorruptStore, match=rf"expected {n} pose samples as ingested, got {n - 1}"):
        Memory(stored.settings).poses("RvYS")
    meta = json.loads((stored.episode_dir("RvYS") / "meta.json").read_text())
    del meta["sha256"]  # as an old data dir: the count still catches it
    (stored.episode_dir("RvYS") / "meta.json").write_text(json.dumps(meta))
    assert _problems(stored.root) == [f"problem: RvYS: {d}: expected {n} pose samples as ingested, got {n - 1}"]


def test_truncated_graph_is_a_clear_error(stored: Memory) -> None:
    path = stored.episode_dir("u_0") / "graph.nt"
    lines = path.read_bytes().splitlines(keepends=True)
    path.write_bytes(b"".join(lines[:-3]))  # at a line boundary: parses, but short
    with pytest.raises(CorruptStore, match=r"graph\.nt: expected \d+ triples as ingested, got \d+"):
        Memory(stored.settings).graph("u_0")
    path.write_bytes(b"".join(lines)[:-30])  # mid-line
    with pytest.raises(CorruptStore, match=r"graph\.nt: expected N-Triples"):
        Memory(stored.settings).graph("u_0")
    assert [p.split(": ")[2] for p in _problems(stored.root)] == [str(path)]


def test_missing_files_are_problems(stored: Memory) -> None:
    (stored.episode_dir("u_0") / "poses" / "tracks.json").unlink()
    gone = stored.episode_dir("u_1")
    for f in sorted(gone.rglob("*"), reverse=True):
        f.rmdir() if f.is_dir() else f.unlink()
    gone.rmdir()
    assert _problems(stored.root) == [
        f"problem: u_0: {stored.episode_dir('u_0') / 'poses' / 'tracks.json'}: "
        "expected a file recorded at ingest, it is missing",
        f"problem: u_1: {gone}: expected the committed version directory, it is missing",
    ]


def test_an_old_data_dir_without_checksums_is_readable(stored: Memory) -> None:
    for info in stored.episodes():
        meta_path = stored.episode_dir(info.id) / "meta.json"
        meta = json.loads(meta_path.read_text())
        del meta["sha256"]
        meta_path.write_text(json.dumps(meta))
    findings = verify_data_dir(stored.root)
    assert [(f.level, f.episode, f.detail) for f in findings] == [
        ("note", e, "checksums not recorded (ingested before they were)") for e in ("RvYS", "u_0", "u_1")]
    r = _kb(stored.root, "verify")
    assert r.returncode == 0 and "checksums not recorded" in r.stdout


@pytest.mark.prolog
def test_torn_fact_files_are_rebuilt(stored: Memory) -> None:
    goal = "aggregate_all(count, occurs(_, _, _, _), N)"
    first = _kb(stored.root, "query", goal)
    assert first.returncode == 0, first.stderr
    facts = stored.root / "facts"
    (fmt_dir,) = [d for d in facts.iterdir() if d.is_dir()]
    qlfs = sorted(q for q in fmt_dir.glob("*.qlf") if not q.name.endswith(".t.qlf"))  # not the triples' parts
    assert len(qlfs) == 4  # the TBox and three episodes
    qlfs[0].write_bytes(qlfs[0].read_bytes()[:200])  # SWI-Prolog aborts on a torn .qlf
    qlfs[1].write_bytes(b"")  # and loads an empty one as nothing
    pl = qlfs[2].with_suffix(".pl")
    pl.write_bytes(pl.read_bytes()[: pl.stat().st_size // 2])  # a torn source would compile to fewer facts
    again = _kb(stored.root, "query", goal)
    assert again.returncode == 0, again.stderr
    assert again.stdout == first.stdout


def test_two_fact_formats_share_a_data_dir(stored: Memory) -> None:
    old, new = Mirror(stored, fmt=6), Mirror(stored, fmt=7)
    old_files, new_files = old.files(), new.files()
    assert {p.parent.name for p in old_files} == {"v6"} and {p.parent.name for p in new_files} == {"v7"}
    ingest_paths(stored, ROBCOG_2016 / "u_1_EventData.owl")  # a new version of u_1
    new_after = new.files()
    assert all(p.exists() for p in old_files)  # the newer code left the older one's files alone
    old_after = old.files()
    assert all(p.exists() for p in new_after)
    assert len(old_after) == len(new_after) == 4
    # A format nobody uses any more goes once it is stale; a locked one stays, however old.
    stale = time.time() - STALE_FORMAT_S - 60
    for f in (stored.root / "facts" / "v6").iterdir():
        os.utime(f, (stale, stale))
    Mirror(stored, fmt=7)
    assert (stored.root / "facts" / "v6").is_dir()
    old.close()
    Mirror(stored, fmt=7)
    assert not (stored.root / "facts" / "v6").exists()
    assert all(p.exists() for p in new_after)
