"""The web view of a world: an HTTP server, a JSON API and one page.

``semmap serve -w W`` starts :class:`WebServer` on 127.0.0.1: Starlette routes
served by uvicorn (asyncio, HTTP/1.1 keep-alive), over one
:class:`semmap.worldview.WorldView`, which holds the logic of every route.  The
page (``semmap/web/``: HTML, JS, CSS, no build step, no CDN) draws the metric
map, rooms, cells, objects, doors, the topological graph, the place graph when
the world has one, the simulated robot, the person with it and the path it last
drove, a go-to button per area, object and place, a command box, the simulated
user's controls (walk to, point the laser at) and, with ``--allow-prolog``, a
Prolog query box (SWI-Prolog's sandbox, 2 s).

API (JSON in and out; every state-changing request is a POST carrying the
page's CSRF token in the ``X-CSRF-Token`` header):

==========================  ===================================================
``GET /``                   the page, with its token
``GET /api/world``          everything drawn (see :meth:`WorldView.world`)
``GET /api/version``        ``{"version": n}``: n grows when the world changes
``GET /api/map.png``        the occupancy map, row 0 at the top
``GET /api/rooms.png``      the areas, one translucent colour each
``POST /api/goto``          ``{"target": name}``: the robot drives there
``POST /api/command``       ``{"text": line}``: the turn (frames, grounding, reply)
``POST /api/walk``          ``{"target": name | [x, y]}``: the user walks there
``POST /api/point``         ``{"target": name}``: the user points the laser at it
``POST /api/query``         ``{"goal": text}``: only with ``--allow-prolog``
==========================  ===================================================

What the server promises:

* every answer is JSON (or the page, a PNG, a script): an error is
  ``{"error": text, "status": n}`` with a 4xx/5xx status, never a traceback
  or a dropped connection;
* a request whose headers do not arrive within :data:`HEADER_SECONDS`, or whose
  body does not arrive within :data:`BODY_SECONDS` (a ``Content-Length`` larger
  than the body), is closed (408): slow or stalled clients hold no thread, only
  a socket, and do not slow the others; the listen backlog is :data:`BACKLOG`;
* the Host header must name this server (the loopback names, the address it is
  bound to unless that is every address, and the ``--allow-host`` names: DNS
  rebinding gets 421), a POST's Origin must be the page's, its token the
  page's;
* every world, robot and Prolog call runs on one worker thread, the world lock
  (one Prolog engine, one writer), off the event loop; at most
  :data:`MAX_WAITING` requests wait for it (then 503).  ``GET /api/world`` is
  answered from a cache while the world and the robot stand still, so it does
  not wait behind a slow goal.

Background tasks (for example a sync with a fleet store) are objects with
``start(server)`` and ``stop()`` passed as ``make_server(..., background=[...])``:
started when serving starts, stopped (in reverse order) when it stops; they
reach the world only through :meth:`WebServer.call`.
"""

from __future__ import annotations

import asyncio
import concurrent.futures
import errno
import hmac
import ipaddress
import json
import logging
import os
import re
import secrets
import socket
import threading
from typing import Any, Callable, Iterable, Protocol
from urllib.parse import urlsplit

import h11
import uvicorn
from starlette.applications import Starlette
from starlette.exceptions import HTTPException
from starlette.requests import ClientDisconnect, Request
from starlette.responses import Response
from starlette.routing import Route
from uvicorn.protocols.http.h11_impl import H11Protocol

from kb.errors import SemmapError
from semmap.worldview import MAX_TEXT, STATIC_DIR, WebError, WorldView

__all__ = ["WebError", "WorldView", "WebServer", "BackgroundTask", "make_server", "allowed_hosts",
           "STATIC_DIR", "MAX_BODY", "MAX_TEXT", "HEADER_SECONDS", "BODY_SECONDS", "BACKLOG",
           "MAX_CONNECTIONS", "MAX_WAITING"]

