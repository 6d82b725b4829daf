"""Options several commands share, declared once, and the graph named by the global ``--kg``.

Each ``*_option`` is a click decorator; the ``*_option(...)`` factories take what differs between
commands (a default, a help text). Nothing heavy is imported here: choices come from torch-free
library modules only.
"""
from __future__ import annotations

import click

json_option = click.option("--json", "as_json", is_flag=True, help="Print one JSON document (stable shape, see README).")

seed_option = click.option("--seed", type=int, default=0, show_default=True,
                           help="Seed of every random choice the command makes.")

data_option = click.option("--data", "data_dir", type=click.Path(file_okay=False, exists=True), default=None,
                           help="TaskGrasp folder (default: the embedded procedural dataset, built on first use).")

data_dir_argument = click.argument("data_dir", required=False, type=click.Path(file_okay=False, exists=True))

quiet_option = click.option("--quiet", is_flag=True, help="No progress bars.")

# the names of grasp.data.procedural.PRESETS (that module imports numpy; tests/cli checks they agree)
DATA_PRESETS = ("default", "tiny", "tabletop", "tiny-tabletop")
data_preset_option = click.option("--preset", type=click.Choice(DATA_PRESETS), default="default", show_default=True,
                                  help="Dataset: default (all 75 classes) or tiny (6 objects), fused scans; "
                                       "tabletop / tiny-tabletop: one robot camera over a table.")


def model_preset_option(f):
    """``--preset fast|cpu|paper|tiny``: the model recipe (:data:`grasp.model.config.PRESETS`), default the
    run configuration's."""
    from grasp.experiments.config import RunConfig
    from grasp.model.config import PRESETS

    return click.option("--preset", type=click.Choice(tuple(PRESETS)), default=RunConfig.preset, show_default=True,
                        help="Model recipe (grasp.model.config): fast (gripper-frame PointNet + FiLM), cpu or paper "
                             "(the paper's encoding, smaller or full size), tiny (tests).")(f)


def augment_option(f):
    """``--augment paper|mild|none``: the training augmentation (default: the preset's)."""
    from grasp.model.config import AUGMENT_NAMES

    return click.option("--augment", type=click.Choice(AUGMENT_NAMES), default=None,
                        help="Training augmentation: paper (SO(3), jitter, <= 87.5 % dropout), mild, none "
                             "(default: the preset's).")(f)


def fusion_option(f):
    """``--fusion graph|nodes|film``: how GCNGrasp joins task and class to the shape (default: the preset's)."""
    from grasp.model.config import FUSIONS

    return click.option("--fusion", type=click.Choice(FUSIONS), default=None,
                        help="GCNGrasp fusion: graph (the paper: grasp node in the GCN), nodes, film "
                             "(default: the preset's).")(f)


patience_option = click.option("--patience", type=click.IntRange(1), default=None,
                               help="Early stopping: validation AUC after every epoch, stop after this many epochs "
                                    "without improvement, keep the best epoch (default: the run configuration's).")


def variant_option(default: str | None = None, help: str | None = None):
    """``--variant``: a knowledge-graph variant, tokens (tasks, wordnet, generated, instances) joined by '+'."""
    return click.option("--variant", default=default, show_default=default is not None, metavar="VARIANT",
                        help=help or "Graph variant: tokens tasks, wordnet, generated, instances joined by '+'.")


def kg_spec(ctx: click.Context) -> str | None:
    """The spec given to the global ``--kg`` option (or ``TOG_KG``); None: the shipped ontology."""
    return (ctx.find_root().obj or {}).get("kg_spec")


def open_kg(ctx: click.Context, instances_dir: str | None = None, **options):
    """The knowledge graph named by the global ``--kg`` (and ``--kg-update``) options."""
    import kg

    obj = ctx.find_root().obj or {}
    opts = dict(obj.get("kg_options", {}))
    opts.update(options)
    return kg.open(obj.get("kg_spec"), instances=instances_dir, **opts)


def min_score_option(help: str = "Keep generated edges with at least this score."):
    """``--min-score`` in [0, 1], default 0: the threshold on generated edges."""
    return click.option("--min-score", type=click.FloatRange(0, 1), default=0.0, show_default=True, help=help)
