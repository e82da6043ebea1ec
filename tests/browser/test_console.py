"""Browser tests of the query console: the real service over the real logs, driven by headless Chromium.

The service runs as ``kb serve`` in a subprocess on a free port, over a data dir filled by
``kb ingest`` from ``tests/data``. Chromium and chromedriver are Debian's (``make browser-deps``).
Screenshots go to ``artifacts/`` in the repository root.
"""
from __future__ import annotations

import time
from typing import Any, Iterator
from urllib.parse import urlparse

import pytest

from tests.browser._browser import (ARTIFACTS, By, column, driver, open_console, result_rows, serve,  # noqa: F401
                                    severe_logs, type_query, wait_for, wait_rows)
from tests.conftest import ROBCOG_2016, ROBCOG_RVYS

from selenium.webdriver.support.ui import Select  # noqa: E402  (after _browser skips without selenium)

pytestmark = [pytest.mark.browser, pytest.mark.prolog]


@pytest.fixture(scope="module")
def base_url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    """URL of a running ``kb serve`` over u_0, u_1 and RvYS."""
    data = tmp_path_factory.mktemp("browser") / "kb-data"
    with serve(data, [ROBCOG_2016, ROBCOG_RVYS], 3) as url:
        yield url


@pytest.fixture
def page(driver: Any, base_url: str) -> Any:
    """The console, freshly loaded with an empty history, its library and episodes listed."""
    return open_console(driver, base_url)


def test_page_lists_library_and_episodes(page: Any) -> None:
    assert page.title.startswith("episodic-kb")
    questions = page.find_elements(By.CSS_SELECTOR, "#library li button")
    assert len(questions) >= 15
    options = [o.get_attribute("value") for o in page.find_elements(By.CSS_SELECTOR, "#episode-picker option")]
    assert sorted(options) == ["", "RvYS", "u_0", "u_1"]
    assert page.find_element(By.ID, "health").text == "3 episodes in memory"


def test_library_question_fills_editor_and_runs(page: Any) -> None:
    question = next(b for b in page.find_elements(By.CSS_SELECTOR, "#library li button")
                    if b.text.startswith("Which episodes exist?"))
    question.click()
    assert page.find_element(By.ID, "editor").get_attribute("value") == "episode(Episode), episode_tag(Episode, Tag)"
    page.find_element(By.ID, "run").click()
    wait_rows(page, 3)
    assert sorted(column(page, "Tag")) == ["RvYS", "u_0", "u_1"]
    chips = {c.text: c.get_attribute("title") for c in page.find_elements(By.CSS_SELECTOR, "#results button.iri")}
    assert chips["log:UnrealExperiment_RvYS"] == "http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_RvYS"
    assert page.find_element(By.ID, "status").text == "3 solutions"
    assert [b.text for b in page.find_elements(By.CSS_SELECTOR, "#history button")] == [
        "episode(Episode), episode_tag(Episode, Tag)"]
    assert page.execute_script("return JSON.parse(localStorage.getItem('episodic-kb.history'))") == [
        "episode(Episode), episode_tag(Episode, Tag)"]


def test_paged_query_next_and_stop(page: Any) -> None:
    limit = page.find_element(By.ID, "limit")
    limit.clear()
    limit.send_keys("30")
    type_query(page, "occurs(u_0, E, S, T)")
    page.find_element(By.ID, "run").click()
    wait_rows(page, 30)
    assert page.find_element(By.ID, "status").text == "30 solutions, more available"
    nxt = page.find_element(By.ID, "next")
    assert nxt.is_enabled()
    nxt.click()
    wait_rows(page, 60)
    nxt.click()
    wait_rows(page, 68)
    assert not nxt.is_enabled() and not page.find_element(By.ID, "stop").is_enabled()
    assert page.find_element(By.ID, "status").text == "68 solutions"
    assert len(set(column(page, "E"))) == 68

    type_query(page, "between(1, inf, X)")
    page.find_element(By.ID, "run").click()
    wait_rows(page, 30)
    assert column(page, "X")[-1] == "30"
    page.find_element(By.ID, "stop").click()
    wait_for(page, lambda d: d.find_element(By.ID, "status").text == "30 solutions, stopped")
    assert not nxt.is_enabled()


def test_syntax_error_is_shown_inline(page: Any) -> None:
    type_query(page, "occurs(E,")
    page.find_element(By.ID, "run").click()
    error = wait_for(page, lambda d: d.find_element(By.ID, "error") if d.find_element(By.ID, "error").is_displayed() else None)
    assert error.find_element(By.CSS_SELECTOR, ".error-kind").text.lower() == "syntax"
    assert error.find_element(By.CSS_SELECTOR, ".error-message").text.startswith("Syntax error")
    assert result_rows(page) == []
    type_query(page, "true")
    page.find_element(By.ID, "run").click()
    wait_rows(page, 1)
    assert not page.find_element(By.ID, "error").is_displayed()


