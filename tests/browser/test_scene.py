"""Browser tests of the console's 3D scene: real logs, simulated VR and robot episodes, the real service,
headless Chromium.

The data dir (``tests/browser/_scene_data.py``) holds RvYS, one 20 s VR episode, the robot_similar
kitchen, PR2 and Boxy table-setting runs and the models learned from them; ``kb serve`` serves it.
Expected values come from the logs and the URDFs, worked out beside each test.
"""
from __future__ import annotations

import math
import os
import urllib.error
import urllib.request
from pathlib import Path
from typing import Any, Iterator

import pytest

from tests.browser import _chromium

pytestmark = [pytest.mark.browser, pytest.mark.prolog, pytest.mark.sim]

if not _chromium.available():
    pytest.skip("needs Debian's chromium and chromium-driver: run `make browser-deps`", allow_module_level=True)
pytest.importorskip("selenium.webdriver", reason="needs selenium: pip install -e '.[dev]'")
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.common.keys import Keys  # noqa: E402
from selenium.webdriver.support.ui import Select, WebDriverWait  # noqa: E402

from tests.browser._scene_data import EPISODES, VR_TAG, build  # noqa: E402

WAIT = 30.0
RVYS_RIGHT_LAST = (5.7426533699035645, [-2.927236795425415, -1.4468293190002441, 1.0626922845840454])  # the tail file
RVYS_RIGHT_BEFORE = (0.11328042298555374, [-2.714428424835205, -2.251359462738037, 1.2979191541671753])  # the head file


@pytest.fixture(scope="module")
def base_url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    # KB_SCENE_TEST_DATA: a data dir built by _scene_data.build before, to rerun the tests quickly
    prebuilt = os.environ.get("KB_SCENE_TEST_DATA")
    data = Path(prebuilt) if prebuilt else build(tmp_path_factory.mktemp("scene"))
    with _chromium.serving(data, EPISODES) as url:
        yield url


