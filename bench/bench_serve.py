"""Service speed on loopback: `tog serve` affords req/s and latency at 1/16/64 clients, edits/s, and the
same question asked of `oxigraph serve` as SPARQL over HTTP on the same store.

    python bench/bench_serve.py [--requests 20000] [--edits 200] [-o results.json]

Every loop is bounded (a fixed number of requests, split over the clients), runs on 127.0.0.1 only,
and the load generator shares the machine with the server (it is included in the figures). The
load generator is an asyncio HTTP/1.1 client, one kept-alive connection per client, one request in
flight per connection; latency is from writing a request to reading its last byte. Each client count
runs 3 times; the table shows the run with the median req/s (all three are in the JSON).

- affords: ``GET /v1/affords/mug.n.04`` on ``tog --kg oxigraph:DIR serve`` (answered from the
  service's per-version cache after the first request), and ``GET /query`` with the equivalent
  SPARQL (the Used-For edges of mug.n.04 with their source) on ``oxigraph serve --location DIR``,
  which evaluates the query each time;
- edits: ``POST /v1/edits`` with one ``link`` or ``unlink`` each, from 1 and 8 writers at once (the
  service commits the waiting requests together, one transaction per group).
"""
from __future__ import annotations

import argparse
import asyncio
import json
import os
import platform
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

CLIENTS = (1, 16, 64)


def machine() -> str:
    return f"{platform.node()} {platform.machine()} {os.cpu_count()} cores, Python {platform.python_version()}"


# ---------------------------------------------------------------------------- load generator
async def _read_response(reader) -> tuple[int, bytes]:
    head = await reader.readuntil(b"\r\n\r\n")
    lines = head.split(b"\r\n")
    status = int(lines[0].split()[1])
    length, chunked = None, False
    for line in lines[1:]:
        name, _, value = line.partition(b":")
        name = name.strip().lower()
        if name == b"content-length":
            length = int(value)
        elif name == b"transfer-encoding" and b"chunked" in value.lower():
            chunked = True
    if chunked:
        body = bytearray()
        while True:
            size = int((await reader.readuntil(b"\r\n")).split(b";")[0], 16)
            if size == 0:
                await reader.readuntil(b"\r\n")
                break
            body += await reader.readexactly(size)
            await reader.readexactly(2)
        return status, bytes(body)
    return status, await reader.readexactly(length or 0)


async def _client(host: str, port: int, requests: list[bytes], latencies: list[float], statuses: dict) -> None:
    reader, writer = await asyncio.open_connection(host, port)
    try:
        for req in requests:
            t = time.perf_counter()
            writer.write(req)
            status, _ = await _read_response(reader)
            latencies.append(time.perf_counter() - t)
            statuses[status] = statuses.get(status, 0) + 1
    finally:
        writer.close()


