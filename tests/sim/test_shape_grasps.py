"""The ShapeGrasps experiment's orientations and the simulated operator's grasp table."""
from __future__ import annotations

import math

import numpy as np
import pytest

from kb.pose import matrix_from_pose, quaternion_from_yaw
from sim.experiments.shape_grasps import DEMOS_PER_OBJECT, MIN_UNSEEN_DEG, demo_yaws, test_yaws as yaws_of_trials
from sim.robot.grasplab.operator import GRASPS, Grasp, comfortable_tool2obj
from sim.robot.grasplab.world import object_names

pytestmark = pytest.mark.sim


def test_every_object_has_a_grasp_and_quarter_turn_demonstrations() -> None:
    assert sorted(GRASPS) == sorted(object_names())
    assert len(object_names()) == 10
    # The hammer is the sixth object: offset 0.35 + 5 * 0.11 = 0.90 rad, then a quarter turn apart.
    assert demo_yaws("hammer") == [0.9, round(0.9 + math.pi / 2, 4), round(0.9 + math.pi, 4), round(0.9 + 1.5 * math.pi, 4)]
    assert len(demo_yaws("lamp")) == DEMOS_PER_OBJECT


def test_trial_orientations_are_seeded_and_unseen() -> None:
    trials = yaws_of_trials("cup", 10, seed=0)
    assert trials == yaws_of_trials("cup", 10, seed=0)
    assert trials != yaws_of_trials("cup", 10, seed=1)
    for yaw, dist in trials:
        gaps = [min(abs(yaw - d) % (2 * math.pi), 2 * math.pi - abs(yaw - d) % (2 * math.pi)) for d in demo_yaws("cup")]
        assert dist == pytest.approx(min(gaps))
        assert math.degrees(dist) >= MIN_UNSEEN_DEG


def test_the_flipped_grasp_is_turned_by_pi_about_the_palm_normal_through_the_pivot() -> None:
    g = Grasp((0.1, 0.02, 0.3, 0.0, 0.0, 0.0, 1.0), (0.0,) * 16, (0.0,) * 16, "", pivot=(0.0, 0.0, 0.0),
              normal=(0.0, 0.0, 1.0))
    # A half turn about +z through the origin: (x, y, z) -> (-x, -y, z), the frame turned by pi about z.
    m = matrix_from_pose(list(g.flipped()))
    np.testing.assert_allclose(m[:3, 3], [-0.1, -0.02, 0.3], atol=1e-12)
    np.testing.assert_allclose(m[:3, :3], np.diag([-1.0, -1.0, 1.0]), atol=1e-12)


def test_the_operator_points_the_fingers_away_from_themself() -> None:
    hammer = GRASPS["hammer"]
    for yaw in np.linspace(0.0, 2 * math.pi, 9):
        obj = [0.5, 0.0, 0.0, *quaternion_from_yaw(yaw).tolist()]
        from kb.pose import pose_compose

        fingers = matrix_from_pose(pose_compose(obj, comfortable_tool2obj(hammer, obj)))[:3, 2]
        assert fingers[0] >= -1e-9  # the person stands at the origin, the hammer at +x
    scissors = GRASPS["scissors"]
    obj = [0.5, 0.0, 0.0, *quaternion_from_yaw(math.pi).tolist()]
    assert comfortable_tool2obj(scissors, obj) == list(scissors.tool2obj)


