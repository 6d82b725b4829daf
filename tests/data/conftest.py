"""A hand-written miniature of the released TaskGrasp format."""
from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest

OBJECTS = {"001_mug": "mug.n.04", "002_mug": "mug.n.04", "003_knife": "knife.n.01", "004_knife": "knife.n.01",
           "005_spatula": "spatula.n.01", "006_bottle": "bottle.n.01", "007_tongs": "tongs.n.01",
           "008_ladle": "ladle.n.01"}
TASKS = {"mug.n.04": ["pour", "drink"], "knife.n.01": ["cut", "handover"], "spatula.n.01": ["flip", "scoop"],
         "bottle.n.01": ["pour", "shake"], "tongs.n.01": ["pick_up", "stir"], "ladle.n.01": ["ladle", "pour"]}
N_GRASPS = 5


def write_miniature(root: Path, seed: int = 0) -> Path:
    rng = np.random.default_rng(seed)
    tg = root / "taskgrasp"
    for obj in OBJECTS:
        d = tg / "scans" / obj
        (d / "grasps").mkdir(parents=True)
        pc = np.concatenate([rng.normal(0.5, 0.05, (300, 3)), rng.integers(0, 255, (300, 3))], axis=1)
        np.save(d / "fused_pc_clean.npy", pc)
        for g in range(N_GRASPS):
            (d / "grasps" / str(g)).mkdir()
            pose = np.eye(4)
            pose[:3, 3] = rng.normal(0, 0.03, 3)
            np.save(d / "grasps" / str(g) / "grasp.npy", pose)
    t1, t2 = [], []
    for obj, syn in OBJECTS.items():
        for t in TASKS[syn]:
            t1.append(f"{obj}-{t}-{'True' if rng.random() < 0.7 else 'Weak True'}")
            for g in range(N_GRASPS):
                t2.append(f"{obj}-{g}-{t}:{int(rng.choice([1, 1, 0, -1, -2]))}")
        t1.append(f"{obj}-lock-False")
    (tg / "task1_results.txt").write_text("\n".join(t1) + "\n")
    (tg / "task2_results.txt").write_text("\n".join(t2) + "\n")
    with open(tg / "misc.pkl", "wb") as fh:
        pickle.dump(({}, {}, {}, dict(OBJECTS)), fh, protocol=2)
    return root


@pytest.fixture
def mini(tmp_path) -> Path:
    return write_miniature(tmp_path / "release")