def test_editor_highlights_prolog(page: Any) -> None:
    type_query(page, "occurs(u_0, E, 'a b', \"s\", 1.5) % note")
    spans = {(s.get_attribute("class"), s.text)
             for s in page.find_elements(By.CSS_SELECTOR, "#editor-highlight span")}
    assert {("tok-functor", "occurs"), ("tok-atom", "u_0"), ("tok-variable", "E"), ("tok-quoted", "'a b'"),
            ("tok-string", '"s"'), ("tok-number", "1.5"), ("tok-comment", "% note")} <= spans


def test_entity_followup_fills_editor_and_runs(page: Any) -> None:
    type_query(page, "episode_tag(E, u_1)")
    page.find_element(By.ID, "run").click()
    wait_rows(page, 1)
    page.find_element(By.CSS_SELECTOR, "#results button.iri").click()
    menu = page.find_element(By.ID, "followups")
    assert menu.is_displayed()
    next(b for b in menu.find_elements(By.TAG_NAME, "button") if b.text == "What type is it?").click()
    iri = "http://knowrob.org/kb/unreal_log.owl#UnrealExperiment_Shbc"
    assert page.find_element(By.ID, "editor").get_attribute("value") == f"type('{iri}', Class)"
    wait_rows(page, 5)
    assert "knowrob:UnrealExperiment" in column(page, "Class")


def test_episode_timeline_moves_time_and_scene(page: Any) -> None:
    Select(page.find_element(By.ID, "episode-picker")).select_by_value("RvYS")
    wait_for(page, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#timeline rect.event")) == 133)
    wait_for(page, lambda d: not d.find_element(By.ID, "scene-message").is_displayed())
    time_input = page.find_element(By.ID, "time")
    # the slider reaches the last sample (the right hand at 5.7426533699 s), past the rounded end 5.742653 s
    assert (time_input.get_attribute("min"), time_input.get_attribute("max")) == ("0", "5.7426533699035645")
    bars = page.find_elements(By.CSS_SELECTOR, "#timeline rect.event")
    bar = max(bars, key=lambda b: float(b.get_attribute("data-start")))
    start = float(bar.get_attribute("data-start"))
    assert start > 0
    page.execute_script("arguments[0].scrollIntoView({block: 'center'})", bar)
    bar.click()
    wait_for(page, lambda d: float(d.find_element(By.ID, "time").get_attribute("value")) == start)
    assert page.find_element(By.ID, "time-label").text == f"t = {start:.3f} s / 5.743 s"
    assert "selected" in bar.get_attribute("class")
    selection = page.find_element(By.ID, "selection").text
    assert bar.get_attribute("data-type") in selection
    # The participants present in the scene are highlighted.
    assert page.find_elements(By.CSS_SELECTOR, "#selection button.iri.in-scene")

    # Some solutions beside the scene, for the screenshot: IRIs, numbers and pose lists.
    type_query(page, "occurs('RvYS', Event, Start, End), property(Event, inContact, Object), "
                     "actor_pose('RvYS', Object, Start, Pose)")
    page.find_element(By.ID, "run").click()
    wait_rows(page, 10)
    assert column(page, "Pose")[0].startswith("[") and len(column(page, "Pose")[0].split(",")) == 7

    time.sleep(0.5)  # let the scene at the new time arrive and render
    ARTIFACTS.mkdir(exist_ok=True)
    page.find_element(By.ID, "scene").screenshot(str(ARTIFACTS / "console-scene.png"))
    page.save_screenshot(str(ARTIFACTS / "console.png"))
    colours = page.execute_script("""
        const src = document.querySelector('#scene canvas');
        const c = document.createElement('canvas'); c.width = 200; c.height = 120;
        const g = c.getContext('2d'); g.drawImage(src, 0, 0, 200, 120);
        const px = g.getImageData(0, 0, 200, 120).data, seen = new Set();
        for (let i = 0; i < px.length; i += 4) seen.add((px[i] >> 4) << 8 | (px[i + 1] >> 4) << 4 | px[i + 2] >> 4);
        return seen.size;""")
    assert colours > 30, "expected a rendered 3D scene, got a nearly uniform canvas"
    assert severe_logs(page) == []


def test_episode_without_poses_says_so(page: Any) -> None:
    Select(page.find_element(By.ID, "episode-picker")).select_by_value("u_1")
    wait_for(page, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#timeline rect.event")) == 14)
    message = wait_for(page, lambda d: d.find_element(By.ID, "scene-message") if "No poses" in d.find_element(
        By.ID, "scene-message").text else None)
    assert message.text == "No poses were logged for u_1 (no RawData), so there is no scene to show."


def test_page_talks_only_to_the_service(page: Any) -> None:
    Select(page.find_element(By.ID, "episode-picker")).select_by_value("RvYS")
    wait_for(page, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#timeline rect.event")) == 133)
    urls = page.execute_script(
        "return performance.getEntries().map(e => e.name).filter(n => /^[a-z]+:/.test(n))")
    hosts = {urlparse(u).hostname for u in urls if urlparse(u).scheme in ("http", "https", "ws", "wss")}
    assert hosts == {"127.0.0.1"}
    assert any(u.endswith("/static/vendor/three/three.module.js") for u in urls)
    assert severe_logs(page) == []
