"""The paper's tables and charts from a study's results (Markdown, CSV, JSON, PNG).

Table 2 layout: one block per held-out setting, rows = models, columns = instance / class /
task mAP, the held-out metric marked with ``*``, then the two discrimination AUCs
(:mod:`grasp.experiments.discrimination`: within-task grasp AUC, same-grasp task AUC) with 95 %
bootstrap CIs over objects. Table 3 layout: rows = graph variants of
GCNGrasp with node and edge counts, columns = held-out task / class / instance.
Every number is labelled with the data it was measured on; the paper's numbers (real TaskGrasp)
are printed beside, never mixed in.
"""
from __future__ import annotations

import csv
import io
import json
from pathlib import Path

from grasp.experiments.discrimination import METRICS
from grasp.experiments.metrics import LEVELS
from grasp.model.registry import MODELS, table_order
from kg.files import atomic_write

SPLIT_NAMES = {"instance": "held-out instance", "class": "held-out class", "task": "held-out task",
               "grasp": "held-out grasp"}

# The paper, Table 2 (real TaskGrasp): setting -> model -> (instance, class, task) mAP (a model the
# paper lacks has no entry and prints "-")
PAPER_TABLE2 = {
    "instance": {"random": (59.75, 60.28, 54.76), "sgn": (78.51, 75.08, 68.8), "sgn-we": (79.74, 77.91, 74.36),
                 "gcngrasp": (80.25, 77.94, 73.71)},
    "class": {"random": (59.32, 58.73, 52.27), "sgn": (74.2, 72.95, 62.55), "sgn-we": (77.21, 75.51, 63.73),
              "gcngrasp": (78.81, 76.57, 57.36)},
    "task": {"random": (59.06, 58.24, 52.37), "sgn": (75.17, 71.59, 63.35), "sgn-we": (78.06, 74.49, 70.55),
             "gcngrasp": (81.5, 79.56, 76.01)},
}
# The paper, Table 3: variant -> (nodes, edges, held-out task, class, instance)
PAPER_TABLE3 = {"tasks+wordnet": (345, 989, 76.01, 76.57, 80.25), "tasks": (131, 693, 77.54, 75.86, 81.46),
                "wordnet": (155, 106, 71.77, 70.00, 78.66)}


def _ablated(model: str) -> bool:
    """The model whose graph variants are compared (Table 3): GCNGrasp."""
    return model in MODELS and MODELS[model].graph_ablation


def _seed_averaged(model: str) -> bool:
    return model in MODELS and MODELS[model].seed_averaged


def _default_variant(results: list[dict]) -> str:
    variants = [r["variant"] for r in results if _ablated(r["model"])]
    return "tasks+wordnet" if "tasks+wordnet" in variants else (variants[0] if variants else "tasks+wordnet")


def table2(results: list[dict]) -> list[dict]:
    dv = _default_variant(results)
    rows = []
    for split in SPLIT_NAMES:
        for model in table_order():
            entries = sorted((x for x in results if x["model"] == model and x["split"] == split and
                              (not _ablated(model) or x["variant"] == dv)), key=lambda x: x.get("members", 1))
            for r in entries:
                rows.append(_table2_row(r, split, model))
    return rows


def _members(r: dict) -> int:
    return r.get("members", 1)


def title(model: str, members: int = 1) -> str:
    """A model's name in the tables: ``GCNGrasp``, or ``GCNGrasp, ensemble of 3`` for a deep ensemble."""
    return MODELS[model].title + (f", ensemble of {members}" if members > 1 else "")


def _table2_row(r: dict, split: str, model: str) -> dict:
    row = {"setting": split, "model": title(model, _members(r)), "members": _members(r)}
    for level in LEVELS:
        row[level] = r[level]["mAP"]
        row[f"{level}_spread"] = r[level]["spread_seeds"] if _seed_averaged(model) else r[level]["spread_folds"]
    for m in METRICS:
        d = r.get("discrimination", {}).get(m)
        row[m] = d["auc"] if d else None
        row[f"{m}_ci"] = d["ci"] if d else None
        row[f"{m}_spread"] = d["spread_folds"] if d else None
    row["paper"] = PAPER_TABLE2.get(split, {}).get(model, (None, None, None)) if _members(r) == 1 \
        else (None, None, None)
    return row