MAX_BODY = 8192
"""Bytes: the largest request body accepted."""

HEADER_SECONDS = 10.0
"""Seconds a connection may take to send a request's headers (then it is closed)."""

BODY_SECONDS = 10.0
"""Seconds a request may take to send its body (then 408 and the connection is closed)."""

KEEP_ALIVE_SECONDS = 5
"""Seconds an idle keep-alive connection is kept open."""

BACKLOG = 2048
"""Connections the kernel queues before the server accepts them (capped by somaxconn)."""

MAX_CONNECTIONS = 4096
"""Open connections served at once; a request beyond gets 503."""

MAX_WAITING = 256
"""Requests that may wait for the world's worker thread at once; beyond, 503."""

_LOG = logging.getLogger("semmap.web")
_JSON = "application/json; charset=utf-8"
_STATIC = {"app.js": "text/javascript; charset=utf-8", "style.css": "text/css; charset=utf-8"}
_ACTIONS = {"/api/goto": ("target", "go_to"), "/api/command": ("text", "command"),
            "/api/walk": ("target", "walk"), "/api/point": ("target", "point"), "/api/query": ("goal", "query")}
_CSP = ("default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self'; "
        "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'")
_HEADERS = {"X-Content-Type-Options": "nosniff", "Referrer-Policy": "no-referrer",
            "Cross-Origin-Resource-Policy": "same-origin", "Content-Security-Policy": _CSP,
            "X-Frame-Options": "DENY"}


class BackgroundTask(Protocol):
    """Work that runs beside the server for its whole life (e.g. a fleet sync thread)."""

    def start(self, server: "WebServer") -> None:
        """Begin (return promptly: run on a thread of your own)."""

    def stop(self) -> None:
        """End and wait for the end (called once, after serving stopped)."""


# ----- answers ---------------------------------------------------------------------

def _send(status: int, body: bytes, ctype: str, *, cache: bool = False, close: bool = False) -> Response:
    headers = dict(_HEADERS, **{"Cache-Control": "max-age=60" if cache else "no-store"})
    if close:
        headers["Connection"] = "close"
    return Response(body, status_code=status, headers=headers, media_type=ctype)


def _dumps(value: Any) -> bytes:
    return json.dumps(value, ensure_ascii=False, allow_nan=False).encode("utf-8")


def _json(status: int, value: Any) -> Response:
    return _send(status, _dumps(value), _JSON)


def _error(status: int, message: str, *, close: bool = False) -> Response:
    body = _dumps({"error": " ".join(str(message).split()), "status": status})
    return _send(status, body, _JSON, close=close)


# ----- the request's parts ---------------------------------------------------------

def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a JSON number")


def _parse_json(body: bytes) -> Any:
    """The request body as JSON; anything else (NaN, 10,000 nested lists, ...) is a 400."""
    try:
        return json.loads(body.decode("utf-8"), parse_constant=_no_constant)
    except RecursionError:
        raise WebError("the body is not JSON this server reads: nested too deeply") from None
    except (UnicodeDecodeError, ValueError) as e:
        raise WebError(f"the body is not JSON: {e}") from None


async def _read_body(request: Request) -> bytes:
    """The body, within :data:`BODY_SECONDS` and :data:`MAX_BODY` bytes.

    Raises:
        WebError: 411 without a Content-Length, 413 too long, 408 too slow.
    """
    text = request.headers.get("content-length")
    if text is None or not text.strip().isdigit():
        raise WebError("a POST needs a Content-Length", 411)
    length = int(text)
    if length > MAX_BODY:
        raise WebError(f"the request body is {length} bytes; at most {MAX_BODY}", 413)
    try:
        async with asyncio.timeout(BODY_SECONDS):
            return await request.body()
    except TimeoutError:
        raise WebError(f"the request body did not arrive within {BODY_SECONDS:g} s "
                       f"(Content-Length says {length} bytes)", 408) from None
    except ClientDisconnect:
        raise WebError("the client closed the connection before the body arrived", 400) from None


