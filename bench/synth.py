"""Deterministic synthetic episodic memory for the benchmarks.

Builds ``n_episodes`` episodes shaped like the RobCoG 2016 event logs
(tests/data/robcog-2016/u_0_EventData.owl): an ``log:UnrealExperiment_<id>``
individual with ``knowrob:experiment`` = episode id and ``knowrob:subAction``
to ~300 events (mostly ``knowrob:TouchingSituation`` with two
``knowrob:inContact`` objects, ~4 ``knowrob:GraspingSomething`` with
``knowrob:objectActedOn`` and ``knowrob:performedBy`` a hand), start/end times
as ``log:timepoint_<sec>`` individuals. Each grasped object touches a surface
over an interval that contains the grasp start, so the literature's
object-likely-location query has answers. Every actor (objects, surfaces,
hands, head) has a pose track named by its individual's local name, first
sample at t=0 (so actor_pose/4 succeeds at any time of the episode); hands and
head move at 60 Hz, objects in 60 Hz bursts (delta-encoded).

Usage: python bench/synth.py DIR [--episodes 90] [--samples 6500000] [--seed 0]
"""
from __future__ import annotations

import argparse
import json
import shutil
import sys
import time
from pathlib import Path

import numpy as np
import rdflib
from rdflib import RDF, Literal, URIRef
from rdflib.namespace import XSD

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from kb.memory import Memory  # noqa: E402
from kb.model import Episode, PoseTable  # noqa: E402
from kb.settings import Settings  # noqa: E402

KR = "http://knowrob.org/kb/knowrob.owl#"
LOG = "http://knowrob.org/kb/unreal_log.owl#"
SYNTH_FORMAT = 2

#: (class local name, how many per episode); classes of the project TBox.
OBJECTS = [("Bowl", 3), ("Cup", 3), ("Spoon", 3), ("Fork", 3), ("Knife", 2), ("Plate", 3)]
SURFACES = [("SinkCounter", 1), ("KitchenIsland", 1), ("DiningTable", 1)]
FILLERS = [("Bowl", 1), ("Cup", 1), ("Spoon", 1), ("Plate", 1), ("Fork", 1)]  # up to ~25 objects
BODY = [("RightHand", 1), ("LeftHand", 1), ("Head", 1)]
EVENTS_PER_EPISODE = 300
GRASPS_PER_EPISODE = 4
RATE = 60.0
_ALNUM = np.array(list("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789"))


def config(n_episodes: int, samples_total: int, seed: int) -> dict:
    return {"format": SYNTH_FORMAT, "n_episodes": n_episodes, "samples_total": samples_total, "seed": seed,
            "events": EVENTS_PER_EPISODE, "grasps": GRASPS_PER_EPISODE}


def _uid(rng: np.random.Generator, used: set[str], n: int = 8) -> str:
    while True:
        s = "".join(rng.choice(_ALNUM, n))
        if s not in used:
            used.add(s)
            return s


def _tp(t: float) -> URIRef:
    return URIRef(f"{LOG}timepoint_{t:.6f}")


def make_episode(index: int, samples: int, seed: int) -> Episode:
    """One synthetic episode with about ``samples`` pose samples."""
    rng = np.random.default_rng([seed, index])
    ep_id = f"syn_{index:03d}"
    used: set[str] = set()
    g = rdflib.Graph()
    exp = URIRef(f"{LOG}UnrealExperiment_{_uid(rng, used)}")
    g.add((exp, RDF.type, URIRef(KR + "UnrealExperiment")))
    g.add((exp, URIRef(KR + "experiment"), Literal(ep_id, datatype=XSD.string)))

    objects = _individuals(g, rng, used, OBJECTS) + _individuals(g, rng, used, FILLERS)  # 22 movable objects
    surfaces = _individuals(g, rng, used, SURFACES)                                     # 3 surfaces -> 25 objects
    body = _individuals(g, rng, used, BODY)

    # Timeline: hands and head at 60 Hz take 60 % of the samples.
    body_samples = int(samples * 0.2)
    n_frames = max(body_samples, 100)
    duration = n_frames / RATE
    g.add((exp, URIRef(KR + "startTime"), _tp(0.0)))
    g.add((exp, URIRef(KR + "endTime"), _tp(duration)))

    events = _events(rng, duration, objects, surfaces, hands=body[:2])
    _add_events(g, rng, used, exp, events)
    table = _pose_table(rng, objects + surfaces, body, samples - 3 * body_samples, n_frames)
    return Episode(id=ep_id, iri=str(exp), generation="2016", graph=g, poses=table,
                   convention="ros", sources=[f"synthetic:seed={seed}:{index}"])


