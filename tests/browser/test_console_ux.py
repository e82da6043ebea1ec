"""Browser tests of what a new user of the console runs into: stopping a query, reading terms,
maps beside episodes, the library's surfaces, the timeline, plots, /docs offline, the layout from
1024 to 2560 px wide.

One service over u_0, u_1, RvYS, the 2021 (ameva) episode with its semantic map and one simulated
LikeReal table setting (``kb demo-data generate LikeReal --limit 1``, seed 0, written afresh), and
one Chromium for the module. The service computes one page per client at a time
(``KB_MAX_RUNNING_QUERIES_PER_CLIENT=1``), so a query that Stop did not interrupt would hold
back the next one.
"""
from __future__ import annotations

import subprocess
from pathlib import Path
from typing import Any, Iterator
from urllib.parse import urlparse

import pytest

from tests.browser._browser import (KB, REPO, By, column, driver, open_console, result_rows, serve,  # noqa: F401
                                    severe_logs, type_query, wait_for, wait_rows)
from tests.conftest import DATA, ROBCOG_2016, ROBCOG_RVYS

from selenium.webdriver.common.keys import Keys  # noqa: E402  (after _browser skips without selenium)
from selenium.webdriver.support.ui import Select  # noqa: E402

pytestmark = [pytest.mark.browser, pytest.mark.prolog]

SCREENS = Path("/work/notes/screens")
LIKE_REAL = "LikeReal_vr_like_real_000"
LOG = "http://knowrob.org/kb/unreal_log.owl#"


@pytest.fixture(scope="module")
def base_url(tmp_path_factory: pytest.TempPathFactory) -> Iterator[str]:
    root = tmp_path_factory.mktemp("ux")
    subprocess.run([str(KB), "demo-data", "generate", "LikeReal", "--limit", "1", "--jobs", "1", "--out",
                    str(root / "logs")], check=True, capture_output=True, cwd=REPO)
    logs = [ROBCOG_2016, ROBCOG_RVYS, DATA / "robcog-ameva", root / "logs" / "LikeReal"]
    with serve(root / "kb-data", logs, 6, {"KB_MAX_RUNNING_QUERIES_PER_CLIENT": "1",
                                                 "KB_QUERY_MAX_ANSWER_BYTES": "100000"}) as url:
        yield url


@pytest.fixture
def page(driver: Any, base_url: str) -> Any:
    driver.set_window_size(1600, 1000)
    return open_console(driver, base_url)


def run(page: Any, text: str, rows: int) -> None:
    type_query(page, text)
    page.find_element(By.ID, "run").click()
    wait_rows(page, rows)


def status(page: Any) -> str:
    return str(page.find_element(By.ID, "status").text)


def local_column(page: Any, name: str) -> list[str]:
    """A column of IRI chips as their full IRIs' local names."""
    heads = [th.text for th in page.find_elements(By.CSS_SELECTOR, "#results thead th")]
    i = heads.index(name)
    return [row.find_elements(By.TAG_NAME, "td")[i].find_element(By.CSS_SELECTOR, "button.iri")
            .get_attribute("title").removeprefix(LOG) for row in result_rows(page)]


# Run `X = 1` (after a click on Stop when arguments[0]); milliseconds until the UI is usable and
# until the answer is shown (the status turns "1 solution" after it has changed).
STOP_THEN_RUN = """
const [stop, done] = arguments;
const $ = (s) => document.querySelector(s);
const t0 = performance.now();
if (stop) $('#stop').click();
const usable = $('#run').disabled ? null : performance.now() - t0;
let changed = false;
new MutationObserver((_, observer) => {
  if (changed && $('#status').textContent === '1 solution') {
    observer.disconnect();
    done({usable, answered: performance.now() - t0});
  }
  changed = true;
}).observe($('#status'), {childList: true, characterData: true, subtree: true});
$('#editor').value = 'X = 1';
$('#run').click();"""


