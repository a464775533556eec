"""The web checker's application: the page, its static files and the JSON API (FastAPI).

``create_app()`` builds the app; ``dathc serve`` runs it with uvicorn. The API is described at
``/openapi.json`` (the interactive docs pages of FastAPI load their scripts from a CDN, so they are
off: the page must work on a network without internet). Every refused request gets one line naming
the field and the rule (422), a body beyond :data:`~dathc.web.limits.MAX_BODY` gets 413, a full
queue 503 with ``Retry-After``, a ``Host`` header that does not name this server 400 (DNS
rebinding); no CORS header is ever sent, so a page of another site cannot read an answer.
"""

from __future__ import annotations

import asyncio
import difflib
import json
from collections.abc import AsyncIterator, Awaitable, Callable, MutableMapping, Sequence
from contextlib import asynccontextmanager
from functools import lru_cache
from importlib import resources
from typing import Any

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import FileResponse, HTMLResponse, JSONResponse, Response
from fastapi.staticfiles import StaticFiles
from pydantic import BaseModel

from dathc._version import __version__
from dathc.errors import one_line
from dathc.web import limits
from dathc.web.inputs import InputError, Rig, build_rig, read_diameters
from dathc.web.models import Case, CheckRequest, CheckResponse, JobStatus, Problem, RigRequest, RigResponse
from dathc.web.pool import QueueFull, SimulationPool
from dathc.web.views import cases_payload, check_payload, rig_payload
from dathc.web.worker import DOWNLOADS

Scope = MutableMapping[str, Any]
Message = MutableMapping[str, Any]
Receive = Callable[[], Awaitable[Message]]
Send = Callable[[Message], Awaitable[None]]

_MODELS: dict[str, type[BaseModel]] = {"/api/check": CheckRequest, "/api/rig": RigRequest, "/api/simulate": RigRequest}
_CSP = (
    "default-src 'self'; script-src 'self'; style-src 'self' 'unsafe-inline'; img-src 'self' data: blob:; "
    "connect-src 'self'; frame-ancestors 'none'"
)
_PROBLEMS: dict[int | str, dict[str, Any]] = {422: {"model": Problem, "description": "a value breaks a rule"}}


LOOPBACK_HOSTS = ("localhost", "127.0.0.1", "[::1]")
"""Host names every server answers to (the names of this machine's loopback addresses)."""


async def _refuse(scope: Scope, receive: Receive, send: Send, status: int, detail: str, field: str) -> None:
    body = {"detail": detail, "field": field, "key": None, "errors": [{"field": field, "message": detail}]}
    await JSONResponse(body, status_code=status)(scope, receive, send)


def host_name(header: str) -> str:
    """The host of a ``Host`` header without its port, lower case: ``[::1]:8000`` -> ``[::1]``."""
    text = header.strip().lower()
    if text.startswith("["):
        return text[: text.find("]") + 1] if "]" in text else text
    name = text.rsplit(":", 1)[0] if text.count(":") == 1 else text
    return name.rstrip(".")


class HostCheck:
    """ASGI middleware: answer only requests whose ``Host`` header names this server (400
    otherwise), so that a page of another site cannot reach the API through DNS rebinding."""

    def __init__(self, app: Callable[[Scope, Receive, Send], Awaitable[None]], hosts: Sequence[str]) -> None:
        self.app, self.hosts = app, frozenset(host_name(h) for h in hosts)

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] not in ("http", "websocket"):
            await self.app(scope, receive, send)
            return
        raw = dict(scope.get("headers") or []).get(b"host", b"").decode("latin-1")
        if host_name(raw) in self.hosts:
            await self.app(scope, receive, send)
            return
        if scope["type"] != "http":
            await send({"type": "websocket.close", "code": 1008})
            return
        shown = raw[:60] if raw.isprintable() else repr(raw[:60])
        names = ", ".join(sorted(self.hosts))
        await _refuse(
            scope,
            receive,
            send,
            400,
            f"host: {shown!r} is not a name of this server ({names}); open the address dathc serve printed",
            "host",
        )


class _Big:
    """An integer of a JSON body with more digits than :data:`~dathc.web.limits.MAX_INT_DIGITS`."""

    def __init__(self, digits: int) -> None:
        self.digits = digits


def _int(text: str) -> int | _Big:
    digits = len(text.lstrip("-"))
    return _Big(digits) if digits > limits.MAX_INT_DIGITS else int(text)


