"""Simulated VR episodes: the files the KB's readers read, physics contacts, grasps and placements."""
from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
from rdflib import RDF, URIRef

from kb.readers.discover import discover, read_episode
from kb.readers.semantic_map import read_semantic_map
from sim.vr.batches import BATCHES, episode_seed, generate_batch, generate_episode, run_episode
from sim.vr.demonstrator import TASK_CONTEXT, TICK
from sim.vr.kitchens import KITCHENS

pytestmark = pytest.mark.sim

KR = "http://knowrob.org/kb/knowrob.owl#"
KR_U = "http://knowrob.org/kb/knowrob_u.owl#"
LOG = "http://knowrob.org/kb/unreal_log.owl#"
TAG = "LikeReal_vr_like_real_007"


def _local(node) -> str:
    return str(node).rsplit("#", 1)[-1]


def _quat_rotate_inverse(q, v):
    x, y, z, w = q
    r = np.array([[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                  [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                  [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]])
    return r.T @ np.asarray(v)


def _types(graph, name: str) -> set[str]:
    """Local names of the classes of ``log:<name>`` other than owl:NamedIndividual."""
    return {_local(c) for c in graph.objects(URIRef(LOG + name), RDF.type)} - {"NamedIndividual"}


def _events(ep, cls: str) -> list[dict]:
    """Events of a class with their start/end (s) and links, read from the graph."""
    g = ep.graph
    out = []
    for ev in g.subjects(RDF.type, URIRef(cls)):
        d = {"iri": str(ev), "start": float(_local(g.value(ev, URIRef(KR + "startTime"))).split("_")[1]),
             "end": float(_local(g.value(ev, URIRef(KR + "endTime"))).split("_")[1])}
        for p in ("objectActedOn", "performedBy"):
            v = g.value(ev, URIRef(KR + p))
            if v is not None:
                d[p] = _local(v)
        d["inContact"] = sorted(_local(o) for o in g.objects(ev, URIRef(KR_U + "inContact")))
        out.append(d)
    return sorted(out, key=lambda d: d["start"])


def _touch(ep, a: str, b: str) -> list[dict]:
    return [e for e in _events(ep, KR_U + "TouchingSituation") if e["inContact"] == sorted([a, b])]


@pytest.fixture(scope="module")
def episode(tmp_path_factory: pytest.TempPathFactory):
    """One LikeReal episode: (LogDir, summary, Episode as the KB reads it)."""
    log_dir, summary = run_episode("vr_like_real", TAG, 7, out_dir=tmp_path_factory.mktemp("one"))
    sources = discover([log_dir])
    assert len(sources) == 1
    return log_dir, summary, read_episode(sources[0])


def test_log_dir_layout(episode) -> None:
    log_dir, _, _ = episode
    files = sorted(str(p.relative_to(log_dir)) for p in log_dir.rglob("*") if p.is_file())
    assert files == ["Episodes/EventData_LikeReal_vr_like_real_007/EventData_LikeReal_vr_like_real_007.owl",
                     "Episodes/RawData_LikeReal_vr_like_real_007.json", "SemanticMap.owl"]
    raw = (log_dir / "Episodes" / f"RawData_{TAG}.json").read_text()
    assert raw.startswith('{\n\t"timestamp": 0,\n\t"actors": [\n\t\t{\n\t\t\t"name": "Floor_') and "}{\n\t\"timestamp\"" in raw


def test_readers_see_one_2017_episode(episode) -> None:
    _, summary, ep = episode
    assert (ep.id, ep.generation) == (TAG, "2017")
    g = ep.graph
    exp = URIRef(LOG + f"UnrealExperiment_{TAG}")
    assert str(g.value(exp, URIRef(KR + "taskContext"))) == TASK_CONTEXT
    assert str(g.value(exp, URIRef(KR + "experimentName"))).startswith(TAG + "_20")
    assert _local(g.value(exp, URIRef(KR + "startTime"))) == "timepoint_0.0"
    grasps = _events(ep, KR + "GraspingSomething")
    assert len(grasps) == 3
    assert [_types(g, e["objectActedOn"]) for e in grasps] == [{"Bowl"}, {"Cup"}, {"Spoon"}]
    assert all(_types(g, e["performedBy"]) in ({"RightHand"}, {"LeftHand"}) for e in grasps)
    assert [e["objectActedOn"] for e in grasps] == [s["object"] for s in summary["grasps"]]
    assert len(_events(ep, KR + "PickUpSituation")) == 3 and len(_events(ep, KR + "PutDownSituation")) == 3
    assert len(_events(ep, KR_U + "TouchingSituation")) >= 9
    events = set(g.objects(exp, URIRef(KR + "subAction")))
    assert len(events) == 3 * 3 + len(_events(ep, KR_U + "TouchingSituation"))
    # Timepoints are written with at most 6 decimals.
    tps = {_local(o) for o in g.objects(None, URIRef(KR + "startTime")) if str(o).startswith(LOG)}
    assert len(tps) > 10
    assert all(re.fullmatch(r"timepoint_\d+\.\d{1,6}", t) for t in tps)
    assert 15.0 <= summary["duration"] <= 25.0


def test_semantic_map_holds_the_kitchen(episode) -> None:
    log_dir, summary, ep = episode
    smap = read_semantic_map(log_dir / "SemanticMap.owl")
    assert smap.map_iri == f"http://knowrob.org/kb/u_map.owl#SemanticEnvironmentMap_{TAG}"
    furniture = {n: c for n, c in smap.objects.items() if not smap.dynamic[n]}
    expected = sorted((f.cls, tuple(np.round(f.pose(), 5)), tuple(np.round(f.size, 5)))
                      for f in KITCHENS["vr_like_real"].furniture)
    got = sorted((_local(c), tuple(np.round(smap.initial_poses.pose_at(n, 0.0), 5)),
                  tuple(np.round(smap.dimensions[n], 5))) for n, c in furniture.items())
    assert got == expected
    dynamic = sorted(_local(smap.objects[n]) for n, d in smap.dynamic.items() if d)
    assert dynamic == ["Bowl", "CharacterCamera", "Cup", "LeftHand", "RightHand", "Spoon"]
    assert summary["table"] in furniture and summary["sink"] in furniture
    # Furniture ids are this episode's own.
    assert not set(furniture) & {f.name for f in KITCHENS["vr_like_real"].furniture}


def test_raw_samples_at_60_hz(episode) -> None:
    _, summary, ep = episode
    times, poses = ep.poses.samples(summary["grasps"][0]["hand"])
    steps = np.diff(times)
    assert np.median(steps) == pytest.approx(TICK, abs=0.002)
    assert times[0] == 0.0 and times[-1] == pytest.approx(summary["duration"], abs=1e-5)
    # Delta encoding: consecutive written positions of an actor differ by more than 5 mm.
    bowl_t, bowl_p = ep.poses.samples(summary["objects"]["Bowl"])
    assert (np.linalg.norm(np.diff(bowl_p[:-1, :3], axis=0), axis=1) > 0.005 - 1e-6).all()
    assert bowl_t[-1] == times[-1]      # the last tick lists every dynamic actor
    assert len(bowl_t) < len(times)
    bones = [n for n in ep.poses.tracks if n.startswith(summary["hands"]["right"] + "/")]
    assert {b.split("/")[1] for b in bones} == {"armature_r", "palm_r", "thumb_01_r", "index_01_r"}
    head = ep.poses.samples(summary["head"])[1]
    assert 1.4 <= head[:, 2].max() <= 1.85


def test_physics_contacts(episode) -> None:
    _, summary, ep = episode
    end = summary["duration"]
    for grasp in summary["grasps"]:
        obj = grasp["object"]
        on_sink = _touch(ep, obj, summary["sink"])
        assert len(on_sink) == 1 and on_sink[0]["start"] == 0.0
        assert grasp["start"] - 0.1 <= on_sink[0]["end"] <= grasp["start"] + 1.0
        on_table = _touch(ep, obj, summary["table"])
        assert len(on_table) == 1
        assert grasp["end"] - 0.6 <= on_table[0]["start"] <= grasp["end"]
        assert on_table[0]["end"] == pytest.approx(end, abs=1e-5) and on_table[0]["end"] >= grasp["end"] + 1.0
        held = _touch(ep, obj, grasp["hand"])
        mid = (grasp["start"] + grasp["end"]) / 2
        assert any(t["start"] <= grasp["start"] and t["end"] >= grasp["end"] for t in held) or \
            any(t["start"] <= mid <= t["end"] for t in held)


def _grasp_faces(ep) -> list[tuple[str, str]]:
    """(object, face) of each grasp, from the logged wrist and object poses at grasp start."""
    out = []
    for e in _events(ep, KR + "GraspingSomething"):
        wrist = ep.poses.pose_at(e["performedBy"], e["start"])
        obj = ep.poses.pose_at(e["objectActedOn"], e["start"])
        v = _quat_rotate_inverse(obj[3:], np.subtract(wrist[:3], obj[:3]))
        k = int(np.argmax(np.abs(v)))
        face = {(0, 1): "back", (0, -1): "front", (1, 1): "left-side", (1, -1): "right-side", (2, 1): "top",
                (2, -1): "bottom"}[(k, 1 if v[k] > 0 else -1)]
        out.append((e["objectActedOn"], face))
    return out


@pytest.fixture(scope="module")
def variants(tmp_path_factory: pytest.TempPathFactory):
    """Two episodes of each 3Var kitchen and one LeftSide episode of each: (summary, Episode) pairs."""
    out = []
    root = tmp_path_factory.mktemp("var")
    for batch, count in (("3Var", 2), ("LeftSide", 1)):
        for k in BATCHES[batch].kitchens:
            for n in range(count):
                tag = f"{batch}_{k}_{n:03d}"
                log_dir, summary = run_episode(k, tag, episode_seed(batch, k, n), BATCHES[batch].left_handed, root)
                out.append((summary, read_episode(discover([log_dir])[0])))
    return out


def test_grasp_face_from_the_logged_poses(episode, variants) -> None:
    faces = set()
    for summary, ep in [episode[1:], *variants]:
        chosen = [(g["object"], g["face"]) for g in summary["grasps"]]
        assert _grasp_faces(ep) == chosen, summary["tag"]
        faces |= {f for _, f in chosen}
    assert "top" in faces and len(faces) >= 2


def test_head_looks_at_the_grasped_object(variants) -> None:
    for summary, ep in variants:
        for g in summary["grasps"]:
            head = np.asarray(ep.poses.pose_at(summary["head"], g["start"]))
            obj = np.asarray(ep.poses.pose_at(g["object"], g["start"]))
            x, y, z, w = head[3:]
            view = np.array([1 - 2 * (y * y + z * z), 2 * (x * y + z * w), 2 * (x * z - y * w)])
            to_obj = (obj[:3] - head[:3]) / np.linalg.norm(obj[:3] - head[:3])
            assert view @ to_obj > 0.8, summary["tag"]
            assert view[2] < -0.2
            # The person stands 0.30-0.55 m (plus lean) in front of the counter edge.
            sink = KITCHENS[summary["kitchen"]].surface("SinkArea")
            u = sink.to_local(head[:2])[0] - sink.size[0] / 2
            assert 0.1 <= u <= 0.6, (summary["tag"], u)


def test_placements(episode, variants) -> None:
    for summary, ep in [episode[1:], *variants]:
        table = KITCHENS[summary["kitchen"]].surface("DiningTable")
        centre, normal, along, _ = table.face(summary["seat_side"])
        view, right = -normal, along
        end = summary["duration"]
        final = {cls: np.asarray(ep.poses.pose_at(summary["objects"][cls], end)) for cls in ("Bowl", "Cup", "Spoon")}
        bowl_in = (final["Bowl"][:2] - centre) @ view
        assert 0.15 <= bowl_in <= 0.3
        side = -1 if summary["left_handed"] else 1
        spoon = final["Spoon"][:2] - final["Bowl"][:2]
        cup = final["Cup"][:2] - final["Bowl"][:2]
        assert 0.12 <= side * (spoon @ right) <= 0.18 and abs(spoon @ view) <= 0.03
        assert side * (cup @ right) >= 0.14 and cup @ view >= 0.16
        for cls in final:
            assert final[cls][2] == pytest.approx(table.top_z + 0.0005 + {"Bowl": 0.035, "Cup": 0.0475,
                                                                          "Spoon": 0.01}[cls], abs=1e-4)


def test_left_side_uses_the_left_hand(variants) -> None:
    left = [s for s, _ in variants if s["left_handed"]]
    right = [s for s, _ in variants if not s["left_handed"]]
    assert len(left) == 3 and len(right) == 6
    lefts = [g["hand"] == s["hands"]["left"] for s in left for g in s["grasps"]]
    rights = [g["hand"] == s["hands"]["right"] for s in right for g in s["grasps"]]
    # About 10 % of the trips use the other hand.
    assert sum(lefts) >= 7 and sum(rights) >= 14


def test_late_logger_quirk_in_some_episodes(tmp_path: Path) -> None:
    dirs = generate_batch("LikeReal", tmp_path, seed=3, jobs=2, limit=10)
    assert len(dirs) == 10
    late = []
    for d in dirs:
        ep = read_episode(discover([d])[0])
        sink = KITCHENS["vr_like_real"].surface("SinkArea")
        flags = []
        for e in _events(ep, KR + "GraspingSomething"):
            touches = [t for t in _events(ep, KR_U + "TouchingSituation") if e["objectActedOn"] in t["inContact"]
                       and any(n.startswith("SinkArea_") for n in t["inContact"])]
            assert len(touches) == 1 and sink.cls == "SinkArea"
            gap = e["start"] - touches[0]["end"]
            assert gap < 0 or 0.01 <= gap <= 0.09 + 1e-6
            flags.append(gap > 0)
        assert len(set(flags)) == 1
        late.append(flags[0])
    assert 0 < sum(late) < 10


def test_same_seed_same_bytes(tmp_path: Path) -> None:
    a = generate_batch("LeftSide", tmp_path / "a", seed=1, jobs=1, limit=1)
    b = generate_batch("LeftSide", tmp_path / "b", seed=1, jobs=2, limit=1)
    c = generate_batch("LeftSide", tmp_path / "c", seed=2, jobs=2, limit=1)
    assert [p.name for p in a] == ["LeftSide_vr_var1_000", "LeftSide_vr_var2_000", "LeftSide_vr_var3_000"]
    for x, y, z in zip(a, b, c):
        files = sorted(p.relative_to(x) for p in x.rglob("*") if p.is_file())
        assert len(files) == 3
        for f in files:
            assert (x / f).read_bytes() == (y / f).read_bytes()
        assert (x / files[0]).read_bytes() != (z / files[0]).read_bytes()


def test_third_repeats_the_first_3var_episodes(tmp_path: Path) -> None:
    first = generate_episode("vr_var2", "3Var_vr_var2_000", episode_seed("3Var", "vr_var2", 0), out_dir=tmp_path)
    third = generate_batch("3VarThird", tmp_path / "t", limit=1, jobs=1)[1]
    assert third.name == "3VarThird_vr_var2_000"
    raw = [re.sub(r'"name": "[^"]*"', "", next((d / "Episodes").glob("RawData_*.json")).read_text())
           for d in (first, third)]
    assert raw[0] == raw[1]
    names = [set(re.findall(r'"name": "(\w+_[0-9A-Za-z]{8})"', next((d / "Episodes").glob("RawData_*.json")).read_text()))
             for d in (first, third)]
    assert len(names[0]) == len(names[1]) == 12 + 6
    assert not names[0] & names[1]


def test_unknown_batch_and_kitchen(tmp_path: Path) -> None:
    with pytest.raises(ValueError, match="expected a batch among .*'LikeReal'.*, got 'Nope'"):
        generate_batch("Nope", tmp_path)
    with pytest.raises(ValueError, match="expected a kitchen among"):
        generate_episode("nowhere", "x", 1, out_dir=tmp_path)