def test_stop_interrupts_an_endless_query(page: Any) -> None:
    page.set_script_timeout(10)
    baseline = min(page.execute_async_script(STOP_THEN_RUN, False)["answered"] for _ in range(3))  # `X = 1` alone
    type_query(page, "repeat, fail")
    page.find_element(By.ID, "run").click()
    wait_for(page, lambda d: status(d) == "running…")
    stop, run_button = page.find_element(By.ID, "stop"), page.find_element(By.ID, "run")
    assert stop.is_enabled() and not run_button.is_enabled()
    page.execute_script("return new Promise((r) => setTimeout(r, 300))")  # let it run for a while
    times = page.execute_async_script(STOP_THEN_RUN, True)
    assert times["usable"] is not None and times["usable"] < 100
    # One page per client at a time: the answer comes once the service has stopped `repeat, fail`.
    assert times["answered"] < 100 + baseline, times
    assert column(page, "X") == ["1"]
    assert page.find_element(By.ID, "error").is_displayed() is False

    # Stopping a running next page: the first page comes at once (the service looks one solution
    # ahead to say whether there are more), the second never ends.
    limit = page.find_element(By.ID, "limit")
    limit.clear()
    limit.send_keys("1")
    run(page, "(X = 1 ; X = 2 ; repeat, fail)", 1)
    assert status(page) == "1 solution, more available"
    page.find_element(By.ID, "next").click()
    wait_for(page, lambda d: status(d) == "1 solution, running…")
    page.execute_script("return new Promise((r) => setTimeout(r, 200))")
    times = page.execute_async_script(STOP_THEN_RUN, True)
    assert times["answered"] < 100 + baseline, times


def test_terms_are_written_as_prolog_writes_them(page: Any) -> None:
    run(page, "A = episode/1, B = 0-[a, b], C = 3.417124000000001, D = f((a, b)), E = 1 - -1, F = -(1), "
              "G = (a :- b ; c), H = [1.5, 2.25, x=y], I = {p, q}, J = 2 * (3 + 4)", 1)
    shown = {name: column(page, name)[0] for name in "ABCDEFGHIJ"}
    assert shown == {"A": "episode/1", "B": "0-[a, b]", "C": "3.417", "D": "f((a, b))", "E": "1- -1", "F": "- 1",
                     "G": "a :- b ; c", "H": "[1.5, 2.25, x=y]", "I": "{p, q}", "J": "2*(3+4)"}
    number = page.find_element(By.CSS_SELECTOR, "#results td .term-number[data-full]")
    assert number.get_attribute("title") == "3.417124000000001"
    copied = page.execute_script("""
        const row = document.querySelector('#results tbody tr');
        const range = document.createRange(); range.selectNodeContents(row);
        const sel = getSelection(); sel.removeAllRanges(); sel.addRange(range);
        const data = new DataTransfer();
        row.dispatchEvent(new ClipboardEvent('copy', {clipboardData: data, bubbles: true, cancelable: true}));
        return data.getData('text/plain');""")
    assert "3.417124000000001" in copied.split("\t")


def test_cut_answers_and_capped_limits_are_said(page: Any) -> None:
    run(page, "length(L, 200000), maplist(=(x), L)", 1)
    notice = page.find_element(By.ID, "notice")
    assert notice.is_displayed() and notice.text.startswith("1 value was longer than the service sends")
    top = page.execute_script("return arguments[0].getBoundingClientRect().bottom <= innerHeight", notice)
    assert top, "expected the cut notice in view without scrolling"
    assert page.find_elements(By.CSS_SELECTOR, "#results .term-cut")

    limit = page.find_element(By.ID, "limit")
    limit.clear()
    limit.send_keys("5000")
    note = page.find_element(By.ID, "limit-note")
    assert note.is_displayed() and note.text == "5000 is more than the 1000 a page the service sends: pages of 1000"
    run(page, "between(1, 1500, X)", 1000)
    assert status(page) == "1000 solutions, more available"
    limit.clear()
    limit.send_keys("20")
    assert not note.is_displayed()


def test_history_keeps_the_draft(page: Any) -> None:
    run(page, "X = 1", 1)
    run(page, "X = 2", 1)
    editor = page.find_element(By.ID, "editor")
    type_query(page, "my draft")
    editor.send_keys(Keys.CONTROL, Keys.ARROW_UP)
    assert editor.get_attribute("value") == "X = 2"
    editor.send_keys(Keys.CONTROL, Keys.ARROW_UP)
    assert editor.get_attribute("value") == "X = 1"
    editor.send_keys(Keys.CONTROL, Keys.ARROW_DOWN)
    editor.send_keys(Keys.CONTROL, Keys.ARROW_DOWN)
    assert editor.get_attribute("value") == "my draft"
    editor.send_keys(Keys.CONTROL, Keys.ARROW_DOWN)
    assert editor.get_attribute("value") == "my draft"