def _origin_ok(request: Request) -> bool:
    origin = request.headers.get("origin")
    if origin is None:
        return True
    parts = urlsplit(origin)
    return parts.scheme == "http" and parts.netloc.lower() == (request.headers.get("host") or "").lower()


def _token_ok(request: Request, token: str) -> bool:
    given = request.headers.get("x-csrf-token") or ""
    return hmac.compare_digest(given.encode("utf-8", "replace"), token.encode("ascii"))


# ----- routes ----------------------------------------------------------------------

def _endpoint(fn: Callable[[Request], Any]) -> Callable[[Request], Any]:
    """A route whose every error is a JSON answer: WebError's status, 400/500 for the rest."""
    async def endpoint(request: Request) -> Response:
        try:
            return await fn(request)
        except WebError as e:
            return _error(e.status, str(e), close=e.status in (408, 411, 413))
        except SemmapError as e:
            return _error(400 if request.method == "POST" else 500, str(e))
        except Exception as e:  # a bug of ours: the client gets JSON, the log the traceback
            _LOG.exception("%s %s failed", request.method, request.url.path)
            return _error(500, f"internal error ({type(e).__name__}); the server's log has the details")
    endpoint.__name__ = fn.__name__
    return endpoint


def _routes(server: "WebServer") -> list[Route]:
    view = server.view

    async def page(request: Request) -> Response:
        text = (STATIC_DIR / "index.html").read_text(encoding="utf-8")
        return _send(200, text.replace("{{CSRF_TOKEN}}", server.token).encode("utf-8"), "text/html; charset=utf-8")

    async def static(request: Request) -> Response:
        name = request.path_params["name"]
        if name not in _STATIC:
            raise WebError(f"no page {request.url.path!r}: open / for the map", 404)
        return _send(200, (STATIC_DIR / name).read_bytes(), _STATIC[name])

    async def version(request: Request) -> Response:
        number = await server.run(view.refresh) if view.stale() else view.version
        return _json(200, {"version": number})

    async def world(request: Request) -> Response:
        return _send(200, server.world_json() or await server.run(server.fresh_world_json), _JSON)

    async def image(request: Request) -> Response:
        name = request.url.path.rsplit("/", 1)[1]
        return _send(200, await server.run(lambda: view.image(name)), "image/png")

    async def favicon(request: Request) -> Response:
        return _send(204, b"", "image/x-icon", cache=True)

    async def action(request: Request) -> Response:
        body = await _read_body(request)
        if not _origin_ok(request):
            raise WebError(f"cross-origin request from {request.headers.get('origin')!r} refused", 403)
        if not _token_ok(request, server.token):
            raise WebError("missing or wrong X-CSRF-Token: reload the page", 403)
        ctype = (request.headers.get("content-type") or "").split(";")[0].strip().lower()
        if ctype != "application/json":
            raise WebError(f"Content-Type must be application/json, got {ctype or 'none'!r}", 415)
        doc = _parse_json(body)
        key, method = _ACTIONS[request.url.path]
        if not isinstance(doc, dict) or set(doc) != {key}:
            got = sorted(doc) if isinstance(doc, dict) else type(doc).__name__
            raise WebError(f"the body must be an object with exactly the key {key!r}, got {got}")
        return _send(200, await server.run(lambda: _dumps(getattr(view, method)(doc[key]))), _JSON)

    get = ["GET"]  # Starlette answers HEAD for them too
    return [Route("/", _endpoint(page), methods=get), Route("/index.html", _endpoint(page), methods=get),
            Route("/static/{name}", _endpoint(static), methods=get),
            Route("/api/version", _endpoint(version), methods=get),
            Route("/api/world", _endpoint(world), methods=get),
            Route("/api/map.png", _endpoint(image), methods=get),
            Route("/api/rooms.png", _endpoint(image), methods=get),
            Route("/favicon.ico", _endpoint(favicon), methods=get),
            *(Route(path, _endpoint(action), methods=["POST"]) for path in _ACTIONS)]


