"""Headless Chromium and a ``kb serve`` subprocess for the scene's browser tests and screenshots."""
from __future__ import annotations

import json
import os
import socket
import subprocess
import sys
import time
import urllib.request
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Iterator, Mapping

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
REPO = Path(__file__).resolve().parents[2]
KB = Path(sys.executable).with_name("kb")


def available() -> bool:
    """Whether Debian's chromium and chromium-driver are installed (`make browser-deps`)."""
    return CHROMIUM.exists() and CHROMEDRIVER.exists()


@contextmanager
def serving(data: Path, episodes: int, settings: Mapping[str, str] | None = None) -> Iterator[str]:
    """``kb serve`` over ``data`` on a free port, once /api/health counts ``episodes`` (episodes and
    maps); ``settings`` are extra ``KB_`` variables."""
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        port = int(s.getsockname()[1])
    env = {k: v for k, v in os.environ.items() if not k.startswith("KB_")} | dict(settings or {})
    log_path = data.parent / "serve.log"
    with open(log_path, "wb") as log:
        proc = subprocess.Popen([str(KB), "--data-dir", str(data), "serve", "--port", str(port)],
                                stdout=log, stderr=subprocess.STDOUT, env=env, cwd=REPO)
        url = f"http://127.0.0.1:{port}"
        try:
            deadline = time.monotonic() + 60
            while True:
                try:
                    with urllib.request.urlopen(f"{url}/api/health", timeout=2) as r:
                        if json.load(r)["episodes"] == episodes:
                            break
                except OSError:
                    pass
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError(f"expected kb serve to answer on {url}, got: {log_path.read_text()}")
                time.sleep(0.2)
            yield url
        finally:
            proc.terminate()
            try:
                proc.wait(10)
            except subprocess.TimeoutExpired:
                proc.kill()


@contextmanager
def chromium(profile: Path, width: int = 1600, height: int = 1000, hide_scrollbars: bool = True) -> Iterator[Any]:
    """A headless Chromium (software WebGL, no network besides the service) at this window size;
    with ``hide_scrollbars`` False, scrollbars take their width as on a desktop."""
    from selenium import webdriver

    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for arg in ("--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking", "--disable-quic",
                "--no-first-run", "--disable-component-update", "--disable-sync", "--disable-dev-shm-usage",
                "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
                f"--window-size={width},{height}", f"--user-data-dir={profile}"):
        options.add_argument(arg)
    if hide_scrollbars:
        options.add_argument("--hide-scrollbars")
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(options=options, service=webdriver.ChromeService(str(CHROMEDRIVER)))
    try:
        yield driver
    finally:
        driver.quit()