def test_maps_are_listed_apart_from_episodes(page: Any) -> None:
    groups = {g.get_attribute("label"): [o.get_attribute("value") for o in g.find_elements(By.TAG_NAME, "option")]
              for g in page.find_elements(By.CSS_SELECTOR, "#episode-picker optgroup")}
    assert groups == {"Episodes": ["1d08d2a80-b711-11eb-aa6a-eba4eb72d71d", LIKE_REAL, "RvYS", "u_0", "u_1"],
                      "Semantic maps": ["utJDwYBP8CA"]}
    assert page.find_element(By.ID, "health").text == "5 episodes and 1 map in memory"
    next(b for b in page.find_elements(By.CSS_SELECTOR, "#library li button")
         if b.text.startswith("Which episodes exist?")).click()
    page.find_element(By.ID, "run").click()
    wait_rows(page, 5)
    Select(page.find_element(By.ID, "episode-picker")).select_by_value("utJDwYBP8CA")
    wait_for(page, lambda d: d.find_element(By.ID, "timeline").text == "A semantic map has no events.")


def run_question(page: Any, question: str, rows: int) -> None:
    button = next(b for b in page.find_elements(By.CSS_SELECTOR, "#library li button") if b.text.startswith(question))
    button.click()
    page.find_element(By.ID, "run").click()
    wait_rows(page, rows)


def test_library_surfaces_are_furniture(page: Any) -> None:
    # From the logs (tests/data/robcog-2016 and the LikeReal EventData): one second after each
    # grasp ended, the object touched this furniture; the LikeReal spoon also still touched the
    # right hand (TouchingSituation_02878CkF until the end), which the library used to name.
    run_question(page, "Which furniture was each grasped object put on?", 10)
    assert sorted(zip(local_column(page, "Object"), local_column(page, "Surface"))) == sorted([
        ("MondaminBottle_32sydn", "Sink_10pWA5"), ("Spoon_417eUt", "Island_4e7Es"), ("Bowl_2eQnf", "Sink_10pWA5"),
        ("Bowl_10xN6", "Island_4e7Es"), ("Bowl_1Zffr", "Island_4zzNk"), ("Cup_3blJ", "Sink_10GIoL"),
        ("Bowl_2YtSt", "Sink_10GIoL"), ("Spoon_Q1Bfh71v", "DiningTable_b8pzZ62g"),
        ("Cup_2Qt1TG4T", "DiningTable_b8pzZ62g"), ("Bowl_xgOFv7Pa", "DiningTable_b8pzZ62g")])
    # When the grasps of bowls started: u_1's bowl stood in the sink; the LikeReal bowl on the
    # SinkArea (0-2.335 s) and in the left hand (1.634-5.982 s) at 2.099 s.
    run_question(page, "On which furniture did each bowl stand before it was grasped?", 2)
    assert sorted(zip(local_column(page, "Object"), local_column(page, "Surface"))) == [
        ("Bowl_1Zffr", "Sink_10GIoL"), ("Bowl_xgOFv7Pa", "SinkArea_BZtgcMx1")]
    verbatim = next(b for b in page.find_elements(By.CSS_SELECTOR, "#library li button")
                    if b.text.startswith("The object-likely-location query of the literature, verbatim"))
    assert verbatim.get_attribute("data-needs").startswith("as published: its Surface is whatever touched the bowl")
    run_question(page, "The object-likely-location query of the literature, verbatim", 3)
    assert sorted(local_column(page, "Surface")) == ["LeftHand_RV8gVDMN", "SinkArea_BZtgcMx1", "Sink_10GIoL"]