def table3(results: list[dict]) -> list[dict]:
    rows = []
    for r in results:
        if not _ablated(r["model"]) or _members(r) > 1:  # the variants are compared as single models
            continue
        row = next((x for x in rows if x["variant"] == r["variant"]), None)
        if row is None:
            row = {"variant": r["variant"], "nodes": r["graph"]["nodes"], "edges": r["graph"]["edges"]}
            rows.append(row)
        row[r["split"]] = r[r["split"]]["mAP"]
        row[f"{r['split']}_spread"] = r[r["split"]]["spread_folds"]
        for m in METRICS:
            d = r.get("discrimination", {}).get(m)
            row[f"{r['split']}_{m}"] = d["auc"] if d else None
    for row in rows:
        row["paper"] = PAPER_TABLE3.get(row["variant"])
    return rows


def _f(x) -> str:
    return "-" if x is None or x != x else f"{x:.2f}"


def _a(x) -> str:
    return "-" if x is None or x != x else f"{x:.3f}"


def _auc(x, ci) -> str:
    """``0.812 [0.78, 0.84]``."""
    if x is None or x != x:
        return "-"
    return f"{x:.3f} [{ci[0]:.2f}, {ci[1]:.2f}]" if ci and ci[0] == ci[0] else f"{x:.3f}"


def _split_seed_note(res: list[dict]) -> str:
    """A sentence naming the fold assignment when it is not the dataset's written one (''
    otherwise: the default tables read as before)."""
    seeds = sorted({r.get("split_seed", 0) for r in res} - {0})
    if not seeds:
        return ""
    return (f" Folds drawn anew with split seed {', '.join(map(str, seeds))} (not the dataset's written splits)"
            + (", the other rows on the written ones." if len(seeds) < len({r.get('split_seed', 0) for r in res}) else "."))


def markdown(results_doc: dict, label: str) -> str:
    res = results_doc["results"]
    learned = max((len(r["seeds"]) for r in res if not _seed_averaged(r["model"])), default=1)
    over = f"folds and {learned} seeds" if learned > 1 else "folds"
    n_random = len({s for r in res if _seed_averaged(r["model"]) for s in r["seeds"]})
    random = (f" (Random: over {n_random} seeds)", "; Random: over seeds") if n_random else ("", "")
    out = [f"Results on {label}. Mean over {over}{random[0]}, "
           f"± spread (std over {'the runs of all seeds and folds' if learned > 1 else 'folds'}{random[1]}). "
           "`*` marks the held-out metric. "
           "Paper = the CoRL 2020 paper on the real TaskGrasp, for reference only."
           + _split_seed_note(res), ""]
    t2 = table2(res)
    for split in SPLIT_NAMES:
        rows = [r for r in t2 if r["setting"] == split]
        if not rows:
            continue
        out += [f"**Table 2, {SPLIT_NAMES[split]}** (mAP %; discrimination AUCs with 95 % CI over objects)", "",
                "| model | instances | classes | tasks | within-task grasp AUC | same-grasp task AUC "
                "| paper (inst. / class / task) |", "|---|---|---|---|---|---|---|"]
        for r in rows:
            cells = []
            for level in LEVELS:
                mark = "*" if level == split else ""
                cells.append(f"{mark}{_f(r[level])} ± {_f(r[level + '_spread'])}")
            cells += [_auc(r.get(m), r.get(f"{m}_ci")) for m in METRICS]
            out.append(f"| {r['model']} | " + " | ".join(cells) + " | " + " / ".join(_f(x) for x in r["paper"]) + " |")
        out.append("")
    t3 = table3(res)
    if t3:
        out += ["**Table 3, knowledge-graph ablation** (GCNGrasp, held-out metric mAP % ± spread; "
                "within-task / same-grasp AUC)", "",
                "| graph | nodes | edges | held-out task | held-out class | held-out instance | paper (nodes, edges, task / class / instance) |",
                "|---|---|---|---|---|---|---|"]
        for r in t3:
            p = r["paper"]
            ptxt = f"{p[0]}, {p[1]}, {p[2]:.2f} / {p[3]:.2f} / {p[4]:.2f}" if p else "-"
            cells = [f"{_f(r.get(s))} ± {_f(r.get(s + '_spread'))}; "
                     f"{_a(r.get(s + '_within_task'))} / {_a(r.get(s + '_same_grasp'))}" if s in r else "-"
                     for s in ("task", "class", "instance")]
            out.append(f"| {r['variant']} | {r['nodes']} | {r['edges']} | " + " | ".join(cells) + f" | {ptxt} |")
        out.append("")
    out.append("Within-task grasp AUC: for one (object, task), the chance that a suitable grasp scores above an "
               "unsuitable one (mean over (object, task) groups). Same-grasp task AUC: for one grasp of one object, "
               "suitable for task A and not for B, the chance that (grasp, A) scores above (grasp, B); a model that "
               "ignores the task scores 0.5 here, however high its mAP. CIs: 95 % percentile bootstrap over objects "
               "(1000 draws).")
    out.append("")
    left = sorted({(r["split"], lvl, r[lvl]["left_out"]) for r in res for lvl in LEVELS if r[lvl]["left_out"]})
    if left:
        out.append("Categories without a positive, left out of the mean: " +
                   "; ".join(f"{s} split, {lvl}: {n}" for s, lvl, n in left))
    else:
        out.append("No category lacked a positive (none left out of the means).")
    return "\n".join(out) + "\n"