def test_a_low_handle_keeps_the_palm_down_tool_frame_on_the_table() -> None:
    from sim.robot.grasplab.operator import palm_down

    # A 14 mm high handle along +y: fingers along n x a = (0, 0, -1) x (0, 1, 0) = (1, 0, 0), so the
    # tool frame is 0.0285 + 0.025 = 0.0535 m behind the centre; its height 0.007 - (0.03 - 0.005 - 0.007)
    # = -0.011 m would put the thumb into the table, so it is raised to z = 0.
    low = matrix_from_pose(list(palm_down((0.0, 0.0, 0.007), (0.0, 1.0, 0.0), 0.025, 0.007)))
    np.testing.assert_allclose(low[:3, 3], [-0.0535, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(low[:3, 0], [0.0, 0.0, -1.0], atol=1e-12)  # the palm's normal points down
    # A handle 0.05 m up: 0.05 - (0.03 - 0.005 - 0.01) = 0.035 m, above the table, unchanged.
    high = matrix_from_pose(list(palm_down((0.0, 0.0, 0.05), (0.0, 1.0, 0.0), 0.025, 0.01)))
    np.testing.assert_allclose(high[:3, 3], [-0.0535, 0.0, 0.035], atol=1e-12)


def test_the_trajectory_is_thinned_to_evenly_spaced_waypoints_with_both_ends() -> None:
    from sim.robot.grasplab.trial import _waypoints

    traj = np.arange(5.0)[:, None] * np.ones((1, 4))
    # linspace(0, 4, 3) = 0, 2, 4
    np.testing.assert_array_equal(_waypoints(traj, 3)[:, 0], [0.0, 2.0, 4.0])
    np.testing.assert_array_equal(_waypoints(traj, 9)[:, 0], [0.0, 1.0, 2.0, 3.0, 4.0])


def test_the_hand_has_the_rubber_skin_of_hand16_json_and_the_table_its_friction() -> None:
    from sim.robot.grasplab.world import TABLE_FRICTION, GraspLab

    with GraspLab(robot=False) as lab:
        p = lab.p
        for link in (-1, lab.fingers[0], lab.fingers[15]):
            info = p.getDynamicsInfo(lab.body, link, physicsClientId=lab.client)
            assert info[1] == pytest.approx(1.5)  # lateral friction
            assert info[7] == pytest.approx(0.005)  # spinning friction
            assert (info[9], info[8]) == (pytest.approx(10000.0), pytest.approx(100.0))  # stiffness, damping
        assert p.getDynamicsInfo(lab.table, -1, physicsClientId=lab.client)[1] == pytest.approx(TABLE_FRICTION) == 0.4
        assert p.getPhysicsEngineParameters(physicsClientId=lab.client)["fixedTimeStep"] == pytest.approx(1.0 / 120.0)


def test_the_squeeze_drives_each_flexion_joint_further_within_its_limit() -> None:
    from sim.robot.grasplab.hand import load_hand, squeeze_depths, squeezed

    hand = load_hand()
    # Joints 0-3 of each finger: spread, then flexion 1, 2, 3 driven 1.0, 0.5 and 0.3 rad further.
    assert squeezed(hand, [0.0] * 16) == [0.0, 1.0, 0.5, 0.3] * 4
    # 1.3 + 1.0 = 2.3 is beyond joint 1's upper limit 1.6; 1.3 + 0.5 = 1.8 beyond joint 2's 1.7.
    assert squeezed(hand, [0.2, 1.3, 1.3, 1.0] * 4) == [0.2, 1.6, 1.7, 1.3] * 4
    # A plan's own depths (16, spread joints ignored): 0.2 + 0.1 = 0.3 rad; 1.3 + 0.4 = 1.7 beyond 1.6.
    depths = [9.0, 0.1, 0.2, 0.3, 9.0, 0.4, 0.0, 0.0] * 2
    assert squeezed(hand, [0.2] * 16, depths) == pytest.approx([0.2, 0.3, 0.4, 0.5, 0.2, 0.6, 0.2, 0.2] * 2)
    assert squeezed(hand, [0.2, 1.3, 1.3, 1.0] * 4, depths)[5] == 1.6
    assert squeeze_depths(hand, 2.0) == [0.0, 2.0, 1.0, 0.6] * 4
    assert squeezed(hand, [0.0] * 16, squeeze_depths(hand, 0.5)) == [0.0, 0.5, 0.25, 0.15] * 4
    with pytest.raises(ValueError, match="expected 16 squeeze depths, got 3"):
        squeezed(hand, [0.0] * 16, [0.1, 0.2, 0.3])


def test_the_ablations_run_beside_the_method_on_the_same_yaws(tmp_path) -> None:
    from sim.experiments.shape_grasps import trial_tasks

    tasks = trial_tasks(runs=2, seed=0, ablation_runs=1, log=tmp_path / "trials.jsonl")
    # Yaw 0 of the ten objects with the four variants, then yaw 1 with the method alone.
    assert len(tasks) == 10 * 4 + 10
    assert [(t[0], t[3], t[4], t[5]) for t in tasks[:4]] == [
        ("screwdriver", "clusters", "dmp", True), ("screwdriver", "whole", "dmp", True),
        ("screwdriver", "clusters", "line", True), ("screwdriver", "clusters", "dmp", False)]
    assert tasks[0][1] == tasks[1][1] == tasks[2][1] == tasks[3][1] == yaws_of_trials("screwdriver", 2, 0)[0][0]
    assert [(t[0], t[3], t[5]) for t in tasks[40:42]] == [("screwdriver", "clusters", True), ("cup", "clusters", True)]
    assert tasks[40][1] == yaws_of_trials("screwdriver", 2, 0)[1][0]


def test_practice_orientations_keep_away_from_demonstrations_and_trials(tmp_path) -> None:
    import json

    from sim.experiments.shape_grasps import practice_tasks, practice_yaws

    drills = practice_yaws("cup", 4, seed=0, trials=10)
    assert len(drills) == 4 and drills != practice_yaws("cup", 4, seed=1, trials=10)
    tested = [y for y, _ in yaws_of_trials("cup", 10, seed=0)]
    for k, (yaw, dist) in enumerate(drills):
        def gap(d: float) -> float:
            return min(abs(yaw - d) % (2 * math.pi), 2 * math.pi - abs(yaw - d) % (2 * math.pi))

        # Beside the k-th demonstrated yaw (10-45 degrees off), 10 degrees or more from every trial's.
        assert dist == pytest.approx(gap(demo_yaws("cup")[k])) == pytest.approx(min(gap(d) for d in demo_yaws("cup")))
        assert MIN_UNSEEN_DEG <= math.degrees(dist) <= 45.0 + 1e-6
        assert math.degrees(min(gap(t) for t in tested)) >= MIN_UNSEEN_DEG
    log = tmp_path / "practice.jsonl"
    tasks = practice_tasks(4, 10, 0, log)
    assert len(tasks) == 40 and tasks[4][:4] == ("cup", drills[0][0], drills[0][1], "ShapeGraspPractice_cup_0_0")
    row = {"object": "cup", "yaw": drills[0][0], "min_demo_distance_deg": 20.0, "registration": "clusters",
           "motion": "dmp", "success": True, "held_s": 10.0, "lifted_m": 0.15, "recognised": "Cup",
           "class_probability": 1.0, "match_rate": 1.0, "episode": "d", "approach_error_m": 0.0, "plan_s": 0.1,
           "trial_s": 5.0, "error": "", "experience": False}
    log.write_text(json.dumps(row) + "\n")
    assert [t[3] for t in practice_tasks(4, 10, 0, log)].count("ShapeGraspPractice_cup_0_0") == 0
    assert [t[3] for t in practice_tasks(4, 10, 0, log, done=True)] == ["ShapeGraspPractice_cup_0_0"]
    del row["experience"]  # a row written before the practice existed
    log.write_text(json.dumps(row) + "\n")
    with pytest.raises(ValueError, match=r"expected trial rows with 'experience' in .*practice.jsonl, got one "
                                         r"without it at line 1"):
        practice_tasks(4, 10, 0, log)


def test_the_pinch_frame_puts_the_fingertips_centre_on_the_object_point() -> None:
    from sim.robot.grasplab.operator import PinchShape, pinch_tool2obj

    # Tilt 0: fingertips -> thumb is tool -z, down is tool +x. With the thumb towards object +x:
    # tool x -> object -z, tool z -> object -x, tool y -> object -y (a right-handed half turn).
    shape = PinchShape((0.0,) * 3, (0.0,) * 4, (0.0,) * 3, (0.0,) * 4, 0.0, (0.05, 0.0, 0.02))
    m = matrix_from_pose(list(pinch_tool2obj(shape, (0.1, 0.2, 0.01), (1.0, 0.0, 0.0))))
    np.testing.assert_allclose(m[:3, :3], [[0, 0, -1], [0, -1, 0], [-1, 0, 0]], atol=1e-12)
    # translation: (0.1, 0.2, 0.01) - R (0.05, 0, 0.02) = (0.1, 0.2, 0.01) - (-0.02, 0, -0.05)
    np.testing.assert_allclose(m[:3, 3], [0.12, 0.2, 0.06], atol=1e-12)


def test_the_wrench_pinch_puts_three_fingertips_12_mm_up_across_the_jaw_head() -> None:
    import json

    from kb.pose import pose_compose
    from sim.robot.grasplab.hand import HAND_FILE
    from sim.robot.grasplab.world import GraspLab

    lengths = {k: v["length"] for k, v in json.loads(HAND_FILE.read_text(encoding="utf-8"))["links"].items()}
    g = GRASPS["wrench"]
    with GraspLab(robot=False) as lab:
        lab.place_free_hand(list(g.tool2obj))  # the object frame is the map here
        lab.set_fingers(list(g.preshape), reset=True)
        tips = {f: pose_compose(lab.link_pose(lab._index[f"{f}_link_3"]), [0, 0, lengths[f"{f}_link_3"], 0, 0, 0, 1])[:3]
                for f in ("index", "middle", "thumb")}
        palm_z = lab.palm_pose()[2]
    # the jaw head is 65 mm across y (centre y = 0.0008); the gap is 65 + 19 + 20 = 104 mm
    np.testing.assert_allclose([t[2] for t in tips.values()], [0.012] * 3, atol=1e-3)
    np.testing.assert_allclose([tips["index"][0], tips["middle"][0], tips["thumb"][0]], [0.065, 0.095, 0.08], atol=1e-3)
    assert tips["thumb"][1] - tips["index"][1] == pytest.approx(0.104, abs=1e-3)
    assert (tips["thumb"][1] + tips["index"][1]) / 2 == pytest.approx(0.0008, abs=1e-3)
    assert palm_z > 0.1  # the palm well above the table


def test_held_needs_the_object_up_and_touching_the_hand() -> None:
    from sim.robot.grasplab.trial import held_now
    from sim.robot.grasplab.world import GraspLab

    with GraspLab(robot=False) as lab:
        lab.place_free_hand([0.5, 0.0, 0.5, 0.0, 0.0, 0.0, 1.0])
        far = lab.add_object("cup", [0.0, 0.5, 0.6, 0.0, 0.0, 0.0, 1.0])  # 0.6 m up, touching nothing
        touching = lab.add_object("cup", [*lab.palm_pose()[:3], 0.0, 0.0, 0.0, 1.0])  # inside the palm
        lab.step(1)
        assert not held_now(lab, far, 0.0)  # up, but not in the hand
        assert lab.hand_contacts(touching) > 0
        assert held_now(lab, touching, 0.0)
        assert not held_now(lab, touching, 0.48)  # in the hand but not 5 cm above that rest


def test_a_practice_yaw_crowded_by_trials_is_the_draw_farthest_from_them() -> None:
    from sim.experiments.shape_grasps import _beside

    # Trial yaws every 0.1 rad (5.7 degrees) from 0.1 to 1.9: no yaw 10-45 degrees beside 1.0 is 10 degrees
    # from all of them; the best gap is half the spacing, 2.86 degrees.
    tested = [round(0.1 * k, 4) for k in range(1, 20)]
    yaw, dist = _beside(np.random.default_rng(0), 1.0, [1.0], tested)
    assert dist == pytest.approx(abs(yaw - 1.0)) and MIN_UNSEEN_DEG <= math.degrees(dist) <= 45.0 + 1e-6
    assert 2.5 <= math.degrees(min(abs(yaw - t) for t in tested)) <= 2.87
    # A trial yaw far away changes nothing: the first draw is taken.
    far = _beside(np.random.default_rng(0), 1.0, [1.0], [3.0])
    assert far == _beside(np.random.default_rng(0), 1.0, [1.0], [])
