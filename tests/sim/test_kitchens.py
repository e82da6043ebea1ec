"""Kitchen layouts, object models and the kitchens' semantic maps."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from kb.pose import face_of_vector
from kb.readers.semantic_map import read_semantic_map
from sim.vr.kitchens import FREE_DEPTH, KITCHENS, Furniture, kitchen, polygons_overlap, write_kitchen_map
from sim.vr.objects import FACES, OBJECTS

pytestmark = pytest.mark.sim
KR = "http://knowrob.org/kb/knowrob.owl#"


def _inside(piece: Furniture, pts: np.ndarray) -> np.ndarray:
    uv = piece.to_local(pts)
    return (np.abs(uv[:, 0]) < piece.size[0] / 2) & (np.abs(uv[:, 1]) < piece.size[1] / 2)


def _grid_in(region: np.ndarray, n: int = 25) -> np.ndarray:
    """Points spread over a parallelogram given by its 4 corners (inset by 1 mm)."""
    a, b, _, d = region
    s = np.linspace(0.001, 0.999, n)
    u, v = np.meshgrid(s, s)
    return (a + u.reshape(-1, 1) * (b - a) + v.reshape(-1, 1) * (d - a))


def test_the_six_kitchens() -> None:
    assert sorted(KITCHENS) == ["robot_modified", "robot_similar", "vr_like_real", "vr_var1", "vr_var2", "vr_var3"]
    with pytest.raises(ValueError, match="expected a kitchen among .*'vr_var1'.*, got 'nope'"):
        kitchen("nope")
    for k in KITCHENS.values():
        for cls in ("Floor", "SinkArea", "DiningTable", "IslandArea", "Fridge"):
            assert k.by_class(cls), (k.name, cls)
        assert len(k.by_class("Wall")) == 4
        assert k.surface("SinkArea").supporting and k.surface("DiningTable").supporting
        assert k.seat_side in ("+x", "-x", "+y", "-y")
        k.check()


@pytest.mark.parametrize("name", sorted(KITCHENS))
def test_layout_is_free_and_inside_the_room(name: str) -> None:
    k = KITCHENS[name]
    x0, y0, x1, y1 = k.room
    obstacles = [f for f in k.furniture if f.cls != "Floor"]
    for f in obstacles:
        fp = f.footprint()
        assert fp[:, 0].min() >= x0 - 1e-9 and fp[:, 0].max() <= x1 + 1e-9, f.name
        assert fp[:, 1].min() >= y0 - 1e-9 and fp[:, 1].max() <= y1 + 1e-9, f.name
    # No two pieces overlap: sample points of each footprint, none inside another piece.
    for f in obstacles:
        pts = _grid_in(f.footprint(), 15)
        for g in obstacles:
            if g is not f:
                assert not _inside(g, pts).any(), (f.name, g.name)
    # 0.9 m of free floor in front of the sink counter and at the seat side.
    sink = k.surface("SinkArea")
    for region in (k.front_region(sink), k.seat_region()):
        pts = _grid_in(region)
        assert ((pts[:, 0] > x0) & (pts[:, 0] < x1) & (pts[:, 1] > y0) & (pts[:, 1] < y1)).all()
        for g in obstacles:
            assert not _inside(g, pts).any(), (name, g.name)
    assert np.linalg.norm(region[2] - region[1]) == pytest.approx(FREE_DEPTH)


def test_furniture_pose_and_faces() -> None:
    f = Furniture("T_1", "DiningTable", (1.0, 2.0, 0.37), np.pi / 2, (1.2, 0.8, 0.74), True)
    np.testing.assert_allclose(f.pose(), [1, 2, 0.37, 0, 0, np.sqrt(0.5), np.sqrt(0.5)])
    assert f.top_z == pytest.approx(0.74)
    centre, normal, along, half = f.face("+x")
    np.testing.assert_allclose(centre, [1.0, 2.6], atol=1e-12)
    np.testing.assert_allclose(normal, [0.0, 1.0], atol=1e-12)
    np.testing.assert_allclose(along, [-1.0, 0.0], atol=1e-12)
    assert half == pytest.approx(0.4)
    assert polygons_overlap(f.footprint(), f.footprint() + 0.5)
    assert not polygons_overlap(f.footprint(), f.footprint() + np.array([0.8, 0.0]))


def test_variants_differ_and_like_real_is_close() -> None:
    sim, like = KITCHENS["robot_similar"], KITCHENS["vr_like_real"]
    assert like.room == sim.room and like.seat_side == sim.seat_side
    for a in sim.furniture:
        if a.cls not in ("Wall", "Floor"):
            b = like.surface(a.cls)
            assert np.abs(np.subtract(a.position, b.position)).max() <= 0.1 + 1e-9, a.cls
            assert np.abs(np.subtract(a.size, b.size)).max() <= 0.1 + 1e-9, a.cls
            assert abs(a.yaw - b.yaw) <= np.radians(5), a.cls
    sinks = {n: KITCHENS[n].surface("SinkArea") for n in ("robot_similar", "vr_var1", "vr_var2", "vr_var3")}
    assert len({round(s.yaw, 3) for s in sinks.values()}) == 4
    widths = [KITCHENS[n].surface("SinkArea").size[1] for n in ("vr_var1", "vr_var2", "vr_var3")]
    assert min(widths) >= 1.2 and max(widths) <= 2.6 and max(widths) - min(widths) >= 1.0
    seats = {KITCHENS[n].seat_side for n in ("vr_var1", "vr_var2", "vr_var3")}
    assert len(seats) == 3


def test_renamed_changes_every_id_only() -> None:
    k = KITCHENS["vr_var1"]
    r = k.renamed("abc")
    assert [f.cls for f in r.furniture] == [f.cls for f in k.furniture]
    assert [f.position for f in r.furniture] == [f.position for f in k.furniture]
    assert not {f.name for f in r.furniture} & {f.name for f in k.furniture}
    assert len({f.name for f in r.furniture}) == len(r.furniture)
    assert r.furniture[0].name.startswith("Floor_") and r == k.renamed("abc") and r != k.renamed("abd")


def test_robot_kitchen_map_equals_the_data(tmp_path: Path) -> None:
    k = KITCHENS["robot_similar"]
    path = write_kitchen_map(k, tmp_path)
    assert path == tmp_path / "robot_similar" / "SemanticMap.owl"
    smap = read_semantic_map(path)
    assert smap.map_iri == "http://knowrob.org/kb/u_map.owl#SemanticEnvironmentMap_robot_similar"
    assert set(smap.objects) == {f.name for f in k.furniture}
    for f in k.furniture:
        assert smap.objects[f.name] == KR + f.cls
        assert smap.dimensions[f.name] == pytest.approx(f.size, abs=1e-6)
        assert smap.dynamic[f.name] is False
        np.testing.assert_allclose(smap.initial_poses.pose_at(f.name, 0.0), f.pose(), atol=2e-6)


def test_object_models() -> None:
    assert set(OBJECTS) == {"Bowl", "Cup", "Spoon", "Fork"}
    assert FACES == ("top", "bottom", "front", "back", "left-side", "right-side")
    for o in OBJECTS.values():
        assert sum(o.grasps.values()) == pytest.approx(1.0)
        assert all(g in FACES or g == "handle" for g in o.grasps)
    assert OBJECTS["Cup"].handle_face == "right-side" and OBJECTS["Cup"].grasp_face("handle") == "right-side"
    assert OBJECTS["Bowl"].grasps["top"] == 0.8
    with pytest.raises(ValueError, match="got 'handle'"):
        OBJECTS["Bowl"].grasp_face("handle")
    assert [face_of_vector(v) for v in ([0, 0, 0.1], [-0.1, 0.02, 0.03], [0.1, 0, 0], [0, 0.1, 0],
                                        [0.01, -0.12, 0.02], [0, 0, -0.1])] == \
        ["top", "front", "back", "left-side", "right-side", "bottom"]
