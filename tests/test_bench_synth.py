"""The benchmarks' synthetic memory: it is built in an empty directory and never over someone's data."""
from __future__ import annotations

from pathlib import Path

import pytest

from bench.synth import build_memory


def test_a_directory_with_other_data_is_refused_untouched(tmp_path: Path) -> None:
    data = tmp_path / "kb-data"
    data.mkdir()
    (data / "catalog.json").write_text("{}")
    with pytest.raises(ValueError, match=r"expected an empty directory or a synthetic benchmark memory "
                                         r"\(bench-synth.json\) at '.*kb-data', got something else"):
        build_memory(data, n_episodes=2, samples_total=40)
    assert [p.name for p in data.iterdir()] == ["catalog.json"] and (data / "catalog.json").read_text() == "{}"


def test_another_synthetic_memory_is_rebuilt_and_the_same_reused(tmp_path: Path) -> None:
    data = tmp_path / "synth"
    stats: dict = {}
    assert len(build_memory(data, n_episodes=2, samples_total=900000, stats=stats).episodes()) == 2
    assert stats["reused"] is False and stats["episodes"] == 2
    build_memory(data, n_episodes=2, samples_total=900000, stats=stats)
    assert stats["reused"] is True
    assert len(build_memory(data, n_episodes=3, samples_total=90000, stats=stats).episodes()) == 3
    assert stats["reused"] is False and stats["episodes"] == 3
