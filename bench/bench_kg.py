"""Knowledge-layer speed: cold start of `tog kg affords`, and query latency on every backend.

    python bench/bench_kg.py [-n 15] [-o results.json]

Cold start: wall time of a fresh `tog kg affords mug.n.04` process (parsed-ontology cache warm,
as after the first run), median of n runs, plus the heaviest imports from `python -X importtime`.
Latency: median over n calls of affords / used_for / stats on each backend (the SPARQL one
against a real `oxigraph serve` on 127.0.0.1), in one process, after the first call.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def machine() -> str:
    return f"{platform.node()} {platform.machine()} {os.cpu_count()} cores, Python {platform.python_version()}"


def cold_start(n: int) -> dict:
    tog = [sys.executable, "-m", "cli.main", "kg", "affords", "mug.n.04"]
    subprocess.run(tog, capture_output=True, check=True, cwd=ROOT)  # warm the parsed-ontology cache
    times = []
    for _ in range(n):
        t = time.perf_counter()
        subprocess.run(tog, capture_output=True, check=True, cwd=ROOT)
        times.append(time.perf_counter() - t)
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "cli.main", "kg", "affords", "mug.n.04"],
                       capture_output=True, text=True, cwd=ROOT)
    top = []
    for line in r.stderr.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[1].strip().isdigit() and not parts[2].startswith("  "):
            top.append((int(parts[1]), parts[2].strip()))
    top.sort(reverse=True)
    heavy = [m for _, m in top if m.split(".")[0] in ("torch", "open3d", "sentence_transformers")]
    baseline = []
    for _ in range(n):
        t = time.perf_counter()
        subprocess.run([sys.executable, "-c", "pass"], check=True)
        baseline.append(time.perf_counter() - t)
    return {"median_s": statistics.median(times), "python_startup_s": statistics.median(baseline),
            "top_imports_us": top[:8], "torch_or_open3d_imported": heavy}


def latency(n: int) -> dict:
    import kg
    from kg.cache import read_ontology
    from ontologies import SHIPPED
    from tests.helpers import OxigraphServer

    data = read_ontology(SHIPPED)
    out = {}
    with tempfile.TemporaryDirectory() as d:
        server = OxigraphServer(Path(d) / "server")
        try:
            specs = {"networkx": None, "rdflib": "rdflib", "oxigraph": f"oxigraph:{d}/store", "sparql": server.url}
            for name, spec in specs.items():
                g = kg.open(spec, create=True)
                if name in ("oxigraph", "sparql"):
                    g.replace(data)
                row = {}
                for label, fn in {
                    "open+load": lambda: (g._invalidate(), g.data()),
                    "affords": lambda: g.affords("mug.n.04"),
                    "affords (inherited)": lambda: g.affords("vessel.n.03"),
                    "used_for": lambda: g.used_for("scoop"),
                    "stats": lambda: g.stats("tasks+wordnet"),
                }.items():
                    fn()
                    ts = []
                    for _ in range(n):
                        t = time.perf_counter()
                        fn()
                        ts.append(time.perf_counter() - t)
                    row[label] = statistics.median(ts) * 1000
                out[name] = row
                g.close()
        finally:
            server.stop()
    return out


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("-n", type=int, default=15)
    ap.add_argument("-o", "--out")
    args = ap.parse_args()
    res = {"machine": machine(), "cold_start": cold_start(args.n), "latency_ms": latency(args.n)}
    cs = res["cold_start"]
    print(f"machine: {res['machine']}")
    print(f"`tog kg affords mug.n.04` cold wall time: median {cs['median_s'] * 1000:.0f} ms "
          f"(bare python start {cs['python_startup_s'] * 1000:.0f} ms); torch/open3d imported: {cs['torch_or_open3d_imported'] or 'none'}")
    print("heaviest imports (self+children, us): " + ", ".join(f"{m} {t}" for t, m in cs["top_imports_us"][:6]))
    print("\n| backend | open+load | affords | affords (inherited) | used_for | stats |")
    print("|---|---|---|---|---|---|")
    for name, row in res["latency_ms"].items():
        print(f"| {name} | " + " | ".join(f"{v:.2f} ms" for v in row.values()) + " |")
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
