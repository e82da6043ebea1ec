"""Resident memory of a process answering actor_pose/4 over MongoDB, against the number of pose samples.

For each sample count N (``--samples``), one synthetic episode of ``--tracks`` tracks (N / tracks
samples each, 100 Hz) is ingested into a MongoDB memory (nx-27017, started here: it speaks the
wire protocol but ignores indexes, so no time is reported) and into an embedded memory. Then a
fresh process per store opens the memory and the Prolog engine and asks the same
``actor_pose/4`` lookups: ``--lookups`` times spread over each track (each in another bucket).
It prints its resident memory (VmRSS) and peak (VmHWM) after the lookups, and a checksum of
the answers (equal across the stores: they answer the same).

* ``mongo``: this code — track names in RAM, buckets through the bounded cache
  (``KB_MONGO_POSE_CACHE_MB``, ``--cache-mb``);
* ``mongo-read-all`` (baseline, the earlier behaviour): the same database, every sample of the
  episode read into RAM when the episode is first used (``MongoPoseStore.read``), C lookups;
* ``embedded``: the memory-mapped columns of the data dir (C lookups): pages the lookups touch.

Then, for each episode count E (``--episodes``), E synthetic episodes of ``bench/synth.py``
(its triples and events; ``--episode-samples`` samples each) in both stores: the peak of a fresh
process that opens the memory, compiles and loads the facts (an empty cache dir, as a new
replica) and answers ``aggregate_all(count, occurs(_, _, _, _), N)``: what a replica pays per
episode.

Usage: python bench/bench_mongo_rss.py [--samples 100000 300000 1000000] [--tracks 4] [--lookups 20]
       [--episodes 10 30] [--episode-samples 10000]
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import uuid
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

TARGET_GB = 1.0

CHILD = r"""
import json, sys, zlib
sys.path.insert(0, {root!r})
from kb.settings import Settings
from kb.memory import Memory
from kb.mongo import MongoMemory
from queries.engine import Engine

mode, tracks, lookups, n = {mode!r}, {tracks}, {lookups}, {n}
if mode == "embedded":
    s = Settings(data_dir={embedded!r}, _env_file=None)
    memory = Memory(s)
else:
    s = Settings(data_dir={cache!r}, mongo_uri={uri!r}, mongo_db={db!r}, mongo_pose_cache_mb={cache_mb},
                 _env_file=None)
    if mode == "mongo-read-all":
        class ReadAll(MongoMemory):
            def poses(self, episode):
                info = self.info(episode)
                if info.id not in self._poses:
                    self._poses[info.id] = self.pose_store.read(info.id, info.version, self.root)
                return self._poses[info.id]
        s.native_poses = True
        memory = ReadAll(s)
    else:
        memory = Memory(s)
engine = Engine(memory, s)
per = n // tracks
crc = 0
for k in range(tracks):
    ts = [round((j + 0.5) * per / lookups * 0.01, 3) for j in range(lookups)]
    goal = f"findall(X, (member(T, {{ts}}), actor_pose('Bench', 'Obj_{{k}}', T, [X|_])), Xs)"
    xs = engine.raw(goal)[0]["Xs"]
    assert len(xs) == lookups, (mode, k, len(xs))
    crc = zlib.crc32(json.dumps([round(float(x), 3) for x in xs]).encode(), crc)
status = dict(line.split(":", 1) for line in open("/proc/self/status") if ":" in line)
mb = lambda key: int(status[key].split()[0]) / 1024
print(json.dumps({{"rss_mb": mb("VmRSS"), "hwm_mb": mb("VmHWM"), "crc": crc}}))
engine.close()
"""

CHILD_EPISODES = r"""
import json, sys
sys.path.insert(0, {root!r})
from kb.settings import Settings
from kb.memory import Memory
from queries.engine import Engine

