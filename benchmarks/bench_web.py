"""Benchmark: the web checker under load, and the README's screenshot of the page.

Starts a real ``dathc serve --workers 2`` on 127.0.0.1 (a free port), waits for its workers, then:

1. idle: ``--checks`` sequential ``POST /api/check`` requests (the paper's twelve designs in turn);
2. load: 50 ``POST /api/simulate`` requests at once from 25 client threads (the paper's designs under
   the four loads, 100 s each, every accepted job followed to its end), while one more thread sends
   ``POST /api/check`` requests back to back; reported: how many of the 50 got a result and how many
   a 503, the time until every answer was in, and the p50/p95/p99/max latency and requests/s of
   ``/api/check`` meanwhile (the goal of issue 13: p95 under 200 ms);
3. retry: the same 50 requests, each client waiting as ``Retry-After`` says until it is accepted:
   the time until all 50 have results and the submissions accepted per second;
4. burst: 200 ``POST /api/simulate`` at once from 200 threads (issue 18): each answered with a
   result or a 503; p50/p99 of the answers to the POST.

Throughout, the peak resident memory of the server and its workers is sampled and reported.

With a Chromium on PATH it then takes the README's screenshot (``--screenshot``, default
``docs/img/web-checker.png``; ``--screenshot ''`` skips it): Table 3 case 1 under load F1, simulated,
the drawing at the onset of the overspeed descent.

Run: ``.venv/bin/python benchmarks/bench_web.py [--checks 200] [--screenshot PATH]``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import tempfile
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "tests"), str(ROOT / "tests" / "web")]  # webtools, test_web_load

import httpx2 as httpx  # noqa: E402
from test_web_load import PeakMemory, bodies, one_simulation  # noqa: E402

from webtools import chromium, serve  # noqa: E402

REQUESTS, CLIENTS = 50, 25


def designs() -> list[list[float]]:
    from dathc.model.tables import cases

    return [[round(d * 1e3, 6) for d in (c.d1, c.d2, c.d3, c.d4)] for c in cases().values()]


def check_latencies(base: str, stop: threading.Event, count: int | None = None) -> list[float]:
    """Latencies [s] of back-to-back ``POST /api/check`` requests, until ``stop`` (or ``count`` of them)."""
    out: list[float] = []
    ds = designs()
    with httpx.Client(base_url=base, timeout=30.0) as client:
        while not stop.is_set() and (count is None or len(out) < count):
            start = time.perf_counter()
            r = client.post("/api/check", json={"diameters": ds[len(out) % len(ds)]})
            out.append(time.perf_counter() - start)
            assert r.status_code == 200, r.text
    return out


def percentiles(xs: list[float], elapsed: float | None = None) -> str:
    q = statistics.quantiles(xs, n=100, method="inclusive")
    rate = f", {len(xs) / elapsed:.1f} requests/s" if elapsed else ""
    return (
        f"p50 {q[49] * 1e3:.1f} ms, p95 {q[94] * 1e3:.1f} ms, p99 {q[98] * 1e3:.1f} ms, max {max(xs) * 1e3:.1f} ms "
        f"({len(xs)} requests{rate})"
    )


def timed_post(base: str, body: dict[str, Any]) -> tuple[int, float]:
    """One ``POST /api/simulate``: its status and how long its answer took [s]."""
    with httpx.Client(base_url=base, timeout=60.0) as client:
        start = time.perf_counter()
        r = client.post("/api/simulate", json=body)
        return r.status_code, time.perf_counter() - start


def with_retries(base: str, body: dict[str, Any], deadline: float) -> tuple[dict[str, Any], int]:
    """``one_simulation`` again after each 503, as Retry-After says; the answer and the 503s it took."""
    refused = 0
    while True:
        answer = one_simulation(base, body, deadline)
        if answer["status"] != 503 or time.monotonic() > deadline:
            return answer, refused
        refused += 1
        time.sleep(float(answer["retry_after"]))


def load(base: str) -> None:
    stop = threading.Event()
    latencies: list[float] = []
    checker = threading.Thread(target=lambda: latencies.extend(check_latencies(base, stop)))
    work = [{**b, "t_end": 100} for b in bodies(REQUESTS)]
    start = time.perf_counter()
    checker.start()
    with ThreadPoolExecutor(CLIENTS) as pool:
        answers = list(pool.map(lambda b: one_simulation(base, b, time.monotonic() + 300), work))
    elapsed = time.perf_counter() - start
    stop.set()
    checker.join()
    done = sum(1 for a in answers if a.get("job") == "done")
    refused = sum(1 for a in answers if a["status"] == 503)
    other = len(answers) - done - refused
    print(f"load: {REQUESTS} simulate requests at once ({CLIENTS} client threads), every answer in {elapsed:.2f} s")
    print(f"  {done} got a result, {refused} were answered 503 (Retry-After), {other} anything else")
    print(f"  /api/check meanwhile: {percentiles(latencies, elapsed)}")
    start = time.perf_counter()
    with ThreadPoolExecutor(CLIENTS) as pool:
        retried = list(pool.map(lambda b: with_retries(base, b, time.monotonic() + 600), work))
    elapsed = time.perf_counter() - start
    ok = sum(1 for a, _ in retried if a.get("job") == "done")
    tries = sum(n for _, n in retried)
    print(
        f"retry: every client retrying after Retry-After: {ok} of {REQUESTS} results in {elapsed:.2f} s ({tries} 503s, "
        f"{ok / elapsed:.1f} accepted submissions/s)"
    )


def burst(base: str, n: int = 200) -> None:
    gate = threading.Barrier(n)

    def at_once(body: dict[str, Any]) -> tuple[int, float]:
        gate.wait()
        return timed_post(base, body)

    start = time.perf_counter()
    with ThreadPoolExecutor(n) as pool:
        answers = list(pool.map(at_once, bodies(n)))
    elapsed = time.perf_counter() - start
    statuses = [s for s, _ in answers]
    ok, busy = statuses.count(202), statuses.count(503)
    print(
        f"burst: {n} POST /api/simulate at once: {ok} accepted, {busy} answered 503, {n - ok - busy} anything else; "
        f"{percentiles([t for _, t in answers], elapsed)}"
    )
    time.sleep(5)  # let the accepted ones finish before the next part


def screenshot(base: str, path: Path) -> None:
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=chromium(), headless=True, args=["--no-sandbox"])
        page = browser.new_page(viewport={"width": 1280, "height": 900})
        page.goto(f"{base}/?n=2&d=220,180,140,125&load=F1&run=1")
        page.wait_for_selector("#sim-result:not([hidden])", timeout=60_000)
        page.wait_for_timeout(500)
        path.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(path), full_page=True)
        browser.close()
    print(f"screenshot: {path}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--checks", type=int, default=200, help="sequential /api/check requests when idle")
    ap.add_argument("--screenshot", default=str(ROOT / "docs" / "img" / "web-checker.png"), help="PNG ('' skips)")
    args = ap.parse_args()
    print(f"machine: {platform.machine()}, {os.cpu_count()} cores, Python {platform.python_version()}")
    with tempfile.TemporaryDirectory() as tmp, serve(Path(tmp), "--workers", "2", "--queue", "8") as server:
        first = one_simulation(server.url, {"t_end": 1}, time.monotonic() + 120)  # waits for the workers
        assert first.get("job") == "done", first
        idle = check_latencies(server.url, threading.Event(), args.checks)
        print(f"idle: /api/check {percentiles(idle)}")
        memory = PeakMemory(server.proc.pid)
        load(server.url)
        burst(server.url)
        print(f"memory: peak resident of the server and its workers {memory.stop() / 1e6:.0f} MB")
        if args.screenshot and chromium():
            screenshot(server.url, Path(args.screenshot))
        elif args.screenshot:
            print("screenshot: skipped, no chromium on PATH (apt-get install chromium)")


if __name__ == "__main__":
    main()