async def _http_error(request: Request, exc: Exception) -> Response:
    """Starlette's own 404/405 (no route), as JSON."""
    status = exc.status_code if isinstance(exc, HTTPException) else 500
    if status == 404:
        where = "no API" if request.url.path.startswith("/api/") else "no page"
        return _error(404, f"{where} {request.url.path!r}: open / for the map")
    if status == 405:
        return _error(405, f"{request.method} is not allowed on {request.url.path!r}")
    return _error(status, str(getattr(exc, "detail", "")) or "error")


class _Guard:
    """ASGI middleware: the Host check (421) on every request, and the request log."""

    def __init__(self, app: Any, server: "WebServer"):
        self.app = app
        self.server = server

    async def __call__(self, scope: dict, receive: Callable, send: Callable) -> None:
        if scope["type"] != "http":
            return await self.app(scope, receive, send)
        host = next((v.decode("latin-1") for k, v in scope["headers"] if k == b"host"), "")
        log = self.server.log
        status: list[int] = []

        async def sending(message: dict) -> None:
            if message["type"] == "http.response.start":
                status.append(message["status"])
            await send(message)

        if host.lower() not in self.server.allowed_hosts:
            await _error(421, f"unexpected Host header {host!r}")(scope, receive, sending)
        else:
            await self.app(scope, receive, sending if log else send)
        if log:
            client = scope.get("client") or ("-", 0)
            log(f"{client[0]} {scope['method']} {scope['path']} {status[0] if status else '-'}")


class _Protocol(H11Protocol):
    """uvicorn's HTTP/1.1 protocol with a deadline for each request's headers.

    uvicorn closes idle keep-alive connections, but a connection that never
    finishes its first request's headers (slowloris) would stay open for ever.
    A request that is not HTTP is answered in JSON, as every other error.
    """

    _deadline: asyncio.TimerHandle | None = None

    def connection_made(self, transport: asyncio.Transport) -> None:  # type: ignore[override]
        super().connection_made(transport)
        self._arm()

    def on_response_complete(self) -> None:
        super().on_response_complete()
        self._arm()

    def connection_lost(self, exc: Exception | None) -> None:
        if self._deadline is not None:
            self._deadline.cancel()
        super().connection_lost(exc)

    def send_400_response(self, msg: str) -> None:
        """Answer a request h11 cannot parse (a bad request line or header) with JSON too."""
        body = _dumps({"error": "not an HTTP/1.1 request this server can read "
                                "(a malformed request line or header)", "status": 400})
        headers = [(b"content-type", _JSON.encode()), (b"content-length", str(len(body)).encode()),
                   (b"connection", b"close")]
        for event in (h11.Response(status_code=400, headers=headers, reason=b"Bad Request"),
                      h11.Data(data=body), h11.EndOfMessage()):
            self.transport.write(self.conn.send(event))
        self.transport.close()

    def _arm(self) -> None:
        if self._deadline is not None:
            self._deadline.cancel()
        if not self.transport.is_closing():
            self._deadline = self.loop.call_later(HEADER_SECONDS, self._expire, self.cycle)

    def _expire(self, cycle: Any) -> None:
        if self.cycle is cycle and not self.transport.is_closing():  # no request began since
            self.transport.close()


# ----- the server ------------------------------------------------------------------

