"""The openEASE-like HTTP service: query protocol, episode reads and writes, console.

``create_app(settings)`` composes the FastAPI application from the routers in
:mod:`server.routers` and the handles of :mod:`server.dependencies`; ``kb serve`` runs it.
Every Prolog call goes through the engine's one Prolog thread and is awaited,
so the event loop never blocks on Prolog.
"""
from __future__ import annotations

import asyncio
import contextlib
from typing import Any, AsyncIterator, Callable

from fastapi import FastAPI
from fastapi.staticfiles import StaticFiles

from kb.settings import Settings
from kb.watch import Watcher
from server.control import start_control, stop_control
from server.dependencies import close_idle, start_service, stop_service
from server.errors import install_error_handlers
from server.routers import docs, episodes, grasps, motions, params, plots, query, scene, sparql
from server.routers.docs import STATIC

__all__ = ["create_app"]


def create_app(settings: Settings, *, engine: Any = None, announce: Callable[[str], Any] = print) -> FastAPI:
    """Build the service over the memory in ``settings.data_dir``.

    ``engine`` may be given (tests share one); otherwise one is created at start-up.
    ``announce`` receives the one-time message with a newly generated API token.
    """

    async def close_idle_queries() -> None:
        await close_idle(app.state.kb)

    async def sweep() -> None:
        while True:
            await asyncio.sleep(min(30.0, settings.query_idle_timeout / 2))
            try:
                await close_idle_queries()
            except Exception as e:  # keep sweeping; one failed close must not end the task
                announce(f"closing idle queries failed: {e}")

    @contextlib.asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        from learners.store import release_mongo, use_mongo

        use_mongo(settings)  # with KB_MONGO_URI the learned models live in the database too
        app.state.kb = start_service(settings, engine, announce)
        sweeper = asyncio.create_task(sweep())
        # Commits of other processes (other workers, other replicas on MongoDB) reach this mirror.
        watcher = app.state.watcher = Watcher(app.state.kb["memory"], app.state.kb["engine"].sync,
                                              settings.watch_interval, announce).start()
        control = await start_control(app.state.kb)  # other processes of the service ask it to stop its queries
        try:
            yield
        finally:
            watcher.stop()
            sweeper.cancel()
            release_mongo()
            await stop_control(control, app.state.kb)
            await stop_service(app.state.kb, close_engine=engine is None)

    app = FastAPI(title="episodic-kb", version="0.1.0", lifespan=lifespan, docs_url=None, redoc_url=None,
                  description="An openEASE-like service over an episodic memory of VR demonstrations and robot runs.")
    install_error_handlers(app)
    app.state.close_idle = close_idle_queries
    for router in (query.router, episodes.router, params.router, grasps.router, motions.router, sparql.router,
                   plots.router, scene.router, docs.router):
        app.include_router(router)
    app.mount("/static", StaticFiles(directory=STATIC, check_dir=False), name="static")
    return app
