"""The data dir of the scene's browser tests: real logs, a simulated VR episode, robot episodes and models.

``build(root)`` fills ``root/kb-data`` with RvYS (the real 2018 episode), one simulated VR
episode (``LikeReal_vr_like_real_000``, 20.1 s at 60 Hz, seed 1), the ``robot_similar``
kitchen, three heuristic table-setting runs of the PR2 (``Scene_000`` … ``Scene_002``) and one of
Boxy (``SceneBoxy_000``), logged through the real app, and the models ``kb learn`` trains from
the PR2 runs. About 20 s on an idle machine.
"""
from __future__ import annotations

from pathlib import Path

from tests.conftest import ROBCOG_RVYS
from tests.robot_memory import robot_memory

TOKEN = "scene-test-token"
VR_TAG = "LikeReal_vr_like_real_000"
PR2_RUNS = 3
#: The episodes of the data dir: RvYS, the VR episode, robot_similar, the PR2 runs, the Boxy run.
EPISODES = 4 + PR2_RUNS


def build(root: Path) -> Path:
    """Fill ``root/kb-data`` (see the module docstring); returns the data dir."""
    from fastapi.testclient import TestClient
    from typer.testing import CliRunner

    from queries.engine import Engine
    from server.app import create_app
    from server.cli import app as cli
    from sim.robot.executive import close_worlds, table_setting
    from sim.vr.batches import run_episode

    vr, _ = run_episode("vr_like_real", VR_TAG, seed=1, out_dir=root / "vr")
    memory = robot_memory(root, ROBCOG_RVYS, vr, api_token=TOKEN)
    engine = Engine(memory)
    try:
        with TestClient(create_app(memory.settings, engine=engine, announce=lambda _msg: None)) as client:
            for seed in range(PR2_RUNS):
                table_setting(client, "robot_similar", "pr2", "heuristics", seed, log_episode=f"Scene_{seed:03d}",
                              token=TOKEN)
            table_setting(client, "robot_similar", "boxy", "heuristics", 0, log_episode="SceneBoxy_000", token=TOKEN)
    finally:
        engine.close()
        close_worlds()
    data = root / "kb-data"
    result = CliRunner().invoke(cli, ["--data-dir", str(data), "learn", "--prefix", "Scene_"])
    if result.exit_code != 0:
        raise RuntimeError(f"expected kb learn to train the models, got: {result.output}")
    return data
