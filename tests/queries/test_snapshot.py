"""Snapshots of the compiled facts (queries/snapshot.py): the same clauses in the same order, used while they fit.

Each load is made in a fresh process (the Prolog thread loads a snapshot when it starts with no
facts): it prints the ordered digest of every fact predicate's clauses, how many ``triple/3``
clauses came from a snapshot's file and from how many files they came. The digest of a load from
the episodes' own files is the reference.
"""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from kb.memory import Memory
from kb.settings import Settings
from queries import snapshot
from queries.mirror import Mirror
from tests.conftest import DATA, ingest_paths

pytestmark = pytest.mark.prolog

ROOT = Path(__file__).resolve().parents[2]

LOAD = r"""
import json, os, sys
sys.path.insert(0, {root!r})
from kb.memory import Memory
from kb.settings import Settings
from queries.engine import Engine
eng = Engine(Memory(Settings(data_dir={dir!r}, _env_file=None)))
if {delete!r}:
    eng.memory.delete({delete!r})
    eng.query("true")  # the engine follows the memory before it answers
preds = "[episode/2, event/4, inst/2, triple/3, timepoint/2, track/3, name/2, stat_inst/3, stat_prop/5, " \
        "stat_events/2, sub/2, subprop/2, is_class/1, is_property/1, dims/4, map_object/4, environment/2, bone/4]"
r = eng.raw(f"findall(P-N-H, (member(P, {{preds}}), P = F/A, functor(G, F, A), findall(G, kb_facts:G, L), "
            f"length(L, N), variant_sha1(L, H)), Ds), variant_sha1(Ds, D), "
            f"findall(F, (clause(kb_facts:triple(_, _, _), true, R), clause_property(R, file(F))), Fs), "
            f"include([F]>>sub_atom(F, _, _, _, '/.snapshot-'), Fs, Ss), length(Ss, NS), "
            f"sort(Fs, Files), length(Files, NF), length(Fs, NT)")[0]
print("RESULT " + json.dumps(dict(digest=str(r["D"]), snapshot_triples=int(r["NS"]), triple_files=int(r["NF"]),
                                  triples=int(r["NT"]))), flush=True)
os._exit(0)
"""


def load(data_dir: Path, delete: str = "") -> dict:
    """A fresh process's load of ``data_dir`` (after deleting episode ``delete`` from it, if given)."""
    p = subprocess.run([sys.executable, "-c", LOAD.format(root=str(ROOT), dir=str(data_dir), delete=delete)],
                       capture_output=True, text=True, timeout=300, env=dict(os.environ, PYTHONPATH=str(ROOT)))
    line = [x for x in p.stdout.splitlines() if x.startswith("RESULT ")]
    assert line, p.stdout[-2000:] + p.stderr[-3000:]
    return json.loads(line[0][7:])


def snapshot_files(data_dir: Path) -> list[str]:
    return sorted(f.name for f in (data_dir / "facts").glob(f"v*/{snapshot.PREFIX}*"))


def without_snapshots(data_dir: Path) -> dict:
    """The reference: a load from the episodes' own files (the snapshot files moved away and back)."""
    d = next((data_dir / "facts").glob("v*"))
    aside = data_dir / "aside"
    aside.mkdir(exist_ok=True)
    moved = [f.rename(aside / f.name) for f in d.glob(f"{snapshot.PREFIX}*")]
    try:
        return load(data_dir)
    finally:
        for f in moved:
            f.rename(d / f.name)


@pytest.fixture
def compacted(tmp_path: Path) -> tuple[Path, Memory, snapshot.Snapshot]:
    """The two episodes of the generations logs ingested (ids Ep_…, Gx7Q), then compacted into one snapshot."""
    memory = Memory(Settings(data_dir=tmp_path / "kb-data", _env_file=None))
    ingest_paths(memory, DATA / "generations")
    files = Mirror(memory).files()[1:]  # the episodes' files, after the TBox file
    return memory.root, memory, snapshot.build(files[0].parent, files)


def test_a_snapshot_loads_the_same_clauses_in_the_same_order(compacted) -> None:
    data_dir, memory, snap = compacted
    assert len(snap.covers) == len(memory.episodes())
    used, reference = load(data_dir), without_snapshots(data_dir)
    assert used["triples"] == reference["triples"] > 0
    assert (used["snapshot_triples"], used["triple_files"]) == (used["triples"], 1)  # the TBox has no triples
    assert (reference["snapshot_triples"], reference["triple_files"]) == (0, len(snap.covers))
    assert used["digest"] == reference["digest"]