s = Settings(data_dir={data!r}, mongo_uri={uri!r}, mongo_db={db!r}, _env_file=None)
engine = Engine(Memory(s), s)
n = engine.raw("aggregate_all(count, occurs(_, _, _, _), N)")[0]["N"]
status = dict(line.split(":", 1) for line in open("/proc/self/status") if ":" in line)
mb = lambda key: int(status[key].split()[0]) / 1024
print(json.dumps({{"rss_mb": mb("VmRSS"), "hwm_mb": mb("VmHWM"), "crc": int(n)}}))
engine.close()
"""


def _episode(n: int, tracks: int) -> object:
    """Episode ``Bench``: ``tracks`` tracks of n / tracks samples at 100 Hz; x is the sample number."""
    import numpy as np
    import rdflib

    from kb.model import Episode, PoseTable

    ex = rdflib.Namespace("http://knowrob.org/kb/unreal_log.owl#")
    kr = rdflib.Namespace("http://knowrob.org/kb/knowrob.owl#")
    g = rdflib.Graph()
    g.add((ex.UnrealExperiment_Bench, rdflib.RDF.type, kr.UnrealExperiment))
    g.add((ex.UnrealExperiment_Bench, kr.experiment, rdflib.Literal("Bench")))
    per = n // tracks
    times = np.tile(np.arange(per) * 0.01, tracks)
    poses = np.zeros((per * tracks, 7), np.float32)
    poses[:, 0] = np.tile(np.arange(per), tracks)
    poses[:, 6] = 1.0
    offsets = np.arange(tracks + 1, dtype=np.int64) * per
    return Episode("Bench", str(ex.UnrealExperiment_Bench), "robot", g,
                   PoseTable([f"Obj_{k}" for k in range(tracks)], offsets, times, poses), "ros")


def _child(mode: str, template: str = CHILD, **kw: object) -> dict[str, float]:
    out = subprocess.run([sys.executable, "-c", template.format(root=str(ROOT), mode=mode, **kw)],
                         capture_output=True, text=True, check=False, env={**os.environ, "PYTHONPATH": str(ROOT)})
    if out.returncode != 0:
        raise RuntimeError(f"expected the {mode} process to answer, it failed: {out.stderr[-2000:]}")
    return dict(json.loads(out.stdout.strip().splitlines()[-1]))


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--samples", type=int, nargs="*", default=[100_000, 300_000, 1_000_000])
    ap.add_argument("--tracks", type=int, default=4)
    ap.add_argument("--lookups", type=int, default=20, help="lookups per track, each in another bucket")
    ap.add_argument("--cache-mb", type=int, default=1, help="KB_MONGO_POSE_CACHE_MB of the mongo process")
    ap.add_argument("--episodes", type=int, nargs="*", default=[10, 30])
    ap.add_argument("--episode-samples", type=int, default=10000)
    args = ap.parse_args()

    from kb.memory import Memory
    from kb.settings import Settings
    from tests.mongo_server import NxServer

    print(f"load average: {' '.join(f'{x:.1f}' for x in os.getloadavg())}")
    print(f"{'samples':>10} {'store':>15} {'RSS MB':>8} {'peak MB':>8} {'answers crc':>12}")
    with tempfile.TemporaryDirectory(prefix="kb-rss-") as tmp:
        server = NxServer(Path(tmp) / "nx").wait()
        try:
            rows = []
            for n in args.samples:
                db = f"rss{uuid.uuid4().hex[:8]}"
                ep = _episode(n, args.tracks)
                common = dict(tracks=args.tracks, lookups=args.lookups, n=n, uri=server.uri, db=db,
                              cache=str(Path(tmp) / f"cache-{n}"), embedded=str(Path(tmp) / f"emb-{n}"),
                              cache_mb=args.cache_mb)
                mongo = Memory(Settings(data_dir=common["cache"], mongo_uri=server.uri, mongo_db=db, _env_file=None))
                _clear(mongo)
                mongo.ingest(ep)  # type: ignore[arg-type]
                mongo.close()
                Memory(Settings(data_dir=common["embedded"], _env_file=None)).ingest(ep)  # type: ignore[arg-type]
                for mode in ("mongo", "mongo-read-all", "embedded"):
                    r = _child(mode, **common)
                    rows.append((n, mode, r))
                    print(f"{n:>10} {mode:>15} {r['rss_mb']:>8.0f} {r['hwm_mb']:>8.0f} {r['crc']:>12}", flush=True)
            ep_rows = _episode_runs(server.uri, Path(tmp), args.episodes, args.episode_samples)
        finally:
            server.stop()
    _summary(rows)
    _episode_summary(ep_rows)


def _clear(memory: object) -> None:
    for name in ("catalog", "triples", "poses", "files", "locks", "meta"):
        memory.db[name].delete_many({})  # type: ignore[attr-defined]  # nx-27017 shares collections across names


def _episode_runs(uri: str, tmp: Path, counts: list[int], samples: int) -> list[tuple[int, str, dict[str, float]]]:
    """Peak RSS of a fresh process over E synthetic episodes, MongoDB and embedded, for each E."""
    from bench.synth import make_episode
    from kb.memory import Memory
    from kb.settings import Settings

    rows = []
    print(f"{'episodes':>10} {'store':>15} {'RSS MB':>8} {'peak MB':>8} {'events':>12}")
    for e in counts:
        db = f"eps{uuid.uuid4().hex[:8]}"
        mongo = Memory(Settings(data_dir=tmp / f"ep-ingest-{e}", mongo_uri=uri, mongo_db=db, _env_file=None))
        _clear(mongo)
        embedded = Memory(Settings(data_dir=tmp / f"ep-emb-{e}", _env_file=None))
        for i in range(e):
            ep = make_episode(i, samples, 0)
            mongo.ingest(ep)
            embedded.ingest(ep)
        mongo.close()
        for mode, data, mongo_uri in (("mongo", tmp / f"ep-cache-{e}", uri), ("embedded", tmp / f"ep-emb-{e}", None)):
            r = _child(mode, CHILD_EPISODES, data=str(data), uri=mongo_uri, db=db)
            rows.append((e, mode, r))
            print(f"{e:>10} {mode:>15} {r['rss_mb']:>8.0f} {r['hwm_mb']:>8.0f} {r['crc']:>12}", flush=True)
    return rows


def _episode_summary(rows: list[tuple[int, str, dict[str, float]]]) -> None:
    """Peak per episode between the smallest and largest count."""
    for mode in ("mongo", "embedded"):
        pts = [(e, r["hwm_mb"]) for e, m, r in rows if m == mode]
        if len(pts) < 2:
            continue
        (e0, m0), (e1, m1) = pts[0], pts[-1]
        per = (m1 - m0) / (e1 - e0)
        print(f"{mode:>15}: peak {m0:.0f} MB with {e0} episodes, {m1:.0f} MB with {e1}: {per:.2f} MB per episode; "
              f"episodes within 1 GB (extrapolated): {int((1024 - m1) / per) + e1 if per > 0 else 'any'}")


def _summary(rows: list[tuple[int, str, dict[str, float]]]) -> None:
    """Growth per million samples between the smallest and largest run, and the 1 GB extrapolation."""
    if not rows:
        return
    for mode in ("mongo", "mongo-read-all", "embedded"):
        pts = [(n, r["hwm_mb"]) for n, m, r in rows if m == mode]
        (n0, m0), (n1, m1) = pts[0], pts[-1]
        slope = (m1 - m0) / ((n1 - n0) / 1e6) if n1 > n0 else 0.0
        at_65m = m1 + slope * (65e6 - n1) / 1e6
        print(f"{mode:>15}: peak {m0:.0f} MB at {n0:,} samples, {m1:.0f} MB at {n1:,}: "
              f"{slope:+.1f} MB per million samples; extrapolated to 65 M samples: {at_65m / 1024:.2f} GB")
    crcs = {n: {r["crc"] for m, r in ((m, r) for nn, m, r in rows if nn == n)} for n, _, _ in rows}
    print("same answers in every store:", all(len(c) == 1 for c in crcs.values()))
    mongo = [r["hwm_mb"] for _, m, r in rows if m == "mongo"]
    print(f"target: mongo peak <= {TARGET_GB:.0f} GB at every sample count: "
          f"{'met' if max(mongo) <= TARGET_GB * 1024 else 'NOT met'} (largest {max(mongo):.0f} MB; the bucket "
          f"cache adds at most KB_MONGO_POSE_CACHE_MB, 256 MB by default, whatever the sample count)")


if __name__ == "__main__":
    main()
