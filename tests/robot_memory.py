"""The memory most robot-side tests start from: the robot's kitchen maps, plus VR LogDirs."""
from __future__ import annotations

from pathlib import Path
from typing import Any

from kb.memory import Memory


def robot_memory(root: Path, *logs: Path, kitchens: tuple[str, ...] = ("robot_similar",),
                 **settings: Any) -> Memory:
    """A memory in ``root/kb-data`` (``Settings`` fields as keywords, e.g. ``api_token``) with the
    semantic maps of ``kitchens`` (written under ``root/kitchens``) and the episodes in ``logs``
    ingested."""
    from kb.readers import discover, read_episode
    from kb.settings import Settings
    from sim.vr.kitchens import KITCHENS, write_kitchen_map

    maps = [write_kitchen_map(KITCHENS[k], root / "kitchens") for k in kitchens]
    memory = Memory(Settings(data_dir=root / "kb-data", _env_file=None, progress=False, **settings))
    for src in discover([*logs, *maps]):
        memory.ingest(read_episode(src))
    return memory
