"""Uploads stage inside the data dir; a kill -9 of ``kb serve`` mid-upload leaves nothing half-stored
and no staging behind once it restarts."""
from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import threading
import time
from pathlib import Path
from typing import Any, Iterator

import httpx
import pytest
from fastapi.testclient import TestClient

from kb.memory import Memory
from kb.settings import Settings
from tests.conftest import ROBCOG_2016

ROOT = Path(__file__).resolve().parents[2]
TOKEN = "upload-kill-token"
AUTH = {"Authorization": f"Bearer {TOKEN}"}


def test_a_leftover_staging_dir_is_gone_after_open(settings: Settings) -> None:
    m = Memory(settings)
    with m.staging() as live:
        (live / "part.owl").write_bytes(b"x" * 1000)
        Memory(settings)  # another process opening while an upload stages: the live one stays
        assert (live / "part.owl").exists()
        left = m.root / "staging" / "killed-upload"
        left.mkdir()
        (left / "big.owl").write_bytes(b"x" * 1000)
    assert left.exists() and not live.exists()
    Memory(settings)
    assert sorted(p.name for p in (m.root / "staging").iterdir()) == [".lock"]


def test_an_upload_stages_inside_the_data_dir(settings: Settings, monkeypatch: pytest.MonkeyPatch) -> None:
    import kb.readers
    from server.app import create_app

    seen: list[Path] = []
    real = kb.readers.read_episode

    def spy(src: Any, **kw: Any) -> Any:
        seen.append(Path(src.event_file))
        return real(src, **kw)

    monkeypatch.setattr(kb.readers, "read_episode", spy)
    app = create_app(settings.model_copy(update={"api_token": TOKEN}))
    with TestClient(app) as c:
        owl = ROBCOG_2016 / "u_1_EventData.owl"
        r = c.post("/api/episodes", headers=AUTH, files=[("files", (owl.name, owl.read_bytes()))])
        assert r.status_code == 201, r.text
    (path,) = seen
    assert path.parent.parent == Path(settings.data_dir) / "staging"
    assert not path.parent.exists()


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def _serve(data_dir: Path, port: int, tmp: Path) -> subprocess.Popen[bytes]:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "KB_API_TOKEN": TOKEN, "TMPDIR": str(tmp)}
    proc = subprocess.Popen([sys.executable, "-m", "server.cli", "--data-dir", str(data_dir), "serve",
                             "--port", str(port)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    deadline = time.monotonic() + 120
    while True:
        try:
            if httpx.get(f"http://127.0.0.1:{port}/api/episodes", timeout=2).status_code == 200:
                return proc
        except httpx.HTTPError:
            pass
        assert proc.poll() is None, "kb serve exited while starting"
        assert time.monotonic() < deadline, "kb serve did not answer within 120 s"
        time.sleep(0.2)


def _multipart(files: int, size: int, sent: threading.Event) -> Iterator[bytes]:
    """A multipart body of ``files`` files of ``size`` bytes, sent in 1 MB chunks; ``sent`` is set halfway."""
    boundary = b"kb-upload-kill"
    chunk = b"<!-- padding -->\n" * (1 << 16)
    for k in range(files):
        yield (b"--" + boundary + b"\r\nContent-Disposition: form-data; name=\"files\"; "
               b"filename=\"part" + str(k).encode() + b".bin\"\r\nContent-Type: application/octet-stream\r\n\r\n")
        for i in range(0, size, len(chunk)):
            yield chunk[: size - i]
        yield b"\r\n"
        if k == files // 2:
            sent.set()
    yield b"--" + boundary + b"--\r\n"


def _upload(port: int, files: int, size: int, sent: threading.Event) -> None:
    headers = {**AUTH, "Content-Type": "multipart/form-data; boundary=kb-upload-kill"}
    try:
        httpx.post(f"http://127.0.0.1:{port}/api/episodes", headers=headers,
                   content=_multipart(files, size, sent), timeout=120)
    except httpx.HTTPError:
        pass  # the server is killed under it


def _staged(data_dir: Path) -> bool:
    return any(d.is_dir() and any(d.iterdir()) for d in (data_dir / "staging").iterdir())


def _kill_mid_upload(data_dir: Path, tmp: Path, until_staged: bool) -> None:
    """Start ``kb serve``, start a large upload, kill -9 the server while the body arrives or while
    the handler copies it into ``staging/``."""
    port = _free_port()
    proc = _serve(data_dir, port, tmp)
    sent = threading.Event()
    thread = threading.Thread(target=_upload, args=(port, 160, 1 << 20, sent), daemon=True)
    thread.start()
    try:
        deadline = time.monotonic() + 60
        while not (_staged(data_dir) if until_staged else sent.is_set()):
            assert time.monotonic() < deadline, "the upload did not get under way"
            time.sleep(0.002)
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
    thread.join(timeout=30)


@pytest.mark.prolog
def test_kill_of_the_service_mid_upload(tmp_path: Path) -> None:
    data_dir, tmp = tmp_path / "kb-data", tmp_path / "system-tmp"
    tmp.mkdir()
    for until_staged in (False, True):
        _kill_mid_upload(data_dir, tmp, until_staged)
    assert _staged(data_dir)  # the second kill left its staging behind
    port = _free_port()
    proc = _serve(data_dir, port, tmp)  # the restart collects it
    try:
        base = f"http://127.0.0.1:{port}/api/episodes"
        assert httpx.get(base, timeout=10).json() == []
        assert sorted(p.name for p in (data_dir / "staging").iterdir()) == [".lock"]
        assert sorted(p.name for p in (data_dir / "episodes").iterdir()) == []
        assert list(tmp.iterdir()) == []  # nothing in the system temp dir either
        owl = ROBCOG_2016 / "u_1_EventData.owl"
        r = httpx.post(base, headers=AUTH, files=[("files", (owl.name, owl.read_bytes()))], timeout=120)
        assert r.status_code == 201, r.text
        assert [e["id"] for e in httpx.get(base, timeout=10).json()] == ["u_1"]
    finally:
        proc.send_signal(signal.SIGKILL)
        proc.wait()
