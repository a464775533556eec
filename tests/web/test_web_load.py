"""The web checker under load (issues 13 and 18): 50 simulate requests at once from a bounded client, 200 at
once from 200 clients, and 40 clients that retry after each 503 as Retry-After says and look at their job only
every 8 s, against a real ``dathc serve``. Every request is answered (202 and then a result, or 503 with
Retry-After), no accepted job is lost before its client read it, memory stays bounded, nothing else fails;
then Ctrl-C stops the server cleanly. Latencies under load are a benchmark (benchmarks/bench_web.py), never
asserted here."""

from __future__ import annotations

import signal
import threading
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


def poll(client: Any, url: str, tries: int = 3) -> Any:
    """GET ``url``, again on a connection closed under it: a kept-alive connection the server closed
    after its idle time while this thread was starved of the CPU (an idempotent GET may be retried)."""
    for _ in range(tries - 1):
        try:
            return client.get(url)
        except (httpx.ReadError, httpx.RemoteProtocolError, httpx.WriteError):
            time.sleep(0.1)
    return client.get(url)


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
            job = poll(client, f"/api/jobs/{job_id}")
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
        assert all(int(a["retry_after"]) >= 1 and "try again in" in a["detail"] for a in refused), refused
        with httpx.Client(base_url=server.url) as client:
            health = client.get("/api/health").json()
            assert health["busy"] == 0 and health["capacity"] == 10  # none left behind
            assert client.post("/api/check", json={"diameters": [220, 180, 140, 125]}).status_code == 200
        print(f"\n{len(accepted)} of {REQUESTS} got a result, {len(refused)} were answered 503")
        status = stop(server, signal.SIGINT)
    assert status == 130, server.log()
    err = server.stderr.read_text()
    assert "Traceback" not in err and err.strip().endswith("dathc: interrupted"), err


def resident(pid: int) -> int:
    """Resident memory of a process and all its children [bytes] (0 when it is gone)."""
    import psutil

    try:
        procs = [psutil.Process(pid), *psutil.Process(pid).children(recursive=True)]
    except psutil.Error:
        return 0
    total = 0
    for p in procs:
        try:
            total += p.memory_info().rss
        except psutil.Error:
            pass
    return total


class PeakMemory:
    """The largest resident memory of a process tree, sampled every 0.2 s by a thread until ``stop()``."""

    def __init__(self, pid: int) -> None:
        self.peak, self._stop = 0, threading.Event()
        self._thread = threading.Thread(target=self._run, args=(pid,), daemon=True)
        self._thread.start()

    def _run(self, pid: int) -> None:
        while not self._stop.wait(0.2):
            self.peak = max(self.peak, resident(pid))

    def stop(self) -> int:
        self._stop.set()
        self._thread.join()
        return self.peak


@pytest.mark.slow
def test_two_hundred_simulations_at_once_are_each_answered_with_bounded_memory(tmp_path: Path) -> None:
    pytest.importorskip("psutil")
    n = 200
    with serve(tmp_path, "--workers", "2", "--queue", "8") as server:
        assert one_simulation(server.url, {"t_end": 1}, time.monotonic() + 120).get("job") == "done"
        memory = PeakMemory(server.proc.pid)
        gate = threading.Barrier(n)
        deadline = time.monotonic() + 180

        def at_once(body: dict[str, Any]) -> dict[str, Any]:
            gate.wait()
            return one_simulation(server.url, body, deadline)

        with ThreadPoolExecutor(n) as pool:
            answers = list(pool.map(at_once, bodies(n)))
        peak = memory.stop()
        assert {a["status"] for a in answers} <= {202, 503}, answers
        accepted = [a for a in answers if a["status"] == 202]
        assert accepted and all(a.get("job") == "done" for a in accepted), accepted
        with httpx.Client(base_url=server.url) as client:
            health = client.get("/api/health").json()
        assert health["busy"] == 0 and health["kept_bytes"] <= health["kept_bytes_max"], health
        assert peak < 3 * 1024**3, peak  # the server and its two workers: about 1 GB
        print(f"\n{len(accepted)} of {n} got a result, the rest 503; peak resident {peak / 1e6:.0f} MB")


@pytest.mark.slow
def test_clients_that_retry_and_poll_every_8_s_lose_no_result(tmp_path: Path) -> None:
    """The issue's lost results: 40 clients (the issue had 60) that retry after each 503 as Retry-After says
    and look at their job every 8 s; every accepted job is still there when its client comes back."""
    clients, every = 40, 8.0
    with serve(tmp_path, "--workers", "2", "--queue", "8") as server:
        deadline = time.monotonic() + 300

        def patient(body: dict[str, Any]) -> dict[str, Any]:
            with httpx.Client(base_url=server.url, timeout=30.0) as client:
                refused = 0
                while time.monotonic() < deadline:
                    r = client.post("/api/simulate", json=body)
                    if r.status_code != 503:
                        break
                    refused += 1
                    time.sleep(float(r.headers["Retry-After"]))
                assert r.status_code == 202, r.text
                while time.monotonic() < deadline:
                    time.sleep(every)
                    job = client.get(f"/api/jobs/{r.json()['id']}")
                    if job.status_code != 200 or job.json()["status"] in ("done", "failed"):
                        return {"poll": job.status_code, "job": job.json().get("status"), "refused": refused}
                return {"poll": None, "job": "unfinished", "refused": refused}

        with ThreadPoolExecutor(clients) as pool:
            answers = list(pool.map(patient, bodies(clients)))
        assert all(a["poll"] == 200 and a["job"] == "done" for a in answers), answers
        print(f"\n{clients} of {clients} results read; {sum(a['refused'] for a in answers)} answers 503 on the way")


def test_sigterm_stops_the_server_cleanly(tmp_path: Path) -> None:
    with serve(tmp_path, "--workers", "1") as server:
        with httpx.Client(base_url=server.url) as client:
            assert client.get("/api/health").json()["workers"] == 1
        assert stop(server, signal.SIGTERM) == 143
    assert "Traceback" not in server.stderr.read_text()
    assert list(tmp_path.iterdir()) == [tmp_path / "serve.err"]  # the server wrote nothing where it ran
