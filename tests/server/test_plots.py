"""The plots: hand speeds worked out by hand, the PNG routes over the real logs, and which files
under results/ are served."""
from __future__ import annotations

from pathlib import Path
from typing import Iterator

import numpy as np
import pytest
from fastapi.testclient import TestClient

from kb.settings import Settings
from server.app import create_app
from server.plots import hand_speeds
from server.routers.plots import RESULTS, result_figures

pytestmark = pytest.mark.prolog

PNG = b"\x89PNG\r\n\x1a\n"


@pytest.fixture(scope="module")
def client(engine: object, real_settings: Settings) -> Iterator[TestClient]:
    with TestClient(create_app(real_settings, engine=engine)) as c:
        yield c


def test_hand_speeds_between_samples() -> None:
    # 5 m (a 3-4-5 step) in 2 s: 2.5 m/s at t = 1 s; a repeated time is skipped; then 1 m up in
    # 0.5 s: 2 m/s at t = 2.25 s.
    times = np.array([0.0, 2.0, 2.0, 2.5])
    positions = np.array([[0, 0, 0], [3, 4, 0], [3, 4, 0], [3, 4, 1]], dtype=float)
    mid, speed = hand_speeds(times, positions)
    assert mid.tolist() == [1.0, 2.25]
    assert speed.tolist() == [2.5, 2.0]


def test_episode_plots_are_pngs(client: TestClient) -> None:
    listing = client.get("/api/plots/episodes/RvYS").json()
    assert [(p["name"], p["available"]) for p in listing["plots"]] == [("events", True), ("hand-speed", True)]
    r = client.get("/api/plots/episodes/RvYS/events.png")
    assert r.status_code == 200 and r.headers["content-type"] == "image/png" and r.content.startswith(PNG)
    assert r.headers["x-content-type-options"] == "nosniff"
    # u_0 (2016) has no pose log: no hand to plot.
    assert [p["available"] for p in client.get("/api/plots/episodes/u_0").json()["plots"]] == [True, False]
    r = client.get("/api/plots/episodes/u_0/hand-speed.png")
    assert r.status_code == 404 and r.json()["error"]["kind"] == "no_hand_poses"
    assert client.get("/api/plots/episodes/u_0/velocity.png").json()["error"]["kind"] == "unknown_plot"
    assert client.get("/api/plots/episodes/nope/events.png").status_code == 404


def test_only_listed_result_figures_are_served(client: TestClient, tmp_path: Path) -> None:
    (tmp_path / "a").mkdir()
    (tmp_path / "a" / "one.png").write_bytes(PNG)
    (tmp_path / "notes.md").write_text("not a figure")
    (tmp_path / "link.png").symlink_to(tmp_path / "a" / "one.png")
    assert result_figures(tmp_path) == ["a/one.png"]
    assert result_figures(tmp_path / "missing") == []

    listed = client.get("/api/plots/results").json()
    assert [f["path"] for f in listed] == result_figures(RESULTS) and "experiments/experiments.png" in \
        [f["path"] for f in listed]
    r = client.get("/api/plots/results/experiments/experiments.png")
    assert r.status_code == 200 and r.content == (RESULTS / "experiments" / "experiments.png").read_bytes()
    for path in ("README.md", "..%2Fpyproject.toml", "experiments/../../pyproject.toml"):
        assert client.get(f"/api/plots/results/{path}").status_code == 404


def test_docs_page_uses_the_vendored_swagger_ui(client: TestClient) -> None:
    html = client.get("/docs").text
    assert "/static/vendor/swagger-ui/swagger-ui-bundle.js" in html and "cdn" not in html.lower()
    assert "https://" not in html
    assert client.get("/static/vendor/swagger-ui/swagger-ui-bundle.js").status_code == 200
    assert client.get("/redoc").status_code == 404
