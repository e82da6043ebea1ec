"""Screenshots of the console's 3D scene at three window sizes, for people to look at.

    python -m tests.browser.scene_screens OUT_DIR [DATA_DIR]

builds the data of the scene's browser tests (or takes DATA_DIR, built before), serves it and
saves ``OUT_DIR/<name>-<width>.png`` for 1024×768, 1600×900 and 2560×1440: ``robot-kitchen``
(a PR2 episode in robot_similar while it carries an object), ``rvys-last`` (RvYS at its last
sample), ``trajectory-answer`` (an actor_trajectory/5 solution drawn) and ``params-heatmap``
(the parameters panel with the learned base-location heatmap).
"""
from __future__ import annotations

import sys
import tempfile
import time
from pathlib import Path
from typing import Any, Callable

from selenium.webdriver.common.by import By
from selenium.webdriver.support.ui import Select, WebDriverWait

from tests.browser import _chromium
from tests.browser._scene_data import EPISODES, build

SIZES = ((1024, 768), (1600, 900), (2560, 1440))


def _wait(d: Any, cond: Callable[[Any], Any]) -> Any:
    return WebDriverWait(d, 60).until(cond)


def _pick(d: Any, episode: str) -> None:
    Select(d.find_element(By.ID, "episode-picker")).select_by_value(episode)
    _wait(d, lambda d: d.execute_script("return window.kbScene.player.data?.episode") == episode)


def _query(d: Any, text: str) -> None:
    editor = d.find_element(By.ID, "editor")
    editor.clear()
    editor.send_keys(text)
    d.find_element(By.ID, "run").click()
    _wait(d, lambda d: d.find_elements(By.CSS_SELECTOR, "#results tbody tr"))


def robot_kitchen(d: Any) -> None:
    _pick(d, "Scene_000")
    _query(d, "occurs('Scene_000', E, S, T), type(E, 'Delivering'), property(E, objectActedOn, O)")
    d.find_element(By.CSS_SELECTOR, "#results tbody tr td.row-number").click()
    _wait(d, lambda d: d.execute_script("return window.kbScene.player.t") > 0)
    d.execute_script("window.kbScene.player.onTime(window.kbScene.player.t + 0.0005)")


def rvys_last(d: Any) -> None:
    _pick(d, "RvYS")
    d.execute_script("const s = document.querySelector('#time'); s.value = s.max; s.dispatchEvent(new Event('input'))")


def trajectory_answer(d: Any) -> None:
    _pick(d, "RvYS")
    _query(d, "actor_trajectory('RvYS', 'RightHand_uNGy', 0.0, 0.1, Trajectory)")
    d.find_element(By.CSS_SELECTOR, "#results tbody tr td.row-number").click()
    _wait(d, lambda d: d.find_elements(By.CSS_SELECTOR, ".time-mark"))


def params_heatmap(d: Any) -> None:
    d.find_element(By.CSS_SELECTOR, "#params-panel summary").click()
    _wait(d, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#params-parameter option")) == 7)
    for field, value in (("params-parameter", "base_location_for_grasping"), ("params-source", "learned"),
                         ("params-arm", "right"), ("params-grasp", "top")):
        Select(d.find_element(By.ID, field)).select_by_value(value)
    d.find_element(By.ID, "params-ask").click()
    _wait(d, lambda d: "heatmap" in d.find_element(By.ID, "params-status").text)


SCENES = {"robot-kitchen": robot_kitchen, "rvys-last": rvys_last, "trajectory-answer": trajectory_answer,
          "params-heatmap": params_heatmap}


def main(out: Path, data: Path | None = None) -> list[Path]:
    """Save every scene at every size into ``out``; returns the files."""
    out.mkdir(parents=True, exist_ok=True)
    saved = []
    with tempfile.TemporaryDirectory() as tmp:
        data = data or build(Path(tmp) / "data")
        with _chromium.serving(data, EPISODES) as url:
            for width, height in SIZES:
                with _chromium.chromium(Path(tmp) / f"chromium-{width}", width, height) as d:
                    d.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                                      {"width": width, "height": height, "deviceScaleFactor": 1, "mobile": False})
                    for name, show in SCENES.items():
                        d.get(url + "/")
                        _wait(d, lambda d: d.execute_script("return document.body.classList.contains('ready')"))
                        show(d)
                        time.sleep(0.8)  # meshes and the next frame
                        path = out / f"{name}-{width}.png"
                        d.save_screenshot(str(path))
                        saved.append(path)
    return saved


if __name__ == "__main__":
    for p in main(Path(sys.argv[1]), Path(sys.argv[2]) if len(sys.argv) > 2 else None):
        print(p)