def _path(parts: tuple[str | int, ...]) -> str:
    out = ""
    for part in parts:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "body"


def json_problem(body: bytes) -> tuple[str, str] | None:
    """What is wrong with a JSON body beyond its syntax, as ``(field, one line)``: nesting deeper
    than :data:`~dathc.web.limits.MAX_JSON_DEPTH`, an integer longer than
    :data:`~dathc.web.limits.MAX_INT_DIGITS` digits, text that is not UTF-8; None when it reads
    (malformed JSON is left to the API's own message)."""
    try:
        value = json.loads(body, parse_int=_int)
    except RecursionError:
        return "body", f"body: arrays or objects nested too deeply, at most {limits.MAX_JSON_DEPTH} levels"
    except json.JSONDecodeError:
        return None
    except ValueError as exc:  # not UTF-8, or a number Python will not read
        return "body", f"body: cannot be read as JSON ({one_line(str(exc))[:120]}); send UTF-8 JSON"
    stack: list[tuple[Any, tuple[str | int, ...]]] = [(value, ())]
    while stack:
        item, where = stack.pop()
        if isinstance(item, _Big):
            field = _path(where)
            return field, (
                f"{field}: a number of {item.digits} digits, at most {limits.MAX_INT_DIGITS}; "
                "write a large value with an exponent (2.2e2)"
            )
        if isinstance(item, dict | list):
            if len(where) >= limits.MAX_JSON_DEPTH:
                field = _path(where[:1])
                return field, f"{field}: nested too deeply, at most {limits.MAX_JSON_DEPTH} levels of arrays or objects"
            pairs = item.items() if isinstance(item, dict) else enumerate(item)
            stack.extend((v, (*where, k)) for k, v in reversed(list(pairs)))
    return None


class RequestBody:
    """ASGI middleware: read a request's body before the app sees it, within ``limit`` bytes (413,
    by its Content-Length before reading any of it, or as it streams in) and
    :data:`~dathc.web.limits.BODY_TIMEOUT` seconds (408); refuse a JSON body of the API nested too
    deeply or with a huge integer (422 naming the field, :func:`json_problem`)."""

    def __init__(self, app: Callable[[Scope, Receive, Send], Awaitable[None]], limit: int) -> None:
        self.app, self.limit = app, limit

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http" or scope.get("method") in ("GET", "HEAD", "OPTIONS", "DELETE"):
            await self.app(scope, receive, send)
            return
        too_large = f"body: larger than {self.limit} bytes, the most the web checker reads"
        declared = dict(scope.get("headers") or []).get(b"content-length")
        if declared is not None and (not declared.isdigit() or int(declared) > self.limit):
            await _refuse(scope, receive, send, 413, too_large, "body")
            return
        loop = asyncio.get_running_loop()
        deadline = loop.time() + limits.BODY_TIMEOUT
        chunks: list[bytes] = []
        seen = 0
        while True:
            try:
                message = await asyncio.wait_for(receive(), max(0.0, deadline - loop.time()))
            except TimeoutError:
                detail = f"body: not sent within {limits.BODY_TIMEOUT:g} s; send the request at once"
                await _refuse(scope, receive, send, 408, detail, "body")
                return
            if message["type"] == "http.disconnect":
                return
            chunk = message.get("body", b"")
            seen += len(chunk)
            if seen > self.limit:
                await _refuse(scope, receive, send, 413, too_large, "body")
                return
            chunks.append(chunk)
            if not message.get("more_body", False):
                break
        body = b"".join(chunks)
        if body and scope.get("path") in _MODELS:
            problem = json_problem(body)
            if problem is not None:
                await _refuse(scope, receive, send, 422, problem[1], problem[0])
                return
        replayed = False

        async def replay() -> Message:
            nonlocal replayed
            if replayed:
                return await receive()
            replayed = True
            return {"type": "http.request", "body": body, "more_body": False}

        await self.app(scope, replay, send)


def _field(loc: tuple[Any, ...] | list[Any], kind: str = "") -> str:
    """``("body", "diameters", 2)`` -> ``diameters[2]``; the body itself is ``body``."""
    if kind == "json_invalid":
        return "body"
    out = ""
    for part in loc[1:] if loc and loc[0] == "body" else loc:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "body"