def test_episodes_whose_ids_sort_after_the_snapshot_load_after_it(compacted) -> None:
    data_dir, memory, snap = compacted
    ingest_paths(memory, DATA / "robcog-2016")  # u_0, u_1: after Gx7Q
    used, reference = load(data_dir), without_snapshots(data_dir)
    assert 0 < used["snapshot_triples"] < used["triples"]
    assert used["triple_files"] == 1 + 2
    assert used["digest"] == reference["digest"]


def test_an_episode_whose_id_sorts_among_the_covered_ends_the_snapshot(compacted) -> None:
    data_dir, memory, snap = compacted
    ingest_paths(memory, DATA / "robcog-ameva")  # 1d08…: before Ep_…
    used = load(data_dir)
    assert used["snapshot_triples"] == 0
    assert snapshot_files(data_dir) == []
    assert used["digest"] == load(data_dir)["digest"]


def test_a_snapshot_of_a_prefix_is_used_with_the_files_after_it(tmp_path: Path) -> None:
    memory = Memory(Settings(data_dir=tmp_path / "kb-data", _env_file=None))
    ingest_paths(memory, DATA / "generations", DATA / "robcog-2016")
    files = Mirror(memory).files()[1:]
    snap = snapshot.build(files[0].parent, files[:-1])  # all episodes but the last
    used = load(memory.root)
    assert 0 < used["snapshot_triples"] < used["triples"]
    assert used["triple_files"] == 1 + 1
    assert used["digest"] == without_snapshots(memory.root)["digest"]
    assert snap.stem in {f.split(".", 1)[0] for f in snapshot_files(memory.root)}


def test_deleting_a_covered_episode_ends_the_snapshot(compacted) -> None:
    data_dir, memory, snap = compacted
    gone = memory.episodes()[0].id
    before = load(data_dir)
    assert before["snapshot_triples"] == before["triples"]
    after = load(data_dir, delete=gone)  # a process that had loaded the snapshot follows the delete
    assert after["snapshot_triples"] == 0 and after["triple_files"] == len(snap.covers) - 1
    assert snapshot_files(data_dir) == []  # it can never fit again: removed
    assert after["digest"] == load(data_dir)["digest"]
    assert 0 < after["triples"] < before["triples"]


def test_a_torn_snapshot_is_not_used(compacted) -> None:
    data_dir, memory, snap = compacted
    qlf = snap.parts[1]
    qlf.write_bytes(qlf.read_bytes()[:1000])
    used = load(data_dir)
    assert used["snapshot_triples"] == 0
    assert used["digest"] == without_snapshots(data_dir)["digest"]


def test_find_takes_the_longest_complete_prefix_and_collect_the_rest(tmp_path: Path) -> None:
    d = tmp_path
    wanted = [d / f"f{i}.pl" for i in range(4)]

    def fake(names: list[str], whole: bool = True) -> snapshot.Snapshot:
        snap = snapshot.Snapshot(d, snapshot._stem(names), tuple(names))
        (d / f"{snap.stem}.json").write_text(json.dumps({"covers": names}))
        for part in snap.parts:
            part.write_bytes(b"qlf")
            if whole:
                st = part.stat()
                part.with_suffix(".qlfsum").write_text(f"x {st.st_size} {st.st_mtime_ns}")
        return snap

    short, long_, torn, other = (fake(["f0.pl", "f1.pl"]), fake(["f0.pl", "f1.pl", "f2.pl"]),
                                 fake(["f0.pl", "f1.pl", "f2.pl", "f3.pl"], whole=False), fake(["f0.pl", "f3.pl"]))
    (d / f"{snapshot.PREFIX}0000000000000000.json").write_text(json.dumps({"covers": ["f0.pl"]}))  # wrong name
    assert snapshot.find(d, wanted) == long_
    assert snapshot.find(d, wanted[:2]) == short
    assert snapshot.find(d, [d / "f1.pl"]) is None
    snapshot.collect(d, wanted)
    left = {f.name.split(".", 1)[0] for f in d.glob(f"{snapshot.PREFIX}*")}
    assert left == {short.stem, long_.stem, torn.stem}
    assert other.stem not in left