async def _load(host: str, port: int, per_client: list[list[bytes]]) -> dict:
    latencies: list[float] = []
    statuses: dict = {}
    t = time.perf_counter()
    await asyncio.gather(*(_client(host, port, reqs, latencies, statuses) for reqs in per_client))
    wall = time.perf_counter() - t
    lat = sorted(latencies)
    return {"requests": len(lat), "clients": len(per_client), "wall_s": wall, "req_per_s": len(lat) / wall,
            "p50_ms": 1000 * lat[len(lat) // 2], "p99_ms": 1000 * lat[min(len(lat) - 1, int(len(lat) * 0.99))],
            "statuses": statuses}


def load(host: str, port: int, per_client: list[list[bytes]]) -> dict:
    try:
        import uvloop

        return uvloop.run(_load(host, port, per_client))
    except ImportError:
        return asyncio.run(_load(host, port, per_client))


def get(host: str, port: int, target: str, accept: str = "application/json") -> bytes:
    return (f"GET {target} HTTP/1.1\r\nHost: {host}:{port}\r\nAccept: {accept}\r\n\r\n").encode()


def post(host: str, port: int, target: str, body: bytes, headers: dict) -> bytes:
    extra = "".join(f"{k}: {v}\r\n" for k, v in headers.items())
    return (f"POST {target} HTTP/1.1\r\nHost: {host}:{port}\r\nContent-Length: {len(body)}\r\n{extra}\r\n").encode() + body


def cpu_s(pid: int) -> float:
    """User + system CPU seconds of a process so far (Linux /proc)."""
    fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


REPEAT = 3


def sweep(host: str, port: int, request: bytes, total: int, pid: int) -> list[dict]:
    """Warm up, then ``total`` requests at each client count, :data:`REPEAT` times; the run with the
    median req/s is kept (with the server's and the generator's CPU time per request)."""
    rows = []
    load(host, port, [[request] * 200])  # warm-up (and the first, uncached answer)
    for c in CLIENTS:
        n = max(total // c, 1)
        runs = []
        for _ in range(REPEAT):
            server0, gen0 = cpu_s(pid), time.process_time()
            r = load(host, port, [[request] * n for _ in range(c)])
            r["server_cpu_us_per_req"] = (cpu_s(pid) - server0) / r["requests"] * 1e6
            r["loadgen_cpu_us_per_req"] = (time.process_time() - gen0) / r["requests"] * 1e6
            runs.append(r)
        runs.sort(key=lambda r: r["req_per_s"])
        median = runs[len(runs) // 2]
        median["req_per_s_runs"] = [round(r["req_per_s"]) for r in runs]
        rows.append(median)
    return rows


# ---------------------------------------------------------------------------- the two servers
def affords_sparql() -> str:
    from kg import vocab as V

    return (f"SELECT ?task ?source WHERE {{ GRAPH ?g {{ ?e <{V.RDF_TYPE}> <{V.EDGE_CLASS}> ; "
            f"<{V.P_HEAD}> <{V.node_iri('mug.n.04', 'class')}> ; <{V.P_RELATION}> <{V.RELATIONS['used_for']}> ; "
            f"<{V.P_TAIL}> ?task ; <{V.P_SOURCE}> ?source }} }} ORDER BY ?task")


def bench_tog(store: Path, total: int, edits: int, tmp: Path) -> dict:
    from tests.service.helpers import TogServer

    server = TogServer(f"oxigraph:{store}", token_dir=tmp)
    try:
        host, port = server.host, server.port
        t = time.perf_counter()
        status, _, _ = server.request("GET", "/v1/affords/vessel.n.03")  # an inherited answer, computed once
        first_ms = (time.perf_counter() - t) * 1000
        assert status == 200
        rows = sweep(host, port, get(host, port, "/v1/affords/mug.n.04"), total, server.proc.pid)
        _, doc = server.get_json("/v1/nodes/mug.n.04")
        edit_rows = []
        for writers in (1, 8):
            classes = ["knife.n.01", "spoon.n.01", "ladle.n.01", "spatula.n.01", "fork.n.01", "whisk.n.01",
                       "tongs.n.01", "trowel.n.01"][:writers]
            per_client = []
            for cls in classes:
                reqs = []
                for i in range(max(edits // writers, 2) // 2):
                    for op in ("link", "unlink"):
                        body = json.dumps([{"op": op, "head": cls, "task": "drink"}]).encode()
                        reqs.append(post(host, port, "/v1/edits", body, {
                            "Content-Type": "application/json", "Authorization": f"Bearer {server.token}"}))
                per_client.append(reqs)
            r = load(host, port, per_client)
            r["edits_per_s"] = r.pop("req_per_s")
            edit_rows.append(r)
        _, health = server.get_json("/healthz")
        return {"affords": rows, "first_inherited_ms": first_ms, "edits": edit_rows, "commits": health["commits"],
                "mug_tasks": doc.get("tasks")}
    finally:
        server.stop()


def bench_oxigraph(store: Path, total: int) -> dict:
    from tests.helpers import free_port

    exe = shutil.which("oxigraph") or str(Path(sys.executable).with_name("oxigraph"))
    port = free_port()
    proc = subprocess.Popen([exe, "serve", "--location", str(store), "--bind", f"127.0.0.1:{port}"],
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        import urllib.request

        q = urllib.parse.quote(affords_sparql())
        target = f"/query?query={q}"
        deadline = time.monotonic() + 60
        while True:  # readiness: poll until it answers (bounded)
            try:
                urllib.request.urlopen(f"http://127.0.0.1:{port}{target}", timeout=2).read()
                break
            except OSError:
                if proc.poll() is not None or time.monotonic() > deadline:
                    raise RuntimeError("oxigraph serve did not start")
                time.sleep(0.05)
        rows = sweep("127.0.0.1", port, get("127.0.0.1", port, target, "application/sparql-results+json"), total, proc.pid)
        return {"affords": rows}
    finally:
        proc.terminate()
        proc.wait(timeout=30)


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--requests", type=int, default=20000, help="affords requests per client count")
    ap.add_argument("--edits", type=int, default=200, help="edit requests per writer count")
    ap.add_argument("-o", "--out")
    args = ap.parse_args()
    import kg

    with tempfile.TemporaryDirectory(prefix="bench-serve-") as d:
        tmp = Path(d)
        store = tmp / "store"
        g = kg.open(f"oxigraph:{store}", create=True)
        g.replace(kg.open().data())
        g.close()
        tog = bench_tog(store, args.requests, args.edits, tmp)
        oxi = bench_oxigraph(store, max(args.requests // 4, 1000))
    res = {"machine": machine(), "tog_serve": tog, "oxigraph_serve": oxi}
    print(f"machine: {res['machine']} (loopback; the load generator shares the cores)")
    print(f"first answer of an inherited affords (computed, then cached): {tog['first_inherited_ms']:.1f} ms")
    print("\n| affords mug.n.04 | clients | req/s | p50 | p99 | server CPU/req | load-generator CPU/req |")
    print("|---|---|---|---|---|---|---|")
    for name, rows in (("tog serve (GET /v1/affords)", tog["affords"]), ("oxigraph serve (SPARQL GET /query)", oxi["affords"])):
        for r in rows:
            print(f"| {name} | {r['clients']} | {r['req_per_s']:,.0f} | {r['p50_ms']:.2f} ms | {r['p99_ms']:.2f} ms | "
                  f"{r['server_cpu_us_per_req']:.0f} us | {r['loadgen_cpu_us_per_req']:.0f} us |")
    print("\n| edits (POST /v1/edits, one link/unlink each) | writers | edits/s | p50 | p99 |")
    print("|---|---|---|---|---|")
    for r in tog["edits"]:
        print(f"| tog serve over oxigraph:DIR | {r['clients']} | {r['edits_per_s']:,.1f} | {r['p50_ms']:.1f} ms | {r['p99_ms']:.1f} ms |")
    print(f"commits: {tog['commits']} for {sum(r['requests'] for r in tog['edits'])} edit requests")
    print("(req/s of the 3 runs per row: " + "; ".join(
        f"{n} x{r['clients']}: {r['req_per_s_runs']}" for n, rows in (("tog", tog["affords"]), ("oxigraph", oxi["affords"]))
        for r in rows) + ")")
    bad = {k: v for rows in (tog["affords"], oxi["affords"], tog["edits"]) for r in rows for k, v in r["statuses"].items() if k != 200}
    if bad:
        print(f"non-200 answers: {bad}")
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