class WebServer:
    """The web view's HTTP server over one :class:`WorldView`, on a bound socket.

    :meth:`serve_forever` serves until :meth:`shutdown` (from another thread) or
    SIGINT/SIGTERM (in the main thread); :meth:`close` then releases the socket
    and the world.  Every view call runs on one worker thread (:meth:`call`,
    :meth:`run`).

    Attributes:
        view: the world served.
        token: the page's CSRF token.
        url: where the page is.
        server_address: the bound (host, port).
        allowed_hosts: the Host headers answered.
        background: the :class:`BackgroundTask` objects started and stopped with serving.
    """

    def __init__(self, sock: socket.socket, view: WorldView, *, log: Callable[[str], None] | None = None,
                 allow_hosts: Iterable[str] = (), background: Iterable[BackgroundTask] = ()):
        self.socket = sock
        self.view = view
        self.log = log
        self.token = secrets.token_urlsafe(32)
        self.server_address = sock.getsockname()[:2]
        host, port = self.server_address
        self.allowed_hosts = allowed_hosts(host, port, allow_hosts)
        self.url = f"http://{f'[{host}]' if ':' in host else host}:{port}/"
        self.background = list(background)
        self._worker = concurrent.futures.ThreadPoolExecutor(max_workers=1, thread_name_prefix="semmap-web-kb")
        self._waiting = 0
        self._world_cache: tuple[tuple, bytes] | None = None
        self._done = threading.Event()
        self._done.set()
        app = Starlette(routes=_routes(self), exception_handlers={HTTPException: _http_error})
        config = uvicorn.Config(_Guard(app, self), http=_Protocol, loop="asyncio", ws="none", lifespan="off",
                                log_config=None, log_level=logging.WARNING if log else logging.ERROR,
                                access_log=False, server_header=False,
                                timeout_keep_alive=KEEP_ALIVE_SECONDS, timeout_graceful_shutdown=5,
                                backlog=BACKLOG, limit_concurrency=MAX_CONNECTIONS)
        self._uvicorn = uvicorn.Server(config)

    # -- the world's worker thread
    def call(self, fn: Callable[[], Any]) -> Any:
        """Run ``fn`` on the world's worker thread and return its result (or raise its error).

        For threads other than the event loop's (tests, background tasks)."""
        return self._worker.submit(fn).result()

    async def run(self, fn: Callable[[], Any]) -> Any:
        """As :meth:`call`, awaited on the event loop (which goes on serving meanwhile).

        Raises:
            WebError: (503) :data:`MAX_WAITING` requests already wait for the worker.
        """
        if self._waiting >= MAX_WAITING:
            raise WebError(f"the server is busy ({self._waiting} requests wait for the world): try again", 503)
        self._waiting += 1
        try:
            return await asyncio.wrap_future(self._worker.submit(fn))
        finally:
            self._waiting -= 1

    def world_json(self) -> bytes | None:
        """``GET /api/world``'s body when the cached one is still true, else None (any thread)."""
        cached = self._world_cache
        return cached[1] if cached is not None and cached[0] == self.view.state_key() else None

    def fresh_world_json(self) -> bytes:
        """``GET /api/world``'s body, computed when the cache is stale (on the worker thread)."""
        cached = self._world_cache
        if cached is not None and cached[0] == self.view.state_key():  # computed meanwhile
            return cached[1]
        self.view.refresh()
        body = _dumps(self.view.world())
        key = self.view.state_key()
        if not self.view.stale():  # the files did not change since the reload: the key is true
            self._world_cache = (key, body)
        return body

    # -- serving
    def serve_forever(self) -> None:
        """Start the background tasks, serve until shut down, stop the tasks."""
        self._done.clear()
        started: list[BackgroundTask] = []
        try:
            for task in self.background:
                task.start(self)
                started.append(task)
            self._uvicorn.run(sockets=[self.socket])
        finally:
            for task in reversed(started):
                task.stop()
            self._done.set()

    def shutdown(self, timeout: float = 30.0) -> None:
        """Ask :meth:`serve_forever` (on another thread) to stop, and wait until it has."""
        self._uvicorn.should_exit = True
        self._done.wait(timeout)

    def close(self) -> None:
        """Release the socket and the world."""
        self.socket.close()
        try:
            self.call(self.view.close)
        finally:
            self._worker.shutdown(wait=True)


# ----- hosts and binding -----------------------------------------------------------