def _validation_message(err: dict[str, Any], path: str) -> str:
    kind = err.get("type", "")
    field = _field(err.get("loc", ()), kind)
    if kind == "extra_forbidden":
        model = _MODELS.get(path)
        valid = list(model.model_fields) if model is not None else []
        name = str(err["loc"][-1])
        near = difflib.get_close_matches(name, valid, n=1, cutoff=0.5)
        hint = f"; did you mean {near[0]!r}?" if near else (f"; valid fields: {', '.join(valid)}" if valid else "")
        return f"{field}: unknown field{hint}"
    if kind == "json_invalid":
        return f"body: malformed JSON ({err.get('ctx', {}).get('error', 'cannot be read')})"
    if kind == "missing" and field == "body":
        return 'body: expected a JSON object, for example {"diameters": [220, 180, 140, 125]}'
    msg = str(err.get("msg", "invalid")).removeprefix("Value error, ")
    return f"{field}: {msg[:1].lower()}{msg[1:]}"


def _problem(status: int, detail: str, field: str | None, key: str | None = None, **headers: str) -> JSONResponse:
    body = {"detail": detail, "field": field, "key": key, "errors": [{"field": field or "", "message": detail}]}
    return JSONResponse(body, status_code=status, headers=headers or None)


@lru_cache(maxsize=1)
def _page() -> str:
    text = resources.files("dathc.web").joinpath("static/index.html").read_text(encoding="utf-8")
    return text.replace("{{version}}", __version__)


def _plotly_js() -> str:
    """The path of plotly.min.js in the installed ``plotly`` package."""
    import plotly

    return str(resources.files(plotly).joinpath("package_data/plotly.min.js"))


def create_app(
    workers: int = limits.DEFAULT_WORKERS, queue: int = limits.DEFAULT_QUEUE, hosts: Sequence[str] = ()
) -> FastAPI:
    """The web checker as an ASGI application; its worker pool starts and stops with the app.

    Parameters
    ----------
    workers : int
        Worker processes for simulations.
    queue : int
        Simulations that may wait for a worker before the API answers 503.
    hosts : sequence of str
        Host names it answers to besides :data:`LOOPBACK_HOSTS` (the ``--host`` it listens on);
        a request with another ``Host`` header gets 400.
    """
    pool = SimulationPool(workers, queue)

    @asynccontextmanager
    async def lifespan(app: FastAPI) -> AsyncIterator[None]:
        pool.start()
        try:
            yield
        finally:
            pool.close()

    app = FastAPI(
        title="dathc web checker",
        version=__version__,
        description="Check a telescopic cylinder against the overspeed-descent constraint and simulate its "
        "erecting system. SI units in answers; diameters in requests are mm unless a unit is given.",
        docs_url=None,
        redoc_url=None,
        lifespan=lifespan,
    )
    app.state.pool = pool
    app.add_middleware(RequestBody, limit=limits.MAX_BODY)
    app.add_middleware(HostCheck, hosts=[*LOOPBACK_HOSTS, *hosts])
    _handlers(app)
    _routes(app, pool)
    _job_routes(app, pool)
    app.mount("/static", StaticFiles(packages=[("dathc.web", "static")]), name="static")
    return app


def _handlers(app: FastAPI) -> None:
    @app.exception_handler(RequestValidationError)
    async def invalid(request: Request, exc: RequestValidationError) -> JSONResponse:
        errors = [
            {"field": _field(e.get("loc", ()), e.get("type", "")), "message": _validation_message(e, request.url.path)}
            for e in exc.errors()
        ]
        first = errors[0] if errors else {"field": "body", "message": "body: invalid"}
        body = {"detail": first["message"], "field": first["field"], "key": None, "errors": errors}
        return JSONResponse(body, status_code=422)

    @app.exception_handler(InputError)
    async def bad_input(request: Request, exc: InputError) -> JSONResponse:
        return _problem(422, str(exc), exc.field, exc.key)

    @app.exception_handler(QueueFull)
    async def full(request: Request, exc: QueueFull) -> JSONResponse:
        return _problem(503, str(exc), None, **{"Retry-After": str(exc.retry_after)})

    @app.middleware("http")
    async def headers(request: Request, call_next: Callable[[Request], Awaitable[Response]]) -> Response:
        response = await call_next(request)
        response.headers.setdefault("Content-Security-Policy", _CSP)
        response.headers.setdefault("X-Content-Type-Options", "nosniff")
        return response