def csv_text(rows: list[dict]) -> str:
    buf = io.StringIO()
    if rows:
        keys = list(dict.fromkeys(k for r in rows for k in r))
        w = csv.DictWriter(buf, fieldnames=keys)
        w.writeheader()
        for r in rows:
            w.writerow({k: (json.dumps(v) if isinstance(v, (list, tuple)) else v) for k, v in r.items()})
    return buf.getvalue()


def bar_chart(results: list[dict], level: str, out: Path, split: str | None = None) -> Path | None:
    """Per-task (or per-class) AP of GCNGrasp beside Random, one bar pair per category."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    dv = _default_variant(results)
    split = split or ("task" if any(r["split"] == "task" for r in results) else results[0]["split"])
    model = next((r for r in results if _ablated(r["model"]) and r["variant"] == dv and r["split"] == split
                  and _members(r) == 1), None)
    rand = next((r for r in results if _seed_averaged(r["model"]) and r["split"] == split), None)
    if model is None:
        return None
    cats = sorted(model["ap"][level], key=lambda k: -model["ap"][level][k])
    fig, ax = plt.subplots(figsize=(max(8, 0.22 * len(cats)), 4), dpi=120)
    x = range(len(cats))
    ax.bar(x, [100 * model["ap"][level][c] for c in cats], color="#4477aa", label=f"GCNGrasp ({dv})")
    if rand is not None:
        ax.bar(x, [100 * rand["ap"][level].get(c, 0.0) for c in cats], color="#cc3311", label="Random", width=0.5)
    ax.set_xticks(list(x), [c.split(".")[0] for c in cats], rotation=90, fontsize=7)
    ax.set_ylabel("AP (%)")
    ax.set_ylim(0, 100)
    ax.set_title(f"AP per {level}, {SPLIT_NAMES[split]} (procedural TaskGrasp)")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(out)
    plt.close(fig)
    return out


def write_report(study_dir: str | Path, out_md: str | Path | None = None) -> dict:
    """Write results.md / table2.csv / table3.csv / tables.json / ap_per_task.png / ap_per_class.png."""
    from grasp.experiments.study import aggregate

    study_dir = Path(study_dir)
    doc = aggregate(study_dir)
    if not doc["results"]:
        from kg.errors import TogError

        raise TogError(f"{study_dir}: no finished runs (run `tog ablate -o {study_dir}` first)")
    data = doc["results"][0]["data"]
    label = "the embedded procedural TaskGrasp (synthetic; not the paper's data)" if "procedural" in data else f"the dataset at {data['root']}"
    md = markdown(doc, label)
    atomic_write(Path(out_md) if out_md else study_dir / "results.md", md)
    atomic_write(study_dir / "table2.csv", csv_text(table2(doc["results"])))
    atomic_write(study_dir / "table3.csv", csv_text(table3(doc["results"])))
    atomic_write(study_dir / "tables.json", json.dumps({"label": label, "table2": table2(doc["results"]),
                                                         "table3": table3(doc["results"])}, indent=2))
    charts = [bar_chart(doc["results"], "task", study_dir / "ap_per_task.png"),
              bar_chart(doc["results"], "class", study_dir / "ap_per_class.png")]
    return {"markdown": md, "charts": [str(c) for c in charts if c]}