def test_timeline_rows_group_zoom_and_tooltips(page: Any) -> None:
    Select(page.find_element(By.ID, "episode-picker")).select_by_value("RvYS")
    wait_for(page, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#timeline rect.event")) == 133)
    labels = [b.text for b in page.find_elements(By.CSS_SELECTOR, "#timeline .tl-label")]
    assert [label.strip() for label in labels] == ["▸ FurnitureStateClosed · 17", "▸ TouchingSituation · 116"]
    heights = {float(r.get_attribute("height")) for r in page.find_elements(By.CSS_SELECTOR, "#timeline rect.event")}
    assert min(heights) >= 12
    # Labels sit beside the bars, never over them.
    label, bars = page.find_elements(By.CSS_SELECTOR, "#timeline .tl-label")[1], page.find_elements(
        By.CSS_SELECTOR, "#timeline .tl-bars")[1]
    assert label.rect["x"] + label.rect["width"] <= bars.rect["x"]
    label.click()
    wait_for(page, lambda d: d.find_element(By.CSS_SELECTOR, ".tl-row[data-type=TouchingSituation]")
             .get_attribute("class") == "tl-row open")
    body = page.find_element(By.CSS_SELECTOR, "#timeline .tl-body")
    axis_y = page.find_element(By.CSS_SELECTOR, "#timeline .tl-axis").rect["y"]
    page.execute_script("arguments[0].scrollTop = 400", body)
    assert page.execute_script("return arguments[0].scrollTop", body) > 0
    assert page.find_element(By.CSS_SELECTOR, "#timeline .tl-axis").rect["y"] == axis_y
    assert page.find_element(By.CSS_SELECTOR, "#timeline .tl-range").text == "0 s – 5.743 s"
    page.find_element(By.CSS_SELECTOR, "#timeline button[data-zoom=in]").click()
    assert page.find_element(By.CSS_SELECTOR, "#timeline .tl-range").text == "1.436 s – 4.307 s"
    page.find_element(By.CSS_SELECTOR, "#timeline button[data-zoom=reset]").click()
    # The wheel over the axis zooms around the pointer: at the middle (2.871 s), by 0.8.
    page.execute_script("""const axis = document.querySelector('#timeline .tl-axis'), r = axis.getBoundingClientRect();
        axis.dispatchEvent(new WheelEvent('wheel', {deltaY: -100, clientX: r.left + r.width / 2, clientY: r.top + 5,
                                                    bubbles: true, cancelable: true}));""")
    shown = page.find_element(By.CSS_SELECTOR, "#timeline .tl-range").text
    a, b = (float(x.removesuffix(" s")) for x in shown.split(" – "))
    assert b - a == pytest.approx(0.8 * 5.742653, abs=0.002) and (a, b) == pytest.approx((0.574, 5.168), abs=0.01)
    page.find_element(By.CSS_SELECTOR, "#timeline button[data-zoom=reset]").click()
    bar = page.find_elements(By.CSS_SELECTOR, "#timeline .tl-row[data-type=FurnitureStateClosed] rect.event")[0]
    page.execute_script("arguments[0].dispatchEvent(new MouseEvent('mouseenter', {clientX: 600, clientY: 400}))", bar)
    tip = page.find_element(By.CSS_SELECTOR, ".tl-tooltip")
    assert tip.is_displayed() and "FurnitureStateClosed · 0 s → 5.743 s" in tip.text
    assert severe_logs(page) == []


def test_plots_of_an_episode_and_the_results(page: Any) -> None:
    Select(page.find_element(By.ID, "episode-picker")).select_by_value(LIKE_REAL)
    page.find_element(By.ID, "open-plots").click()
    loaded = "return [...document.querySelectorAll(arguments[0])].map(i => i.complete && i.naturalWidth > 0)"
    wait_for(page, lambda d: d.execute_script(loaded, "#plots-episode img") == [True, True])
    alts = [i.get_attribute("alt") for i in page.find_elements(By.CSS_SELECTOR, "#plots-episode img")]
    assert alts == [f"{LIKE_REAL}: Events by type over time", f"{LIKE_REAL}: Hand speed"]
    page.find_element(By.CSS_SELECTOR, "#plots .tab[data-tab=results]").click()
    captions = [c.text for c in page.find_elements(By.CSS_SELECTOR, "#plots-results figcaption")]
    expected = sorted(p.relative_to(REPO / "results").as_posix() for p in (REPO / "results").rglob("*.png"))
    assert captions == [f"results/{p}" for p in expected] and len(expected) >= 10
    wait_for(page, lambda d: all(d.execute_script(loaded, "#plots-results img")))
    statuses = page.execute_script("""return Promise.all(['/api/plots/results/..%2Fpyproject.toml',
        '/api/plots/results/../pyproject.toml', '/api/plots/results/README.md']
        .map(u => fetch(u).then(r => r.status)))""")
    assert statuses == [404, 404, 404]
    page.find_element(By.ID, "close-plots").click()


def test_docs_load_without_external_requests(driver: Any, base_url: str) -> None:
    driver.get(base_url + "/docs")
    wait_for(driver, lambda d: len(d.find_elements(By.CSS_SELECTOR, ".swagger-ui .opblock")) > 10)
    assert "/api/query" in driver.find_element(By.CSS_SELECTOR, ".swagger-ui").text
    urls = driver.execute_script("return performance.getEntries().map(e => e.name).filter(n => /^[a-z]+:/.test(n))")
    assert {urlparse(u).hostname for u in urls if urlparse(u).scheme in ("http", "https")} == {"127.0.0.1"}
    assert any(u.endswith("/static/vendor/swagger-ui/swagger-ui-bundle.js") for u in urls)


KEY_CONTROLS = ["#run", "#stop", "#limit", "#episode-picker", "#scene-fit", "#time-label", "#open-plots",
                "#timeline button[data-zoom=in]", "#library li button"]


def visible(page: Any, selector: str) -> bool:
    """Whether the element is inside the window's width and not covered or clipped at its centre."""
    return bool(page.execute_script("""
        const el = document.querySelector(arguments[0]);
        el.scrollIntoView({block: 'center', inline: 'nearest'});
        const r = el.getBoundingClientRect();
        if (r.width === 0 || r.left < 0 || r.right > document.documentElement.clientWidth) return false;
        const hit = document.elementFromPoint(r.left + r.width / 2, r.top + r.height / 2);
        return hit !== null && (hit === el || el.contains(hit) || hit.contains(el) && hit.tagName === 'LABEL');""",
                                    selector))


def test_layout_fits_windows_from_1024_to_2560_px(page: Any) -> None:
    Select(page.find_element(By.ID, "episode-picker")).select_by_value("RvYS")
    wait_for(page, lambda d: len(d.find_elements(By.CSS_SELECTOR, "#timeline rect.event")) == 133)
    run(page, f"occurs('{LIKE_REAL}', Event, Start, End), type(Event, 'GraspingSomething'), "
              "property(Event, objectActedOn, Object), property(Event, performedBy, Hand), Duration is End - Start", 3)
    for width, height in [(1024, 768), (1280, 800), (1600, 1000), (2560, 1440)]:
        page.set_window_size(width, height)
        wait_for(page, lambda d: d.execute_script("return innerWidth") == width)
        assert page.execute_script("return document.documentElement.scrollWidth <= innerWidth"), width
        assert [s for s in KEY_CONTROLS if not visible(page, s)] == [], width
        # Every column of the seven-column table is in view: none is hidden beyond the table's right edge.
        wrap = page.find_element(By.CSS_SELECTOR, ".table-wrap")
        assert page.execute_script("return arguments[0].scrollWidth <= arguments[0].clientWidth", wrap), width
        if width != 1280:
            screenshot(page, width, height)


def screenshot(page: Any, width: int, height: int) -> None:
    """The whole page at this width (the window as tall as the page) with the touches expanded."""
    label = ".tl-row[data-type=TouchingSituation] .tl-label"
    page.find_element(By.CSS_SELECTOR, label).click()
    full = page.execute_script("return document.documentElement.scrollHeight + outerHeight - innerHeight")
    page.set_window_size(width, max(height, full))
    page.execute_script("scrollTo(0, 0); return new Promise((r) => setTimeout(r, 500))")  # the scene renders anew
    SCREENS.mkdir(parents=True, exist_ok=True)
    page.save_screenshot(str(SCREENS / f"console-{width}.png"))
    page.find_element(By.CSS_SELECTOR, label).click()
