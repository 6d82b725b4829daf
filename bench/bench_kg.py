"""Knowledge-layer speed: cold start of `tog kg affords`, and query latency on every backend.

    python bench/bench_kg.py [-n 15] [-o results.json] [--cold-only]

Cold start (issue 15's target: <= 100 ms, <= 2x a hand-written pyoxigraph script): wall time of a
fresh `tog kg affords mug.n.04` process (the venv's console script; compiled records cache warm,
as after the first run), median of n runs, measured with hyperfine when it is installed, else in
a loop that interleaves the three commands (so a busy machine slows them alike): `tog`, a
hand-written pyoxigraph script (load the Turtle, ask the same SPARQL) and `python -c pass`. Also
which heavy modules the process imports (none of rdflib, networkx, torch, open3d is the target)
and the heaviest imports from `python -X importtime`.
Latency: median over n calls of affords / used_for / stats / a one-edge edit on each backend (the SPARQL one
against a real `oxigraph serve` on 127.0.0.1), in one process, after the first call.
"""
from __future__ import annotations

import argparse
import json
import os
import platform
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

HEAVY = ("rdflib", "networkx", "torch", "open3d", "sentence_transformers", "pyoxigraph", "sklearn")
PYOXIGRAPH_SCRIPT = (
    "import pyoxigraph as ox\n"
    "s = ox.Store()\n"
    "s.load(path={ttl!r}, format=ox.RdfFormat.TURTLE)\n"
    "q = 'SELECT ?t WHERE {{ <https://w3id.org/tog/synset/mug.n.04> <https://w3id.org/tog/vocab#usedFor> ?t }}'\n"
    "print(', '.join(sorted(r[0].value.rsplit('/', 1)[1] for r in s.query(q))))\n"
)


def machine() -> str:
    return f"{platform.node()} {platform.machine()} {os.cpu_count()} cores, Python {platform.python_version()}"


def tog_command() -> list[str]:
    exe = Path(sys.executable).with_name("tog")
    return [str(exe)] if exe.is_file() else [sys.executable, "-m", "cli.main"]


def _hyperfine(cmds: dict[str, list[str]], n: int) -> dict[str, float]:
    exe = shutil.which("hyperfine")
    with tempfile.TemporaryDirectory() as d:
        out = Path(d) / "h.json"
        args = [exe, "-N", "--warmup", "2", "--runs", str(n), "--export-json", str(out)]
        for name, cmd in cmds.items():
            args += ["-n", name, subprocess.list2cmdline(cmd)]
        subprocess.run(args, check=True, capture_output=True, cwd=ROOT)
        res = json.loads(out.read_text())["results"]
    return {r["command"]: statistics.median(r["times"]) for r in res}


def _loop(cmds: dict[str, list[str]], n: int) -> dict[str, float]:
    times: dict[str, list[float]] = {k: [] for k in cmds}
    for _ in range(n):
        for name, cmd in cmds.items():  # interleaved: load on the machine hits every command alike
            t = time.perf_counter()
            subprocess.run(cmd, stdout=subprocess.DEVNULL, check=True, cwd=ROOT)
            times[name].append(time.perf_counter() - t)
    return {k: statistics.median(v) for k, v in times.items()}


def cold_start(n: int) -> dict:
    from ontologies import SHIPPED

    tog = tog_command() + ["kg", "affords", "mug.n.04"]
    cmds = {"tog kg affords mug.n.04": tog,
            "pyoxigraph script": [sys.executable, "-c", PYOXIGRAPH_SCRIPT.format(ttl=str(SHIPPED))],
            "python -c pass": [sys.executable, "-c", "pass"]}
    for cmd in cmds.values():  # warm the records cache and the OS file cache
        subprocess.run(cmd, capture_output=True, check=True, cwd=ROOT)
    tool = "hyperfine" if shutil.which("hyperfine") else "loop"
    med = _hyperfine(cmds, n) if tool == "hyperfine" else _loop(cmds, n)
    probe = ("import sys; from cli.main import main\ntry:\n    main(['kg', 'affords', 'mug.n.04'])\n"
             "except SystemExit:\n    pass\n"
             f"print(sorted({{m.split('.')[0] for m in sys.modules}} & set({HEAVY!r})))")
    r = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, cwd=ROOT)
    imported = r.stdout.strip().splitlines()[-1]
    r = subprocess.run([sys.executable, "-X", "importtime", "-m", "cli.main", "kg", "affords", "mug.n.04"],
                       capture_output=True, text=True, cwd=ROOT)
    top = []
    for line in r.stderr.splitlines():
        parts = line.split("|")
        if len(parts) == 3 and parts[1].strip().isdigit() and not parts[2].startswith("  "):
            top.append((int(parts[1]), parts[2].strip()))
    top.sort(reverse=True)
    return {"tool": tool, "runs": n, "median_s": med["tog kg affords mug.n.04"],
            "pyoxigraph_script_s": med["pyoxigraph script"], "python_startup_s": med["python -c pass"],
            "heavy_modules_imported": imported, "top_imports_us": top[:8]}


def _edit_cycle():
    """Endless one-edge changes: add a user Used-For edge knife.n.01 -> drink, then remove it."""
    from kg.records import ChangeSet, Edge

    edge = Edge("knife.n.01", "used_for", "drink", "user")
    while True:
        yield ChangeSet(add_edges=[edge])
        yield ChangeSet(remove_edges=[edge])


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
                edits = _edit_cycle()
                for label, fn in {
                    "open+load": lambda: (g._invalidate(), g.data()),
                    "affords": lambda: g.affords("mug.n.04"),
                    "affords (inherited)": lambda: g.affords("vessel.n.03"),
                    "used_for": lambda: g.used_for("scoop"),
                    "stats": lambda: g.stats("tasks+wordnet"),
                    "edit (link/unlink)": lambda: g.apply(next(edits)),
                }.items():
                    if label.startswith("edit") and not g.backend.writable:
                        continue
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
    ap.add_argument("--cold-only", action="store_true", help="only the cold-start measurement")
    args = ap.parse_args()
    res = {"machine": machine(), "cold_start": cold_start(args.n)}
    cs = res["cold_start"]
    print(f"machine: {res['machine']}")
    print(f"`tog kg affords mug.n.04` cold wall time ({cs['tool']}, {cs['runs']} runs): median "
          f"{cs['median_s'] * 1000:.0f} ms; hand-written pyoxigraph script {cs['pyoxigraph_script_s'] * 1000:.0f} ms "
          f"(ratio {cs['median_s'] / cs['pyoxigraph_script_s']:.2f}); bare python start "
          f"{cs['python_startup_s'] * 1000:.0f} ms")
    print(f"heavy modules imported by the query: {cs['heavy_modules_imported']}")
    print("heaviest imports (self+children, us): " + ", ".join(f"{m} {t}" for t, m in cs["top_imports_us"][:6]))
    if not args.cold_only:
        res["latency_ms"] = latency(args.n)
        print("\n| backend | open+load | affords | affords (inherited) | used_for | stats | edit (link/unlink) |")
        print("|---|---|---|---|---|---|---|")
        cols = ("open+load", "affords", "affords (inherited)", "used_for", "stats", "edit (link/unlink)")
        for name, row in res["latency_ms"].items():
            print(f"| {name} | " + " | ".join(f"{row[k]:.2f} ms" if k in row else "-" for k in cols) + " |")
    if args.out:
        Path(args.out).write_text(json.dumps(res, indent=2))


if __name__ == "__main__":
    main()