def _rig_of(req: RigRequest) -> Rig:
    """The validated rig of a request (:func:`dathc.web.inputs.build_rig`)."""
    return build_rig(req.load, req.diameters, req.system, req.t_end, requirements=req.requirements)


def _routes(app: FastAPI, pool: SimulationPool) -> None:
    @app.get("/", response_class=HTMLResponse, include_in_schema=False)
    async def page() -> HTMLResponse:
        return HTMLResponse(_page())

    @app.get("/vendor/plotly.min.js", include_in_schema=False)
    async def plotly_js() -> FileResponse:
        return FileResponse(_plotly_js(), media_type="text/javascript", headers={"Cache-Control": "max-age=86400"})

    @app.post("/api/check", response_model=CheckResponse, responses=_PROBLEMS, tags=["design"])
    async def check(req: CheckRequest) -> Any:
        """Check 2N diameters against the overspeed-descent constraint (``dathc check``)."""
        return check_payload(read_diameters(req.diameters))

    @app.get("/api/cases", response_model=list[Case], tags=["design"])
    async def cases() -> Any:
        """The twelve designs of the paper's Table 3, checked."""
        return cases_payload()

    @app.post("/api/rig", response_model=RigResponse, responses=_PROBLEMS, tags=["simulation"])
    def rig(req: RigRequest) -> Any:
        """Validate a rig; its load F against the beam angle and what a simulation would run."""
        return rig_payload(_rig_of(req))

    @app.post(
        "/api/simulate",
        status_code=202,
        response_model=JobStatus,
        responses={**_PROBLEMS, 503: {"model": Problem, "description": "the queue is full (see Retry-After)"}},
        tags=["simulation"],
    )
    def simulate(req: RigRequest) -> Any:
        """Queue a simulation of the rig; follow ``GET /api/jobs/{id}``."""
        job = pool.submit(_rig_of(req))
        url = f"/api/jobs/{job.id}"
        return JSONResponse(job.status_dict(), status_code=202, headers={"Location": url})

    @app.get("/api/health", tags=["server"])
    async def health() -> dict[str, Any]:
        """The server's version and its pool: workers, capacity, tasks waiting or running, jobs kept."""
        return {"status": "ok", "version": __version__, **pool.stats()}


def _job_routes(app: FastAPI, pool: SimulationPool) -> None:
    @app.get("/api/jobs/{job_id}", response_model=JobStatus, tags=["simulation"])
    async def job(job_id: str) -> Any:
        """A simulation's progress, and its result once done."""
        found = pool.job(job_id, reading=True)
        if found is None:
            kept = f"a result is kept {limits.RESULT_KEPT / 60:g} minutes after the job ends"
            return _problem(404, f"job: no such job ({kept}); simulate again", "job_id")
        status = json.dumps(found.status_dict())
        if found.status != "done" or found.answer is None:
            return Response(status, media_type="application/json")
        links = {name: f"/api/jobs/{found.id}/files/{name}" for name in ("system.toml", *DOWNLOADS)}
        tail = f', "downloads": {json.dumps(links)}, "result": '.encode()
        return Response(status.encode()[:-1] + tail + found.answer + b"}", media_type="application/json")

    @app.get("/api/jobs/{job_id}/files/{name}", tags=["simulation"])
    async def download(job_id: str, name: str) -> Response:
        """A file of a finished run: ``system.toml`` (resolved), ``timeseries.csv``, ``figure.png``, ``figure.svg``."""
        found = pool.job(job_id)
        if found is None:
            return _problem(404, "job: no such job", "job_id")
        if name != "system.toml" and name not in DOWNLOADS:
            return _problem(
                404, f"name: {name[:40]!r} is not a file of a run (system.toml, {', '.join(DOWNLOADS)})", "name"
            )
        if found.status != "done" or found.stored is None:
            return _problem(409, f"job: {found.status}, no files yet", "job_id")
        if name == "system.toml":
            content, media = found.stored["system_toml"].encode("utf-8"), "application/toml"
        else:
            content, media = await asyncio.wrap_future(pool.download(found, name)), DOWNLOADS[name]
        disposition = f'attachment; filename="{name}"'
        return Response(content, media_type=media, headers={"Content-Disposition": disposition})
