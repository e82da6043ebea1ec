"""A teleoperation sequence written as a USemLog episode and read back through bone_pose/5 and
actor_trajectory/5 equals the recorded frames (float32, as the logger writes them)."""
from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from sim.robot.humanoid.body import load_spec
from sim.robot.humanoid.episode import write_episode
from sim.robot.humanoid.operator import Recording

pytestmark = [pytest.mark.sim, pytest.mark.prolog]


def _recording() -> Recording:
    """Five frames at 20 Hz: every part moves 1 cm along x per frame (more than the 0.5 cm the
    log's delta encoding needs), orientations differ per part; the box rises 1 cm per frame from
    the third frame on, when it has left the desk."""
    rng = np.random.default_rng(3)
    n = 5
    base = rng.uniform(-0.5, 0.5, (20, 3))
    q = rng.normal(size=(20, 4))
    q /= np.linalg.norm(q, axis=1, keepdims=True)
    parts = np.zeros((n, 20, 7))
    for i in range(n):
        parts[i, :, :3] = base + [0.01 * i, 0.0, 0.0]
        parts[i, :, 3:] = q
    box = np.tile([0.3, 0.12, 0.76, 0.0, 0.0, 0.0, 1.0], (n, 1))
    box[2:, 2] += 0.01 * np.arange(1, n - 1)
    return Recording(np.arange(n) / 20.0, parts, box, np.array([0, 0, 1, 1, 1.0]),
                     np.array([True, True, False, False, False]), np.array([False, True, True, True, True]))


def test_frames_read_back_through_the_predicates_equal_the_recorded_ones(tmp_path: Path) -> None:
    from kb.memory import Memory
    from kb.readers import discover, read_episode
    from kb.settings import Settings
    from learners.motion.dataset import read_demonstrations
    from queries.engine import Engine

    rec = _recording()
    write_episode(tmp_path / "logs", "Teleop_P1_above_0", load_spec(), rec, "above", "P1")
    memory = Memory(Settings(data_dir=tmp_path / "kb", _env_file=None))
    for src in discover([tmp_path / "logs"]):
        memory.ingest(read_episode(src))
    engine = Engine(memory)
    try:
        (demo,) = read_demonstrations(engine)
    finally:
        engine.close()
    assert (demo.tag, demo.approach, demo.position) == ("Teleop_P1_above_0", "above", "P1")
    # the grasp starts at the trigger pull (frame 2) and ends with the episode (0.2 s): 5 frames
    np.testing.assert_array_equal(demo.times, np.float32(np.arange(5) / 20.0).astype(float))
    np.testing.assert_array_equal(demo.parts, rec.parts.astype(np.float32).astype(float))
    np.testing.assert_array_equal(demo.box, rec.box.astype(np.float32).astype(float))
