"""``blocksim serve``: the page's server (Starlette on uvicorn, one websocket per page).

- **Access**: it listens on 127.0.0.1 unless told otherwise, and every request needs the
  start's token (``secrets.token_urlsafe``), given in the URL that is printed (``?token=``)
  or in the cookie the page receives with it, as Jupyter does: the page runs the diagram,
  and a diagram may name plugin code. Without it: 403, and a websocket is closed before it
  opens.
- **One diagram, many pages**: the diagram, its values and its last run are the server's;
  every page connected sees each run, whoever asked for it (two windows on one model, as in
  Xcos), and a value typed in one page appears in the others.
- **Runs** happen on one worker thread, one at a time: requests made while a run is going
  are merged into the next run (the latest values), so a slider that moves faster than the
  model runs costs one run per finished run, never a queue.
- **Watching**: the diagram file, its subsystem files and its plugin files (watchfiles,
  the folders' change notifications); a save reloads, recompiles and reruns; a file that
  does not load leaves the last good diagram on the page with the problems listed, and is
  picked up again when it is fixed. A study folder is watched the same way (its journal).
"""
from __future__ import annotations

import asyncio
import contextlib
import json
import os
import secrets
import socket
import sys
from collections import deque
from concurrent.futures import ThreadPoolExecutor
from http.cookies import SimpleCookie
from pathlib import Path
from urllib.parse import parse_qs

from blocksim.engine.serve.live import WIDTH

STATIC = Path(__file__).resolve().parent / "static"
COOKIE = "blocksim-token-{port}"

#: the ports tried after a busy ``--port`` (as Jupyter does)
PORT_TRIES = 20


class Client:
    """One page's websocket: what it is sent, in order, by its own task (a slow page does
    not hold up the others; of several runs waiting for it only the latest is sent)."""

    def __init__(self, ws, cid: int):
        self.ws, self.id = ws, cid
        self.figure: str | None = None
        self.columns: list[str] | None = None     # the columns it plots (None: all)
        self.window: tuple | None = None          # over this time window (None: all)
        self.width: int = WIDTH                   # on this many pixel columns
        self.queue: deque = deque()
        self.ready = asyncio.Event()

    def post(self, kind: str, data) -> None:
        if kind in ("run", "figure"):
            self.queue = deque(item for item in self.queue if item[0] != kind)
        self.queue.append((kind, data))
        self.ready.set()

    async def pump(self) -> None:
        while True:
            await self.ready.wait()
            self.ready.clear()
            while self.queue:
                kind, data = self.queue.popleft()
                if isinstance(data, (bytes, bytearray)):
                    await self.ws.send_bytes(bytes(data))
                else:
                    await self.ws.send_text(json.dumps(data, allow_nan=False))


