"""`make docs`: regenerate every README figure that describes the default dataset or study.

From a clean build of the current code: the embedded procedural dataset (built into the user
cache under its generator digest, so a changed generator builds anew), its statistics, and the
default study (`tog ablate` with no options) in a folder named by the code it ran, under
``build/docs/``. It writes

    docs/dataset_stats.md        the dataset table (identical on any machine)
    docs/task_agreement.png      the histogram of agreement between tasks
    docs/default_study_results.md, docs/ap_per_task.png, docs/ap_per_class.png
    docs/default_study_timing.md what took how long here (machine-dependent)

and replaces the README's blocks between ``<!-- BEGIN GENERATED: NAME -->`` and
``<!-- END GENERATED: NAME -->`` with them. A killed run resumes (the study skips finished runs).

    python scripts/make_docs.py [--check]

``--check`` regenerates nothing: it fails when the README's blocks differ from the files in docs/.
"""
from __future__ import annotations

import argparse
import hashlib
import os
import json
import platform
import re
import shutil
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"
README = ROOT / "README.md"
BLOCKS = {"dataset-stats": "dataset_stats.md", "default-study": "default_study_results.md",
          "default-study-timing": "default_study_timing.md"}

# The paper's statistics of the real TaskGrasp, printed beside ours for reference only.
PAPER = {"objects": "191 / 75 / 56", "grasps": "25 per object", "tasks_per_object": "about 7",
         "stage2": "about even", "kappa": "0.65 / 0.62", "agreement": "0.19 .. 0.93, 25 % below 0.5"}


def block_pattern(name: str) -> re.Pattern:
    return re.compile(rf"(<!-- BEGIN GENERATED: {re.escape(name)} -->\n)(.*?)(<!-- END GENERATED: {re.escape(name)} -->)",
                      re.S)


def replace_block(text: str, name: str, content: str) -> str:
    """``text`` with the generated block ``name`` holding ``content``; fails if the block is missing."""
    pat = block_pattern(name)
    if not pat.search(text):
        raise SystemExit(f"make_docs: README.md has no block {name!r} (<!-- BEGIN GENERATED: {name} --> ... END)")
    body = content if content.endswith("\n") else content + "\n"
    return pat.sub(lambda m: m.group(1) + body + m.group(3), text, count=1)


def read_block(text: str, name: str) -> str | None:
    m = block_pattern(name).search(text)
    return m.group(2) if m else None


STUDY_CODE = ("grasp", "kg", "ontologies")  # what decides a study's numbers (not the docs or scripts)


