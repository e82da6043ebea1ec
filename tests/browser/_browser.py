"""What the browser tests share: ``kb serve`` over ingested logs in a subprocess, a headless
Chromium (Debian's chromium and chromedriver, ``make browser-deps``) and helpers to drive the console."""
from __future__ import annotations

import contextlib
import os
import subprocess
import sys
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence

import pytest

from tests.browser import _chromium

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
REPO = Path(__file__).resolve().parents[2]
ARTIFACTS = REPO / "artifacts"
KB = Path(sys.executable).with_name("kb")
WAIT = 20.0  # seconds for the page to react (the first Prolog query warms the engine)

if not (CHROMIUM.exists() and CHROMEDRIVER.exists()):
    pytest.skip("needs Debian's chromium and chromium-driver: run `make browser-deps`", allow_module_level=True)
webdriver = pytest.importorskip("selenium.webdriver", reason="needs selenium: pip install -e '.[dev]'")
from selenium.webdriver.common.by import By  # noqa: E402
from selenium.webdriver.remote.webelement import WebElement  # noqa: E402
from selenium.webdriver.support.ui import WebDriverWait  # noqa: E402

__all__ = ["ARTIFACTS", "By", "KB", "REPO", "WebElement", "chromium", "column", "driver", "open_console", "result_rows",
           "serve", "severe_logs", "type_query", "wait_for", "wait_rows"]


@contextlib.contextmanager
def serve(data: Path, logs: Sequence[Path], entries: int, settings: Mapping[str, str] | None = None) -> Iterator[str]:
    """The URL of a ``kb serve`` over ``data`` after ``kb ingest`` of ``logs``; it is up when
    /api/health counts ``entries`` (episodes and maps). ``settings`` are extra ``KB_`` variables."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("KB_")} | dict(settings or {})
    subprocess.run([str(KB), "--data-dir", str(data), "ingest", *map(str, logs)],
                   check=True, capture_output=True, env=env, cwd=REPO)
    started = False
    try:
        with _chromium.serving(data, entries, settings) as url:
            started = True
            yield url
    except RuntimeError as e:
        if started:
            raise
        pytest.fail(str(e))


@contextlib.contextmanager
def chromium(profile: Path, size: tuple[int, int] = (1600, 1000)) -> Iterator[Any]:
    """A headless Chromium with no network besides the service and a software WebGL (scrollbars shown)."""
    with _chromium.chromium(profile, size[0], size[1], hide_scrollbars=False) as d:
        yield d


@pytest.fixture(scope="module")
def driver(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Any]:
    """One headless Chromium for a test module (import this fixture into the module)."""
    with chromium(tmp_path_factory.mktemp("chromium")) as d:
        yield d


def open_console(driver: Any, base_url: str) -> Any:
    """The console, freshly loaded with an empty history, its library and episodes listed."""
    driver.get(base_url + "/")
    driver.execute_script("localStorage.clear()")
    driver.get(base_url + "/")
    wait_for(driver, lambda d: d.execute_script("return document.body.classList.contains('ready')"))
    driver.get_log("browser")  # start each test with an empty console log
    return driver


def wait_for(driver: Any, condition: Callable[[Any], Any], timeout: float = WAIT) -> Any:
    return WebDriverWait(driver, timeout).until(condition)


def type_query(driver: Any, text: str) -> None:
    editor = driver.find_element(By.ID, "editor")
    editor.clear()
    editor.send_keys(text)


def result_rows(driver: Any) -> list[WebElement]:
    return driver.find_elements(By.CSS_SELECTOR, "#results tbody tr")


def column(driver: Any, name: str) -> list[str]:
    heads = [th.text for th in driver.find_elements(By.CSS_SELECTOR, "#results thead th")]
    i = heads.index(name)
    return [row.find_elements(By.TAG_NAME, "td")[i].text for row in result_rows(driver)]


def wait_rows(driver: Any, n: int) -> None:
    wait_for(driver, lambda d: len(result_rows(d)) == n and not d.find_element(By.ID, "run").get_attribute("disabled"))


def severe_logs(driver: Any) -> list[str]:
    return [e["message"] for e in driver.get_log("browser") if e["level"] == "SEVERE"]