@pytest.fixture(scope="module")
def driver(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    with _chromium.chromium(tmp_path_factory.mktemp("chromium")) as d:
        yield d


@pytest.fixture
def page(driver: Any, base_url: str) -> Any:
    driver.get(base_url + "/")
    wait(driver, lambda d: d.execute_script("return document.body.classList.contains('ready')"))
    driver.get_log("browser")
    return driver


def wait(driver: Any, condition: Any, timeout: float = WAIT) -> Any:
    return WebDriverWait(driver, timeout).until(condition)


def pick(page: Any, episode: str) -> None:
    Select(page.find_element(By.ID, "episode-picker")).select_by_value(episode)
    wait(page, lambda d: d.execute_script("return window.kbScene.player.data?.episode") == episode
         and not d.find_element(By.ID, "scene-message").is_displayed())


def js(page: Any, body: str, *args: Any) -> Any:
    """Run ``body`` with ``v`` the SceneView and ``p`` the player."""
    return page.execute_script(f"const v = window.kbScene.view, p = window.kbScene.player; {body}", *args)


def caption(page: Any) -> str:
    return str(page.find_element(By.ID, "scene-caption").text)


def run_query(page: Any, text: str, rows: int) -> None:
    """Run a query and wait for ``rows`` solutions (0: at least one)."""
    editor = page.find_element(By.ID, "editor")
    editor.clear()
    editor.send_keys(text)
    page.find_element(By.ID, "run").click()
    wait(page, lambda d: not d.find_element(By.ID, "run").get_attribute("disabled")
         and (len(d.find_elements(By.CSS_SELECTOR, "#results tbody tr")) == rows if rows
              else len(d.find_elements(By.CSS_SELECTOR, "#results tbody tr")) > 0))


def severe(page: Any) -> list[str]:
    return [e["message"] for e in page.get_log("browser") if e["level"] == "SEVERE"]


def test_a_robot_episode_is_drawn_in_its_kitchen_with_its_body(page: Any) -> None:
    pick(page, "Scene_000")
    got = js(page, """
        const actor = (kind, arm) => [...v.actors.values()].find((g) => g.userData.actor.kind === kind
            && (!arm || g.userData.actor.arm === arm));
        const meshes = (g) => { let n = 0; g.traverse((o) => { if (o.isMesh) n += 1; }); return n; };
        const robot = actor('robot'), left = actor('gripper', 'left'), right = actor('gripper', 'right');
        const torso = robot.children[0].children[1].getWorldPosition(new robot.position.constructor());
        return {backdrop: v.backdrop.map((g) => g.name.replace(/_[^_]*$/, '')).sort(),
                shapes: [robot, left, right].map((g) => g.userData.shape), meshes: [robot, left, right].map(meshes),
                torsoZ: torso.z - robot.position.z, arms: v.arms.length,
                labels: v.labels.children.map((s) => s.userData.text)}""")
    # the robot_similar map: its 12 pieces, the floor and walls among them
    assert len(got["backdrop"]) == 12 and {"SinkArea", "DiningTable", "Floor"} <= set(got["backdrop"])
    # pr2.urdf: base_link, torso_lift_link, head_pan_link, head_tilt_link have a visual each (the arms are
    # left out); each gripper is its palm and two fingers
    assert got["shapes"] == ["urdf", "urdf", "urdf"] and got["meshes"] == [4, 3, 3]
    # the torso at torso_default 0.30 m: joint origin 0.8 m + 0.30 m, its box 0.17 m below the link
    assert got["torsoZ"] == pytest.approx(0.8 + 0.30 - 0.17, abs=1e-6)
    assert got["arms"] == 2
    assert {"PR2 (pr2)", "left gripper", "right gripper", "SinkArea", "DiningTable"} <= set(got["labels"])
    # t = 0 comes before the first sample (the recorder's first tick): said, and drawn faded at it
    assert "6 actors are before the first sample" in caption(page)
    # Fit view frames everything: every actor and kitchen piece (walls and floor aside) projects into the view
    page.find_element(By.ID, "scene-fit").click()
    outside = js(page, """
        const box = new v.camera.position.constructor();
        return [...v.backdrop, ...v.actors.values()].filter((g) => !g.userData.large).filter((g) => {
          const c = g.getWorldPosition(box).project(v.camera);
          return Math.abs(c.x) > 1 || Math.abs(c.y) > 1; }).map((g) => g.name)""")
    assert outside == []
    pick(page, "SceneBoxy_000")
    # boxy.urdf: base_link, torso_link, mast_link, head_pan_link, head_tilt_link
    assert js(page, """const r = [...v.actors.values()].find((g) => g.userData.actor.kind === 'robot');
        let n = 0; r.traverse((o) => { if (o.isMesh) n += 1; }); return [r.userData.actor.robot, n]""") == ["boxy", 5]
    assert severe(page) == []


def test_meshes_are_drawn_and_served_only_by_name(page: Any, base_url: str) -> None:
    pick(page, "Scene_000")
    got = js(page, """return Object.fromEntries([...v.actors.values()].filter((g) => g.userData.actor.kind === 'object')
        .map((g) => [g.name.split('_')[0], [g.userData.shape, g.children[0].geometry.attributes.position.count,
                                          g.children[0].scale.toArray()]]))""")
    # sim/models: bowl.obj has 672 triangles, cup.obj 420, spoon.obj 332 (3 vertices each), scaled to the
    # object models' sizes (sim/vr/objects.py)
    assert got == {"Bowl": ["mesh", 2016, pytest.approx([0.16, 0.16, 0.07])],
                   "Cup": ["mesh", 1260, pytest.approx([0.085, 0.115, 0.095])],
                   "Spoon": ["mesh", 996, pytest.approx([0.16, 0.035, 0.02])]}
    with urllib.request.urlopen(f"{base_url}/api/models/cup.obj") as r:
        assert r.status == 200 and r.read().count(b"\nf ") == 420
    for bad in ("cup_hull.obj", "..%2Fmodels%2Fcup.obj", "%2E%2E%2F%2E%2E%2Fpyproject.toml", "make_urdf.py", "x.obj"):
        with pytest.raises(urllib.error.HTTPError) as e:
            urllib.request.urlopen(f"{base_url}/api/models/{bad}")
        e.value.close()
        assert e.value.code == 404, bad


def test_the_slider_reaches_every_sample_and_says_how_poses_are_shown(page: Any) -> None:
    pick(page, "RvYS")
    slider = page.find_element(By.ID, "time")
    assert float(slider.get_attribute("max")) == RVYS_RIGHT_LAST[0]  # the right hand's last sample, not the rounded end
    slider.send_keys(Keys.END)
    wait(page, lambda d: "Sampled at 5.743 s" in caption(d))
    assert "Sampled at 5.743 s: LeftHand, RightHand" in caption(page)
    right = js(page, "return v.find('RightHand_uNGy').position.toArray()")
    assert right == pytest.approx(RVYS_RIGHT_LAST[1], abs=1e-5)
    # halfway between the right hand's samples at 0.113 s and 5.743 s
    mid = (RVYS_RIGHT_BEFORE[0] + RVYS_RIGHT_LAST[0]) / 2
    js(page, "p.onTime(arguments[0])", mid)
    assert js(page, "return v.find('RightHand_uNGy').position.toArray()") == pytest.approx(RVYS_RIGHT_BEFORE[1], abs=1e-5)
    assert caption(page).startswith("Poses held") and "RightHand 2.81 s ago" in caption(page)
    Select(page.find_element(By.ID, "scene-mode")).select_by_value("interpolate")
    halfway = [(a + b) / 2 for a, b in zip(RVYS_RIGHT_BEFORE[1], RVYS_RIGHT_LAST[1])]
    assert js(page, "return v.find('RightHand_uNGy').position.toArray()") == pytest.approx(halfway, abs=1e-5)
    assert caption(page).startswith("Poses interpolated")
    Select(page.find_element(By.ID, "scene-mode")).select_by_value("hold")
    # stepping: the previous sample of any actor before the last one is the right hand's at 0.113 s
    js(page, "p.onTime(arguments[0])", RVYS_RIGHT_LAST[0])
    page.find_element(By.ID, "scene-prev").click()
    assert js(page, "return p.t") == RVYS_RIGHT_BEFORE[0]


def test_scrubbing_and_playing_issue_no_request(page: Any) -> None:
    page.execute_script("performance.setResourceTimingBufferSize(100000)")
    pick(page, VR_TAG)
    api = "return performance.getEntriesByType('resource').map((e) => e.name).filter((n) => n.includes('/api/'))"
    before = page.execute_script(api)
    assert sum(1 for n in before if n.endswith(f"/api/episodes/{VR_TAG}/trajectories")) == 1
    span = js(page, "return p.data.span")
    assert span == pytest.approx([0.0, 20.116825103759766])
    moved = js(page, """const s = document.querySelector('#time'), h = v.find([...v.actors.keys()]
          .find((n) => n.startsWith('RightHand'))), seen = new Set();
        for (let k = 0; k <= 600; k++) { s.value = (k / 600) * arguments[0]; s.dispatchEvent(new Event('input'));
          seen.add(h.position.toArray().map((x) => x.toFixed(3)).join()); }
        return seen.size""", span[1])
    assert moved > 100  # the hand is drawn where it was at each of the 601 times
    page.find_element(By.ID, "scene-play").click()
    wait(page, lambda d: js(d, "return p.t") > 0.5, timeout=10)
    page.find_element(By.ID, "scene-play").click()
    assert page.execute_script(api) == before


def test_a_solution_row_is_drawn_and_moves_the_scene(page: Any) -> None:
    pick(page, "RvYS")
    run_query(page, "actor_trajectory('RvYS', 'RightHand_uNGy', 0.0, 0.1, Trajectory)", 1)
    page.find_element(By.CSS_SELECTOR, "#results tbody tr td.row-number").click()
    # the right hand's samples in [0, 0.1] s: at 0, 0.0223, 0.0491, 0.0801 and 0.0919 s (the head file)
    wait(page, lambda d: len(d.find_elements(By.CSS_SELECTOR, ".time-mark")) == 5)
    path = js(page, """const g = v.overlays.get('answer'); const l = g.children.find((o) => o.isLine);
        return [l.geometry.attributes.position.count, [...l.geometry.attributes.position.array.slice(0, 3)], p.t]""")
    assert path[0] == 5 and path[1] == pytest.approx([-2.77, -1.71, 0.97], abs=1e-6) and path[2] == 0.0
    run_query(page, "actor_pose('RvYS', 'RightHand_uNGy', 0.0, Pose)", 1)
    page.find_element(By.CSS_SELECTOR, "#results tbody tr td.row-number").click()
    marker = js(page, "return v.overlays.get('answer').children[0].position.toArray()")
    assert marker == pytest.approx([-2.77, -1.71, 0.97], abs=1e-6)
    run_query(page, "occurs('RvYS', E, S, T), S > 0, type(E, 'TouchingSituation'), property(E, inContact, O)", 0)
    row = page.find_element(By.CSS_SELECTOR, "#results tbody tr")
    heads = [th.text for th in page.find_elements(By.CSS_SELECTOR, "#results thead th")]
    start_cell = row.find_elements(By.TAG_NAME, "td")[heads.index("S")]
    full = start_cell.find_elements(By.CSS_SELECTOR, "[data-full]")  # a float shown rounded keeps its value there
    start = float(full[0].get_attribute("data-full") if full else start_cell.text)
    obj = row.find_elements(By.TAG_NAME, "td")[heads.index("O")].find_element(By.CSS_SELECTOR, "button.iri")
    iri = obj.get_attribute("title")
    row.find_element(By.CSS_SELECTOR, "td.row-number").click()
    wait(page, lambda d: js(d, "return p.t") == start)
    assert js(page, "const g = v.find(arguments[0]); return !!(g && g.userData.helper && g.userData.helper.visible)", iri)
    assert float(page.find_element(By.ID, "time").get_attribute("value")) == pytest.approx(start)
    # a solution naming another episode picks it first
    run_query(page, f"Episode = '{VR_TAG}', T = 2.5", 1)
    page.find_element(By.CSS_SELECTOR, "#results tbody tr td.row-number").click()
    wait(page, lambda d: js(d, "return p.data?.episode") == VR_TAG and js(d, "return p.t") == 2.5)
    assert severe(page) == []


def _learned_cells(base_url: str, query: str) -> int:
    """The number of 5 cm cells the 1000-sample answer falls into, binned here (floor of x / 0.05)."""
    import json

    with urllib.request.urlopen(f"{base_url}/api/params/base_location_for_grasping?{query}&samples=1000") as r:
        cands = json.load(r)["candidates"]
    return len({(math.floor(c["value"][0] / 0.05), math.floor(c["value"][1] / 0.05)) for c in cands})


def test_the_parameters_panel_draws_candidates_and_the_heatmap(page: Any, base_url: str) -> None:
    from urllib.parse import urlencode

    page.find_element(By.CSS_SELECTOR, "#params-panel summary").click()
    wait(page, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#params-parameter option")) == 7)
    Select(page.find_element(By.ID, "params-parameter")).select_by_value("object_likely_location")
    page.find_element(By.ID, "params-ask").click()
    wait(page, lambda d: "candidate" in d.find_element(By.ID, "params-status").text)
    assert js(page, "return p.data.episode") == "robot_similar"  # the kitchen is shown
    n = len(page.find_elements(By.CSS_SELECTOR, "#params-list li"))
    assert n >= 1 and js(page, "return v.overlays.get('params').children.filter((g) => g.userData.rank).length") == n
    page.find_element(By.CSS_SELECTOR, ".params-query summary").click()
    for field, value in (("params-parameter", "base_location_for_grasping"), ("params-source", "learned"),
                         ("params-arm", "right"), ("params-grasp", "top")):
        Select(page.find_element(By.ID, field)).select_by_value(value)
    page.find_element(By.ID, "params-ask").click()
    wait(page, lambda d: "heatmap" in d.find_element(By.ID, "params-status").text)
    got = js(page, """const g = v.overlays.get('params'), heat = g.children.find((o) => o.name === 'heatmap');
        const ring = g.children.find((o) => o.name === 'ring'), obj = g.children.find((o) => !o.userData.rank && o.isGroup
          && o.name !== 'ring');
        return {cells: heat.count, footprints: g.children.filter((o) => o.userData.rank).length,
                ring: ring.children.filter((o) => o.isLine).map((l) => l.geometry.attributes.position.getX(0)),
                object: obj.position.toArray()}""")
    asked = js(page, "return window.kbScene.params.lastQuery")  # the object pose and base pose it sent
    query = urlencode({"object_type": "cup", "environment": "robot_similar", "robot": "pr2", "source": "learned",
                       "arm": "right", "grasp": "top", "object_pose": asked["object_pose"],
                       "base_pose": asked["base_pose"]})
    assert got["cells"] == _learned_cells(base_url, query) > 0
    assert got["ring"] == pytest.approx([0.45, 0.85])  # pr2.json's reach ring around the object
    assert got["object"] == pytest.approx([float(v) for v in asked["object_pose"].split(",")[:3]])
    assert 1 <= got["footprints"] <= 10
    assert page.find_element(By.ID, "params-legend").is_displayed()
