"""What the browser tests share: ``kb serve`` over ingested logs in a subprocess, a headless
Chromium (Debian's chromium and chromedriver, ``make browser-deps``) and helpers to drive the console."""
from __future__ import annotations

import contextlib
import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
from pathlib import Path
from typing import Any, Callable, Iterator, Mapping, Sequence

import pytest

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


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@contextlib.contextmanager
def serve(data: Path, logs: Sequence[Path], entries: int, settings: Mapping[str, str] | None = None) -> Iterator[str]:
    """The URL of a ``kb serve`` over ``data`` after ``kb ingest`` of ``logs``; it is up when
    /api/health counts ``entries`` (episodes and maps). ``settings`` are extra ``KB_`` variables."""
    env = {k: v for k, v in os.environ.items() if not k.startswith("KB_")} | dict(settings or {})
    subprocess.run([str(KB), "--data-dir", str(data), "ingest", *map(str, logs)],
                   check=True, capture_output=True, env=env, cwd=REPO)
    port = _free_port()
    log_path = data.parent / "serve.log"
    with open(log_path, "wb") as log:
        proc = subprocess.Popen([str(KB), "--data-dir", str(data), "serve", "--port", str(port)],
                                stdout=log, stderr=subprocess.STDOUT, env=env, cwd=REPO)
        url = f"http://127.0.0.1:{port}"
        deadline = time.monotonic() + 60
        while True:
            try:
                with urllib.request.urlopen(f"{url}/api/health", timeout=2) as r:
                    if json.load(r)["episodes"] == entries:
                        break
            except OSError:
                pass
            if proc.poll() is not None or time.monotonic() > deadline:
                proc.kill()
                pytest.fail(f"expected kb serve to answer on {url}, got: {log_path.read_text()}")
            time.sleep(0.2)
        try:
            yield url
        finally:
            proc.terminate()
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()


@contextlib.contextmanager
def chromium(profile: Path, size: tuple[int, int] = (1600, 1000)) -> Iterator[Any]:
    """A headless Chromium with no network besides the service and a software WebGL."""
    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for arg in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-quic",
                "--no-first-run", "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader", f"--window-size={size[0]},{size[1]}",
                f"--user-data-dir={profile}"):
        options.add_argument(arg)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    d = webdriver.Chrome(options=options, service=webdriver.ChromeService(str(CHROMEDRIVER)))
    try:
        yield d
    finally:
        d.quit()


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
