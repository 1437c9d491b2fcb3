"""The trainer's web server: FastAPI over uvicorn, one WebSocket for the live stream.

- ``GET /`` serves the page, ``/static/*`` its script and style (shipped inside the package: no
  build step, no CDN).
- ``/ws`` is the WebSocket. The server sends ``hello`` (worlds, library, the current session),
  then ``frame`` messages while the world runs (at most :data:`FRAME_HZ` a second) and
  ``session`` messages whenever the session's structure or examples change. Client messages are
  validated (:mod:`hitab.app.protocol`); an invalid one gets an ``error`` reply and changes
  nothing.
- Binding: ``127.0.0.1`` by default. Any other host requires an access token (``--token``),
  checked on every request and on the WebSocket (``?token=``); :func:`check_bind` refuses to start
  without one.

One :class:`~hitab.app.trainer.Trainer` holds the session; every connected page sees the same
session, and a background task steps the world.
"""

from __future__ import annotations

import asyncio
import hmac
import ipaddress
import json
import sys
import time
from contextlib import asynccontextmanager, suppress
from importlib import resources
from pathlib import Path
from typing import Any

from fastapi import FastAPI, Request, WebSocket, WebSocketDisconnect
from fastapi.responses import HTMLResponse, JSONResponse, Response

from hitab.app.protocol import MAX_MESSAGE_BYTES, ProtocolError, parse_message
from hitab.app.trainer import Trainer
from hitab.errors import HitabError

FRAME_HZ = 60.0
"""Most frames per second sent to a page."""

LOCAL_HOSTS = {"localhost"}


def is_local(host: str) -> bool:
    """Whether ``host`` only accepts connections from this machine."""
    if host in LOCAL_HOSTS:
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


def check_bind(host: str, token: str | None) -> None:
    """Refuse a non-local bind without an access token.

    Raises:
        HitabError: ``host`` is not a loopback address and no token was given.
    """
    if not is_local(host) and not token:
        raise HitabError(
            f"refusing to listen on {host!r} without an access token: anyone who can reach this "
            "machine could drive the trainer. Pass --token SECRET (and open the page with "
            "?token=SECRET), or bind to 127.0.0.1."
        )


def _static(name: str) -> bytes:
    return (resources.files("hitab.app") / "static" / name).read_bytes()


_TYPES = {".js": "text/javascript", ".css": "text/css", ".html": "text/html"}


def create_app(trainer: Trainer, *, token: str | None = None) -> FastAPI:
    """The ASGI app serving ``trainer``."""
    clients: set[WebSocket] = set()

    def authorised(supplied: str | None) -> bool:
        if not token:
            return True
        return supplied is not None and hmac.compare_digest(supplied, token)

    async def broadcast(message: dict[str, Any]) -> None:
        text = json.dumps(message, allow_nan=False)
        for ws in list(clients):
            try:
                await ws.send_text(text)
            except Exception:
                clients.discard(ws)

    async def runner() -> None:
        """Step the world at the trainer's speed and stream frames."""
        last_frame = 0.0
        last = time.perf_counter()
        while True:
            now = time.perf_counter()
            dt, last = now - last, now
            changed = trainer.tick(dt)
            if changed:
                await broadcast({"type": "session", "session": trainer.session_view()})
            if (
                clients
                and (trainer.frame_dirty or now - last_frame > 0.5)
                and (now - last_frame >= 1.0 / FRAME_HZ)
            ):
                last_frame = now
                await broadcast(trainer.frame())
            await asyncio.sleep(0.002 if not trainer.paused else 0.01)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> Any:
        task = asyncio.create_task(runner())
        try:
            yield
        finally:
            task.cancel()
            with suppress(asyncio.CancelledError):
                await task
            trainer.close()

    app = FastAPI(title="hitab trainer", lifespan=lifespan, docs_url=None, redoc_url=None)

    @app.middleware("http")
    async def check_token(request: Request, call_next: Any) -> Response:
        if not authorised(request.query_params.get("token") or request.cookies.get("hitab_token")):
            return JSONResponse({"error": "missing or wrong access token"}, status_code=401)
        response: Response = await call_next(request)
        if token and request.query_params.get("token"):
            response.set_cookie("hitab_token", token, httponly=True, samesite="strict")
        return response

    @app.get("/")
    async def index() -> HTMLResponse:
        return HTMLResponse(_static("index.html").decode())

    @app.get("/static/{name}")
    async def static(name: str) -> Response:
        if name not in ("app.js", "style.css", "index.html"):
            return JSONResponse({"error": "not found"}, status_code=404)
        return Response(_static(name), media_type=_TYPES[Path(name).suffix])

    @app.get("/api/state")
    async def api_state() -> dict[str, Any]:
        return {"session": trainer.session_view(), "library": trainer.library_items()}

    @app.websocket("/ws")
    async def ws_endpoint(ws: WebSocket) -> None:
        if not authorised(ws.query_params.get("token") or ws.cookies.get("hitab_token")):
            await ws.close(code=4401)
            return
        await ws.accept()
        clients.add(ws)
        try:
            await ws.send_text(json.dumps(trainer.hello(), allow_nan=False))
            await ws.send_text(json.dumps(trainer.frame(), allow_nan=False))
            while True:
                text = await ws.receive_text()
                try:
                    if len(text) > MAX_MESSAGE_BYTES:
                        raise ProtocolError(
                            f"message is {len(text)} bytes, the limit is {MAX_MESSAGE_BYTES}"
                        )
                    msg = parse_message(text)
                    replies = trainer.handle(msg)
                except HitabError as e:
                    await ws.send_text(json.dumps({"type": "error", "message": str(e)}))
                    continue
                for scope, reply in replies:
                    if scope == "all":
                        await broadcast(reply)
                    else:
                        await ws.send_text(json.dumps(reply, allow_nan=False))
        except WebSocketDisconnect:
            pass
        finally:
            clients.discard(ws)

    return app


def serve(
    *,
    db: Path,
    host: str = "127.0.0.1",
    port: int = 8765,
    token: str | None = None,
    world: str = "testbed",
) -> None:
    """Run the trainer until interrupted (``hitab serve``)."""
    import uvicorn

    check_bind(host, token)
    trainer = Trainer(db, default_world=world)
    for notice in trainer.notices:
        print(f"note: {notice}", file=sys.stderr)
    app = create_app(trainer, token=token)
    try:
        uvicorn.run(
            app, host=host, port=port, log_level="warning", ws_max_size=MAX_MESSAGE_BYTES + 1024
        )
    finally:
        trainer.close()