def code_key() -> str:
    """Names the code a study ran: the committed trees of the packages that decide its numbers,
    plus any uncommitted change to them."""
    try:
        head = "".join(subprocess.run(["git", "rev-parse", f"HEAD:{p}"], cwd=ROOT, capture_output=True, text=True,
                                      check=True).stdout for p in STUDY_CODE)
        diff = subprocess.run(["git", "diff", "HEAD", "--", *STUDY_CODE], cwd=ROOT, capture_output=True, text=True,
                              check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        return f"nogit-{time.time_ns()}"  # no reuse without a way to name the code
    return hashlib.sha256((head + diff).encode()).hexdigest()[:12]


def cpu_name() -> str:
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown CPU"


def dataset_table(s: dict, short: dict[str, int]) -> str:
    labels = s["stage2_labels"]
    pos = labels.get("1", 0)
    neg = sum(v for k, v in labels.items() if k != "1")  # the release writes unsuitable as -1 (0 in some files)
    ta = s["task_agreement"]
    short_txt = ", ".join(f"{n} {k}" for n, k in sorted(short.items()))
    grasps = f"{s['grasps']}" + (f" (fewer than 25 where the sampler found fewer: {short_txt})" if short else " (25 per object)")
    rows = [
        ("objects / classes / tasks with labels", f"{s['objects']} / {s['classes']} / {s['tasks_with_labels']}", PAPER["objects"]),
        ("annotated grasps", grasps, PAPER["grasps"]),
        ("suitable tasks per object", f"{s['valid_tasks_per_object']:.1f}", PAPER["tasks_per_object"]),
        ("Stage-2 labels (suitable / not)", f"{pos} / {neg} ({s['stage2_positive_share']:.0%} positive)", PAPER["stage2"]),
        ("Randolph's kappa, Stage 1 / Stage 2", f"{s['kappa_stage1']:.2f} / {s['kappa_stage2']:.2f}", PAPER["kappa"]),
        ("agreement between tasks per object (kappa)",
         f"{ta['min']:.2f} .. {ta['max']:.2f}, median {ta['median']:.2f}, {ta['share_below_0.5']:.0%} below 0.5",
         PAPER["agreement"]),
    ]
    out = ["| | procedural TaskGrasp | paper (real) |", "|---|---|---|"]
    out += [f"| {a} | {b} | {c} |" for a, b, c in rows]
    return "\n".join(out) + "\n"


def check() -> int:
    text = README.read_text(encoding="utf-8")
    bad = []
    for name, fname in BLOCKS.items():
        f = DOCS / fname
        block = read_block(text, name)
        if block is None or not f.is_file() or block.strip() != f.read_text(encoding="utf-8").strip():
            bad.append(name)
    if bad:
        print(f"make_docs: README blocks differ from docs/: {', '.join(bad)} (run `make docs`)", file=sys.stderr)
        return 1
    print("README blocks match docs/")
    return 0


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="only compare the README's blocks with docs/")
    ap.add_argument("--work", default=str(ROOT / "build" / "docs"), help="where the study runs (resumable)")
    args = ap.parse_args(argv)
    if args.check:
        return check()

    from grasp.data import procedural
    from grasp.data import stats as st
    from grasp.experiments.report import write_report
    from grasp.experiments.study import StudyConfig, run_study

    DOCS.mkdir(exist_ok=True)
    t0 = time.time()
    data = procedural.ensure(None, progress=True)
    t_data = time.time() - t0
    record = json.loads((data.root.parent / "synthetic" / "dataset.json").read_text())
    s = st.compute(data)
    st.histogram(s, DOCS / "task_agreement.png")
    (DOCS / "dataset_stats.md").write_text(dataset_table(s, record.get("grasps_per_object", {})), encoding="utf-8")

    study_dir = Path(args.work) / f"study-{record['generator_digest'][:12]}-{code_key()}"
    t1 = time.time()
    run_study(StudyConfig(), study_dir, progress=True, jobs=min(2, os.cpu_count() or 1))  # as `tog ablate` runs it
    t_study = time.time() - t1
    rep = write_report(study_dir)
    (DOCS / "default_study_results.md").write_text(rep["markdown"], encoding="utf-8")
    for chart in rep["charts"]:
        shutil.copy(chart, DOCS / Path(chart).name)
    # the times of the build and study that did the work, kept with the study so a rerun that finds
    # everything done still reports them
    record_file = study_dir / "make_docs_timing.json"
    timed = json.loads(record_file.read_text()) if record_file.is_file() else {}
    if t_data > 30 or "data_s" not in timed:
        timed["data_s"] = t_data
        if t_data <= 30:  # the dataset came from the cache: report the build of this digest that made it, if recorded
            earlier = [json.loads(p.read_text()) for p in sorted(Path(args.work).glob(
                f"study-{record['generator_digest'][:12]}-*/{record_file.name}"), key=lambda p: p.stat().st_mtime)]
            built = [e["data_s"] for e in earlier if e.get("data_s", 0) > 30]
            timed["data_s"] = built[-1] if built else t_data
    if t_study > 30 or "study_s" not in timed:
        timed["study_s"] = t_study
    record_file.write_text(json.dumps(timed))
    t_data, t_study = timed["data_s"], timed["study_s"]
    runs = [json.loads(p.read_text()) for p in sorted((study_dir / "runs").glob("*/metrics.json"))]
    train_s = sum(r["train"]["seconds"] for r in runs)
    timing = (
        "| what | time on the machine that ran `make docs` |\n|---|---|\n"
        f"| dataset build | {t_data / 60:.1f} min |\n"
        f"| default study, {len(runs)} runs, {min(2, os.cpu_count() or 1)} at a time | {t_study / 60:.1f} min |\n"
        f"| training time recorded by the runs | {train_s / 60:.1f} min |\n"
        f"\nMachine: {platform.machine()}, {cpu_name()}, "
        f"{os.cpu_count()} logical CPUs; dataset digest `{record['generator_digest'][:16]}`.\n"
    )
    (DOCS / "default_study_timing.md").write_text(timing, encoding="utf-8")

    text = README.read_text(encoding="utf-8")
    for name, fname in BLOCKS.items():
        text = replace_block(text, name, (DOCS / fname).read_text(encoding="utf-8"))
    from kg.files import atomic_write

    atomic_write(README, text)
    print(f"docs/ and README.md regenerated from {study_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
