"""Model names: one table (grasp.model.registry) read by the CLI, runs, studies, reports and inference."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch

from grasp.model import GCNGraspConfig, SGN, SGNWordEmbedding, build_model
from grasp.model import registry
from grasp.model.errors import ConfigError, GraphMismatchError

CFG = GCNGraspConfig.tiny()
ROOT = Path(__file__).resolve().parents[2]


def test_one_spelling_everywhere(adj, emb):
    assert list(registry.MODELS) == ["gcngrasp", "sgn", "sgn-we", "random", "probe"]
    for name, info in registry.MODELS.items():
        if not info.network:  # the geometry probe is fitted by its own class, never built as a network
            with pytest.raises(ConfigError, match="Geometry probe is not a network"):
                build_model(name, CFG, adj, emb)
            assert info.load_class().kind == name
            continue
        model = build_model(name, CFG, adj, emb)
        assert info.name == name and model.kind == name and isinstance(model, info.load_class())
    assert registry.canonical("SGN_WE") == registry.canonical("sgn-we") == "sgn-we"
    with pytest.raises(ConfigError, match="unknown model 'pointnet'; choose one of: gcngrasp, sgn, sgn-we, random, probe"):
        registry.get("pointnet")
    assert registry.table_order() == ["probe", "random", "sgn", "sgn-we", "gcngrasp"]  # the paper's Table 2 rows, probe first
    assert registry.default_study() == ("gcngrasp", "sgn", "sgn-we", "random", "probe")


def test_reading_the_names_imports_no_torch():
    code = ("import sys; from grasp.model.registry import MODELS; from grasp.model.config import PRESETS; "
            "import grasp.experiments.config; print(sorted(m for m in sys.modules if m.split('.')[0] == 'torch'))")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert r.returncode == 0 and r.stdout.strip() == "[]", r.stdout + r.stderr


def test_a_checkpoint_of_the_old_spelling_loads(adj, emb):
    """Checkpoints written before the registry record ``kind: sgn_we``."""
    torch.manual_seed(0)
    m = build_model("sgn_we", CFG, adj, emb)
    state = m.state_dict()
    assert state["_extra_state"]["kind"] == "sgn-we"
    state["_extra_state"] = dict(state["_extra_state"], kind="sgn_we")
    SGNWordEmbedding(CFG, adj, emb).load_state_dict(state)
    with pytest.raises(GraphMismatchError, match="holds a sgn-we model, not sgn"):
        SGN(CFG, adj).load_state_dict(state, strict=False)


class _Probe(SGN):
    """A stand-in for a new model: SGN's network under another name."""


def test_adding_a_model_is_one_entry(monkeypatch, adj, tmp_path):
    from grasp.experiments.config import RunConfig
    from grasp.experiments.report import table2
    from grasp.experiments.study import StudyConfig

    info = registry.ModelInfo("probe-x", "Probe", f"{__name__}:_Probe", table_rank=1.5)
    monkeypatch.setitem(registry.MODELS, "probe-x", info)
    m = build_model("probe-x", CFG, adj)
    assert isinstance(m, _Probe) and m.kind == "probe-x" and m.score(np.random.default_rng(0).normal(size=(200, 3)) * 0.05,
                                               np.eye(4)[None], "pour", "mug").shape == (1,)
    RunConfig(model="probe-x").validate()
    plan = StudyConfig(models=("probe-x", "random"), variants=("tasks+wordnet", "tasks")).plan()
    assert {r.model for r in plan} == {"probe-x", "random"} and {r.variant for r in plan if r.model == "probe-x"} == {"tasks+wordnet"}
    assert registry.table_order() == ["probe", "random", "sgn", "probe-x", "sgn-we", "gcngrasp"]
    level = {"mAP": 50.0, "spread_seeds": 0.0, "spread_folds": 1.0}
    rows = table2([{"model": "probe-x", "variant": "tasks+wordnet", "split": "task",
                    "instance": level, "class": level, "task": level}])
    assert rows[0]["model"] == "Probe" and rows[0]["paper"] == (None, None, None)
    # the CLI reads the same table when it starts
    code = ("from grasp.model import registry as r; "
            "r.MODELS['probe-x'] = r.ModelInfo('probe-x', 'Probe', 'grasp.model.baselines:SGN'); "
            "from cli.main import main; main(['train', '--help'])")
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert "gcngrasp|sgn|sgn-we|random|probe|probe-x" in r.stdout.replace("\n", "").replace(" ", ""), r.stdout
