"""Asking the process of the service that holds a query to stop it (``kb serve --workers N``).

Each process listens on a UNIX socket of its own, ``<data dir>/run/w<pid>.sock``. A process
asked to stop a query it does not hold (``DELETE /api/query/{id}`` or ``?ticket=``) finds the
holder in the id (server/shared.py: ``owner_pid``) and sends it one line of JSON,
``{"op": "cancel" | "close", "qid": ID, "client": C}``; the holder stops the query as its own
``DELETE`` would (the page being computed is interrupted, its request answered 409) and answers
``{"found": true | false}`` once the query's thread has ended.
"""
from __future__ import annotations

import asyncio
import json
import os
from pathlib import Path
from typing import Any, Optional

__all__ = ["ask_holder", "socket_path", "start_control", "stop_control"]


def socket_path(data_dir: Path, pid: int) -> Path:
    """The control socket of process ``pid`` of the service over ``data_dir``."""
    return Path(data_dir) / "run" / f"w{int(pid)}.sock"


async def _handle(state: Any, reader: asyncio.StreamReader, writer: asyncio.StreamWriter) -> None:
    try:
        msg = json.loads(await reader.readline())
        qid, client, op = int(msg["qid"]), str(msg["client"]), str(msg["op"])
        reg, eng = state["queries"], state["engine"]
        entry = reg.open.get(qid)
        found = entry is not None and entry.client == client
        if found:
            reg.open.pop(qid, None)
            await (eng.acancel(qid) if op == "cancel" else eng.aclose_query(qid))
        writer.write(json.dumps({"found": found}).encode() + b"\n")
        await writer.drain()
    except (ValueError, KeyError, TypeError, ConnectionError):
        pass
    finally:
        writer.close()


async def start_control(state: Any) -> Optional[asyncio.AbstractServer]:
    """Listen on this process's control socket; None where UNIX sockets are not available."""
    path = socket_path(Path(state["settings"].data_dir), os.getpid())
    path.parent.mkdir(parents=True, exist_ok=True)
    path.unlink(missing_ok=True)
    if len(str(path)) > 100:  # sun_path holds ~108 bytes: such a service cannot be asked across processes
        return None
    return await asyncio.start_unix_server(lambda r, w: _handle(state, r, w), path=str(path))


async def stop_control(server: Optional[asyncio.AbstractServer], state: Any) -> None:
    """Stop listening and remove the socket."""
    if server is None:
        return
    server.close()
    socket_path(Path(state["settings"].data_dir), os.getpid()).unlink(missing_ok=True)


async def ask_holder(data_dir: Path, pid: int, op: str, qid: int, client: str, timeout: float = 3.0) -> bool:
    """Ask process ``pid`` to ``op`` (``cancel`` or ``close``) query ``qid`` of ``client``; whether it held it."""
    path = socket_path(data_dir, pid)
    if pid == os.getpid() or not path.exists():
        return False
    try:
        reader, writer = await asyncio.wait_for(asyncio.open_unix_connection(str(path)), timeout)
        try:
            writer.write(json.dumps({"op": op, "qid": int(qid), "client": client}).encode() + b"\n")
            await writer.drain()
            answer = json.loads(await asyncio.wait_for(reader.readline(), timeout))
        finally:
            writer.close()
        return bool(answer.get("found"))
    except (OSError, ValueError, asyncio.TimeoutError):
        return False