#: One event: class local name, start and end (seconds), and (property, object) pairs.
_Event = tuple[str, float, float, list[tuple[str, str]]]


def _individuals(g: rdflib.Graph, rng: np.random.Generator, used: set[str], spec: list[tuple[str, int]]) -> list[str]:
    """Add ``n`` individuals of each class in ``spec`` to ``g``; their local names."""
    out = []
    for cls, n in spec:
        for _ in range(n):
            local = f"{cls}_{_uid(rng, used)}"
            g.add((URIRef(LOG + local), RDF.type, URIRef(KR + cls)))
            out.append(local)
    return out


def _events(rng: np.random.Generator, duration: float, objects: list[str], surfaces: list[str],
            hands: list[str]) -> list[_Event]:
    """The grasps (mostly of bowls, each with a touch of a surface containing its start), then touches."""
    bowls = [o for o in objects if o.startswith("Bowl_")]
    events: list[_Event] = []
    grasp_times = np.sort(rng.uniform(5.0, duration - 10.0, GRASPS_PER_EPISODE))
    for gs in grasp_times:
        obj = str(rng.choice(bowls)) if rng.random() < 0.75 else str(rng.choice(objects))
        ge = gs + rng.uniform(1.0, 6.0)
        events.append(("GraspingSomething", gs, ge,
                       [("objectActedOn", obj), ("performedBy", str(rng.choice(hands)))]))
        ts = max(0.0, gs - rng.uniform(0.5, 20.0))
        events.append(("TouchingSituation", ts, gs + rng.uniform(0.001, 0.5),
                       [("inContact", str(rng.choice(surfaces))), ("inContact", obj)]))
        # an object resting against the grasped one (e.g. a spoon in the bowl)
        other = str(rng.choice([o for o in objects if o != obj]))
        events.append(("TouchingSituation", max(0.0, gs - rng.uniform(0.1, 5.0)), gs + rng.uniform(0.01, 1.0),
                       [("inContact", obj), ("inContact", other)]))
    while len(events) < EVENTS_PER_EPISODE:
        a = str(rng.choice(objects))
        b = str(rng.choice(surfaces)) if rng.random() < 0.7 else str(rng.choice([o for o in objects if o != a]))
        ts = rng.uniform(0.0, duration - 1.0)
        te = min(duration, ts + rng.exponential(8.0) + 0.01)
        events.append(("TouchingSituation", ts, te, [("inContact", b), ("inContact", a)]))
    return events


def _add_events(g: rdflib.Graph, rng: np.random.Generator, used: set[str], exp: URIRef, events: list[_Event]) -> None:
    """Add each event with its times and properties as a ``knowrob:subAction`` of ``exp``."""
    for cls, ts, te, props in events:
        ev = URIRef(f"{LOG}{cls}_{_uid(rng, used)}")
        g.add((ev, RDF.type, URIRef(KR + cls)))
        g.add((ev, URIRef(KR + "startTime"), _tp(ts)))
        g.add((ev, URIRef(KR + "endTime"), _tp(te)))
        for p, o in props:
            g.add((ev, URIRef(KR + p), URIRef(LOG + o)))
        g.add((exp, URIRef(KR + "subAction"), ev))