class Hub:
    """The open diagram (or study) and the pages connected to it."""

    def __init__(self, target: str, sets: dict | None = None, engine: str = "auto"):
        from blocksim.engine.serve.study import StudyView, is_study
        self.kind = "study" if is_study(target) else "diagram"
        if self.kind == "study":
            self.live = StudyView(target)
        else:
            from blocksim.engine.serve.live import Live
            self.live = Live(target, sets, engine)
        self.pool = ThreadPoolExecutor(1, thread_name_prefix="blocksim-serve")
        self.clients: dict[int, Client] = {}
        self._next = 0
        self.state: dict | None = None      # the last scene (or study) message
        self.error: dict | None = None      # the problems shown, if any
        self.last_run = None                # the last run's RunFrames
        self.reqs: dict[int, int] = {}      # page -> its latest request
        self._dirty = False
        self._runner: asyncio.Task | None = None
        self._watch: asyncio.Task | None = None
        self.reloads = 0

    # -- the work ----------------------------------------------------------------------
    async def _in_pool(self, fn, *args):
        return await asyncio.get_running_loop().run_in_executor(self.pool, fn, *args)

    async def start(self) -> None:
        await self.reload()
        self._watch = asyncio.create_task(self.watch())

    async def stop(self) -> None:
        for t in (self._watch, self._runner):
            if t is not None:
                t.cancel()
        self.pool.shutdown(wait=False, cancel_futures=True)

    async def reload(self) -> None:
        """Load (again) and, for a diagram, run."""
        msg = await self._in_pool(self.live.load)
        self.reloads += 1
        if msg["type"] == "error":
            self.error = msg
            self.broadcast("error", msg)
            return
        self.state, self.error = msg, None
        self.broadcast("state", msg)
        if self.kind == "diagram":
            self.request_run()

    def request_run(self) -> None:
        self._dirty = True
        if self._runner is None or self._runner.done():
            self._runner = asyncio.create_task(self._drain())

    async def _drain(self) -> None:
        while self._dirty:
            self._dirty = False
            req = dict(self.reqs)
            self.broadcast("status", {"type": "status", "running": True})
            try:
                header, frames = await self._in_pool(self.live.run, None, req)
            except Exception as exc:        # (ours, not the diagram's: said, not fatal)
                header, frames = {"type": "error", "during": "run", "problems": [
                    {"file": None, "line": None, "block": None, "port": None,
                     "message": f"internal error: {type(exc).__name__}: {exc}",
                     "text": f"internal error: {type(exc).__name__}: {exc}"}]}, None
            if frames is None:
                header["req"] = req
                self.error = header
                self.broadcast("error", header)
                continue
            self.error = None
            self.last_run = frames
            for c in list(self.clients.values()):
                c.post("run", frames.frame(c.columns, c.window, c.width))
            await self._figures()
        self.broadcast("status", {"type": "status", "running": False})

    async def _figures(self) -> None:
        names = {c.figure for c in self.clients.values() if c.figure}
        for name in names:
            out = await self._in_pool(self.live.figure, name)
            if out is None:
                continue
            for c in self.clients.values():
                if c.figure == name:
                    c.post("figure", out[1])

    def broadcast(self, kind: str, data) -> None:
        for c in list(self.clients.values()):
            c.post(kind, data)

    # -- a page ------------------------------------------------------------------------
    async def session(self, ws) -> None:
        await ws.accept()
        self._next += 1
        client = Client(ws, self._next)
        self.clients[client.id] = client
        pump = asyncio.create_task(client.pump())
        client.post("hello", {"type": "hello", "kind": self.kind, "client": client.id,
                              "file": self.live.shown})
        if self.state is not None:
            client.post("state", self.state)
        if self.error is not None:
            client.post("error", self.error)
        if self.last_run is not None:
            client.post("run", self.last_run.frame(None, None, WIDTH))
        try:
            while True:
                msg = await ws.receive_json()
                await self.handle(client, msg)
        except Exception:                  # (the page went away, or sent garbage)
            pass
        finally:
            self.clients.pop(client.id, None)
            self.reqs.pop(client.id, None)
            pump.cancel()

    async def handle(self, client: Client, msg: dict) -> None:
        kind = msg.get("type")
        if self.kind != "diagram":
            return
        if kind == "set":
            values = msg.get("values") or {}
            self.live.set_values({str(k): (None if v is None else str(v))
                                  for k, v in values.items()})
            self.reqs[client.id] = int(msg.get("req", 0))
            self.broadcast("values", {"type": "values", "values": dict(self.live.texts),
                                      "from": client.id})
            self.request_run()
        elif kind == "reset":
            self.live.set_values({k: None for k in list(self.live.texts)})
            self.reqs[client.id] = int(msg.get("req", 0))
            self.broadcast("values", {"type": "values", "values": {}, "from": client.id})
            self.request_run()
        elif kind == "rerun":
            self.reqs[client.id] = int(msg.get("req", 0))
            self.request_run()
        elif kind == "columns":
            names, window = msg.get("names"), msg.get("window")
            client.columns = None if names is None else [str(n) for n in names]
            client.window = None if not window else (float(window[0]), float(window[1]))
            client.width = min(max(int(msg.get("width") or WIDTH), 50), 8000)
            if msg.get("send") and self.last_run is not None:
                client.post("run", self.last_run.frame(client.columns, client.window,
                                                       client.width))
        elif kind == "figure":
            client.figure = msg.get("name") or None
            if client.figure:
                out = await self._in_pool(self.live.figure, client.figure)
                if out is not None:
                    client.post("figure", out[1])

    # -- the files ---------------------------------------------------------------------
    async def watch(self) -> None:
        """Reload when a watched file changes (its folder watched, not recursively: an
        editor that saves by renaming a new file over the old one is seen too)."""
        from watchfiles import awatch
        while True:
            files = {os.path.abspath(f) for f in self.live.files()}
            folders = sorted({os.path.dirname(f) for f in files if os.path.isdir(
                os.path.dirname(f))})
            if not folders:
                await asyncio.sleep(1.0)
                continue
            stop = asyncio.Event()
            async for changes in awatch(*folders, recursive=False, stop_event=stop,
                                        watch_filter=lambda _c, p, fs=files:
                                        os.path.abspath(p) in fs,
                                        debounce=400, step=40, rust_timeout=1000):
                await self.reload()
                if {os.path.abspath(f) for f in self.live.files()} != files:
                    stop.set()
                    break


#: the modules of the serve extra (pyproject.toml)
NEEDS = ("starlette", "uvicorn", "websockets", "watchfiles")