_LOOPBACK = ("localhost", "127.0.0.1", "::1")
_HOST_NAME = re.compile(r"^(?=.{1,253}$)[a-z0-9_]([a-z0-9_-]{0,61}[a-z0-9_])?(\.[a-z0-9_]([a-z0-9_-]{0,61}[a-z0-9_])?)*$")


def _host_name(text: str) -> str:
    """A host name or IP address as a Host header spells it (lower case, IPv6 in brackets).

    Raises:
        WebError: not a host name or address (a port, a scheme, a wildcard...).
    """
    name = text.strip().lower()
    try:
        ip = ipaddress.ip_address(name.removeprefix("[").removesuffix("]"))
    except ValueError:
        if not _HOST_NAME.match(name):
            raise WebError(f"--allow-host {text!r} is not a host name or address: give a name such as "
                           "robot.local or 192.168.1.20 (no port, no scheme, no wildcard)") from None
        return name
    return f"[{ip.compressed}]" if ip.version == 6 else ip.compressed


def allowed_hosts(host: str, port: int, names: Iterable[str] = ()) -> frozenset[str]:
    """Host headers the server answers (against DNS rebinding).

    The loopback names, the address bound (unless it is every address: 0.0.0.0
    or ::) and ``names``, each with ``:port`` (and bare, when the port is 80).

    Examples:
        >>> sorted(allowed_hosts("0.0.0.0", 8000, ["robot.local"]))
        ['127.0.0.1:8000', '[::1]:8000', 'localhost:8000', 'robot.local:8000']
    """
    given = [*_LOOPBACK, *names]
    try:
        if not ipaddress.ip_address(host).is_unspecified:
            given.append(host)
    except ValueError:
        given.append(host)
    out = set()
    for name in given:
        spelled = _host_name(name)
        out.add(f"{spelled}:{port}")
        if port == 80:
            out.add(spelled)
    return frozenset(out)


def _bind(host: str, port: int) -> socket.socket:
    """A listening TCP socket on host:port (the backlog is set when serving starts).

    Raises:
        WebError: the address is not this machine's, or the port is taken.
    """
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
        family, kind, proto, _, address = infos[0]
        sock = socket.socket(family, kind, proto)
    except (socket.gaierror, UnicodeError) as e:
        raise WebError(f"cannot listen on {host}:{port}: {getattr(e, 'strerror', None) or e}; "
                       "give --host an address of this machine, such as 127.0.0.1") from None
    try:
        sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        sock.bind(address)
        sock.listen(BACKLOG)
    except OSError as e:
        sock.close()
        hint = ("give --host an address of this machine, such as 127.0.0.1"
                if e.errno == errno.EADDRNOTAVAIL else "choose another --port (0 picks a free one)")
        raise WebError(f"cannot listen on {host}:{port}: {e.strerror or e}; {hint}") from None
    return sock


def make_server(world: str | os.PathLike, *, host: str = "127.0.0.1", port: int = 8000,
                allow_prolog: bool = False, log: Callable[[str], None] | None = None,
                seed: int = 0, allow_hosts: Iterable[str] = (),
                background: Iterable[BackgroundTask] = ()) -> WebServer:
    """Open ``world`` and bind its web view to ``host:port`` (port 0: any free port).

    ``seed`` seeds the simulated robot's sensors; ``allow_hosts`` are the host
    names (besides the loopback ones) the page may be reached by; ``background``
    tasks start and stop with serving.

    Raises:
        WebError: a port out of range, a bad host name, an address that cannot be bound.
        KBError, MapError: no built world at ``world``.
    """
    if not isinstance(port, int) or not 0 <= port <= 65535:
        raise WebError(f"--port must be 0..65535, got {port}")
    names = [_host_name(n) for n in allow_hosts]
    view = WorldView(world, allow_prolog=allow_prolog, seed=seed)
    try:
        return WebServer(_bind(host, port), view, log=log, allow_hosts=names, background=background)
    except BaseException:
        view.close()
        raise
