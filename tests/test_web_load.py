"""The web checker under load (issue 13): 50 simulate requests at once from a bounded client against a real
``dathc serve``. Every request is answered (202 and then a result, or 503 with Retry-After), none is lost,
nothing else fails; then Ctrl-C stops the server cleanly. The latency of /api/check under this load is a
benchmark (benchmarks/bench_web.py), never asserted here."""

from __future__ import annotations

import signal
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

import pytest

from webtools import serve, stop

httpx = pytest.importorskip("httpx2")

REQUESTS = 50
CLIENTS = 25
"""Threads of the client: at most this many requests in flight at once."""


def one_simulation(base: str, body: dict[str, Any], deadline: float) -> dict[str, Any]:
    """POST /api/simulate and, when accepted, follow the job to its end; what the server answered."""
    with httpx.Client(base_url=base, timeout=30.0) as client:
        r = client.post("/api/simulate", json=body)
        out: dict[str, Any] = {"status": r.status_code, "retry_after": r.headers.get("Retry-After")}
        if r.status_code != 202:
            out["detail"] = r.json().get("detail")
            return out
        job_id = r.json()["id"]
        while time.monotonic() < deadline:
            job = client.get(f"/api/jobs/{job_id}")
            out["poll"] = job.status_code
            if job.status_code != 200:
                return out
            state = job.json()
            if state["status"] in ("done", "failed"):
                out["job"] = state["status"]
                out["error"] = state.get("error")
                out["samples"] = state.get("result", {}).get("samples")
                return out
            time.sleep(0.05)
        out["job"] = "unfinished"
        return out


def bodies(n: int) -> list[dict[str, Any]]:
    """``n`` different rigs: the paper's twelve designs under the four loads, 20 s each."""
    from dathc.model.tables import LOAD_NAMES, cases

    designs = [[round(d * 1e3, 6) for d in (c.d1, c.d2, c.d3, c.d4)] for c in cases().values()]
    return [
        {"diameters": designs[i % len(designs)], "load": LOAD_NAMES[i % len(LOAD_NAMES)], "t_end": 20} for i in range(n)
    ]


def test_fifty_concurrent_simulations_are_all_answered(tmp_path: Path) -> None:
    with serve(tmp_path, "--workers", "2", "--queue", "8") as server:
        deadline = time.monotonic() + 120
        with ThreadPoolExecutor(CLIENTS) as pool:
            answers = list(pool.map(lambda b: one_simulation(server.url, b, deadline), bodies(REQUESTS)))
        assert len(answers) == REQUESTS
        statuses = [a["status"] for a in answers]
        assert set(statuses) <= {202, 503}, (answers, server.log())
        accepted = [a for a in answers if a["status"] == 202]
        refused = [a for a in answers if a["status"] == 503]
        assert accepted, "no request was accepted"
        assert all(a.get("job") == "done" and a["samples"] == 2001 for a in accepted), accepted
        assert all(int(a["retry_after"]) >= 1 and "queue is full" in a["detail"] for a in refused), refused
        with httpx.Client(base_url=server.url) as client:
            health = client.get("/api/health").json()
            assert health["busy"] == 0 and health["capacity"] == 10  # none left behind
            assert client.post("/api/check", json={"diameters": [220, 180, 140, 125]}).status_code == 200
        print(f"\n{len(accepted)} of {REQUESTS} got a result, {len(refused)} were answered 503")
        status = stop(server, signal.SIGINT)
    assert status == 130, server.log()
    err = server.stderr.read_text()
    assert "Traceback" not in err and err.strip().endswith("dathc: interrupted"), err


def test_sigterm_stops_the_server_cleanly(tmp_path: Path) -> None:
    with serve(tmp_path, "--workers", "1") as server:
        with httpx.Client(base_url=server.url) as client:
            assert client.get("/api/health").json()["workers"] == 1
        assert stop(server, signal.SIGTERM) == 143
    assert "Traceback" not in server.stderr.read_text()
    assert list(tmp_path.iterdir()) == [tmp_path / "serve.err"]  # the server wrote nothing where it ran