def missing() -> list[str]:
    """The serve extra's modules that are not installed."""
    import importlib.util
    return [m for m in NEEDS if importlib.util.find_spec(m) is None]


def _token_of(scope) -> str | None:
    qs = parse_qs(scope.get("query_string", b"").decode())
    if qs.get("token"):
        return qs["token"][0]
    for k, v in scope.get("headers", ()):
        if k == b"cookie":
            c = SimpleCookie()
            try:
                c.load(v.decode())
            except Exception:
                continue
            name = COOKIE.format(port=scope.get("server", ("", 0))[1])
            if name in c:
                return c[name].value
    return None


def make_app(hub: Hub, token: str):
    """The ASGI application: ``/`` (the page), ``/static/...`` (its scripts and styles),
    ``/ws`` (the page's websocket), all behind the token."""
    from starlette.applications import Starlette
    from starlette.responses import HTMLResponse, PlainTextResponse, Response
    from starlette.routing import Mount, Route, WebSocketRoute
    from starlette.staticfiles import StaticFiles

    def allowed(scope) -> bool:
        given = _token_of(scope)
        return given is not None and secrets.compare_digest(given, token)

    async def index(request):
        html = (STATIC / "index.html").read_text(encoding="utf-8")
        resp = HTMLResponse(html, headers={"Cache-Control": "no-store"})
        resp.set_cookie(COOKIE.format(port=request.url.port or 80), token, httponly=True,
                        samesite="strict")
        return resp

    async def favicon(request):
        return Response(status_code=204)

    async def ws_endpoint(ws):
        await hub.session(ws)

    @contextlib.asynccontextmanager
    async def lifespan(app):
        await hub.start()
        yield
        await hub.stop()

    inner = Starlette(routes=[Route("/", index), Route("/favicon.ico", favicon),
                              WebSocketRoute("/ws", ws_endpoint),
                              Mount("/static", StaticFiles(directory=STATIC))],
                      lifespan=lifespan)

    async def app(scope, receive, send):
        if scope["type"] in ("http", "websocket") and not allowed(scope):
            if scope["type"] == "websocket":
                await send({"type": "websocket.close", "code": 1008})
                return
            resp = PlainTextResponse(
                "403: blocksim serve needs the token it printed (open the URL it gave, "
                "with ?token=...)\n", status_code=403)
            await resp(scope, receive, send)
            return
        await inner(scope, receive, send)

    return app


def bind(host: str, port: int, tries: int = PORT_TRIES) -> socket.socket:
    """A listening socket on ``host``:``port`` (or the next free port of ``tries``; port 0:
    one the system picks)."""
    family = socket.AF_INET6 if ":" in host else socket.AF_INET
    last = None
    for p in ([port] if port == 0 else range(port, port + tries)):
        sock = socket.socket(family, socket.SOCK_STREAM)
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            sock.bind((host, p))
        except OSError as exc:
            sock.close()
            last = exc
            continue
        sock.listen(128)
        sock.set_inheritable(True)
        return sock
    raise OSError(f"cannot listen on {host}:{port}"
                  + (f" to {port + tries - 1}" if tries > 1 and port else "")
                  + f": {getattr(last, 'strerror', None) or last} (--port 0 picks a free one)")


def serve(target: str, *, host: str = "127.0.0.1", port: int = 8600,
          sets: dict | None = None, engine: str = "auto", open_browser: bool = False,
          out=sys.stdout) -> int:
    """Serve ``target`` (a diagram file or a study folder) until interrupted."""
    import uvicorn
    token = secrets.token_urlsafe(24)
    hub = Hub(target, sets, engine)
    sock = bind(host, port)
    actual = sock.getsockname()[1]
    shown = f"[{host}]" if ":" in host else host
    url = f"http://{shown}:{actual}/?token={token}"
    print(f"blocksim serve: {target} at {url}", file=out, flush=True)
    if host not in ("127.0.0.1", "localhost", "::1"):
        print(f"note: listening on {host}: anyone who can reach it and has the URL can run "
              "this diagram", file=out, flush=True)
    if open_browser:
        import webbrowser
        webbrowser.open(url)
    config = uvicorn.Config(make_app(hub, token), log_level="warning", ws="websockets-sansio",
                            ws_per_message_deflate=False, ws_max_size=1 << 20,
                            lifespan="on")
    server = uvicorn.Server(config)
    try:
        server.run(sockets=[sock])
    except KeyboardInterrupt:      # (uvicorn stops, then raises the signal it caught again)
        pass
    print("blocksim serve: stopped", file=out, flush=True)
    return 0


__all__ = ["serve", "make_app", "Hub", "bind", "missing"]