def _pose_table(rng: np.random.Generator, things: list[str], body: list[str], object_samples: int,
                n_frames: int) -> PoseTable:
    """Body tracks every frame; objects and surfaces (``things``) frame 0 plus 60 Hz bursts."""
    tracks = sorted(things + body)
    obj_tracks = [t for t in tracks if t not in body]
    per_obj = max(1, object_samples // len(obj_tracks))
    per_obj = min(per_obj, n_frames)
    times_l, counts = [], []
    for name in tracks:
        if name in body:
            frames = np.arange(n_frames)
        else:
            n_bursts = per_obj // 100 + 2
            starts = np.sort(rng.integers(1, max(2, n_frames - 120), n_bursts))
            frames = np.unique(np.concatenate([[0], (starts[:, None] + np.arange(120)[None, :]).ravel()]))
            frames = frames[frames < n_frames][:per_obj]
        times_l.append(frames / RATE)
        counts.append(len(frames))
    times = np.concatenate(times_l)
    n = len(times)
    pos = np.cumsum(rng.normal(0.0, 0.002, (n, 3)).astype(np.float32), axis=0)
    pos += rng.uniform(-2, 2, 3).astype(np.float32)
    quat = rng.normal(0.0, 1.0, (n, 4)).astype(np.float32)
    quat /= np.linalg.norm(quat, axis=1, keepdims=True)
    poses = np.concatenate([pos, quat], axis=1)
    offsets = np.concatenate([[0], np.cumsum(counts)]).astype(np.int64)
    return PoseTable(tracks, offsets, times, poses)


def _stamp(data_dir: Path) -> Path:
    return Path(data_dir) / "bench-synth.json"


def build_memory(data_dir, n_episodes: int = 90, samples_total: int = 6_500_000, seed: int = 0,
                 stats: dict | None = None) -> Memory:
    """Build (or reuse, if ``data_dir`` holds the same configuration) the synthetic memory.

    If ``stats`` is given it is filled with counts and timings. A ``data_dir`` that holds another
    synthetic memory (its ``bench-synth.json``) is emptied first; one that holds anything else is
    refused with a ValueError naming it, and nothing in it is touched.
    """
    data_dir = Path(data_dir)
    cfg = config(n_episodes, samples_total, seed)
    stamp = _stamp(data_dir)
    settings = Settings(data_dir=data_dir, _env_file=None)
    if stamp.exists():
        try:
            old = json.loads(stamp.read_text())
        except ValueError:
            old = {}
        if old.get("config") == cfg:
            mem = Memory(settings)
            if len(mem.episodes()) == n_episodes:
                if stats is not None:
                    stats.update(old.get("stats", {}), reused=True)
                return mem
    if data_dir.exists():
        if not data_dir.is_dir() or (any(data_dir.iterdir()) and not stamp.exists()):
            raise ValueError(f"expected an empty directory or a synthetic benchmark memory ({stamp.name}) at "
                             f"{str(data_dir)!r}, got something else; give another --dir")
        shutil.rmtree(data_dir)
    mem = Memory(settings)
    per = samples_total // n_episodes
    gen_s = ingest_s = 0.0
    samples = 0
    for i in range(n_episodes):
        t0 = time.perf_counter()
        ep = make_episode(i, per + (1 if i < samples_total % n_episodes else 0), seed)
        t1 = time.perf_counter()
        mem.ingest(ep)
        t2 = time.perf_counter()
        gen_s += t1 - t0
        ingest_s += t2 - t1
        samples += len(ep.poses)
    infos = mem.episodes()
    st = {
        "episodes": len(infos), "triples": sum(i.triples for i in infos), "events": sum(i.events for i in infos),
        "samples": sum(i.samples for i in infos), "generate_s": round(gen_s, 2), "ingest_s": round(ingest_s, 2),
        "ingest_samples_per_s": round(samples / ingest_s) if ingest_s else None,
    }
    stamp.write_text(json.dumps({"config": cfg, "stats": st}, indent=1))
    if stats is not None:
        stats.update(st, reused=False)
    return mem


def add_memory_arguments(ap: "argparse.ArgumentParser") -> None:
    """The options that pick the synthetic memory (shared by the benchmarks)."""
    ap.add_argument("--dir", default="/tmp/episodic-kb-bench")
    ap.add_argument("--episodes", type=int, default=90)
    ap.add_argument("--samples", type=int, default=6_500_000)
    ap.add_argument("--seed", type=int, default=0)


def ok(flag: bool) -> str:
    """How the benchmarks mark a target."""
    return "OK" if flag else "MISSED"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("dir")
    ap.add_argument("--episodes", type=int, default=90)
    ap.add_argument("--samples", type=int, default=6_500_000)
    ap.add_argument("--seed", type=int, default=0)
    a = ap.parse_args()
    st: dict = {}
    t0 = time.perf_counter()
    mem = build_memory(a.dir, a.episodes, a.samples, a.seed, stats=st)
    infos = mem.episodes()
    print(f"memory at {a.dir} ({'reused' if st.get('reused') else 'built'} in {time.perf_counter() - t0:.1f} s)")
    print(f"episodes {len(infos)}  triples {sum(i.triples for i in infos):,}  "
          f"events {sum(i.events for i in infos):,}  samples {sum(i.samples for i in infos):,}")
    if st.get("ingest_s"):
        print(f"generation {st['generate_s']} s; Memory.ingest {st['ingest_s']} s = "
              f"{st['ingest_samples_per_s']:,} pose samples/s")


if __name__ == "__main__":
    main()
