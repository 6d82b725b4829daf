"""What one training run is: every input that decides its result, recorded with it."""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, fields

MODELS = ("gcngrasp", "sgn", "sgn-we", "random")
SPLITS = ("instance", "class", "task")
HELDOUT_EDGES = ("all", "train")


@dataclass(frozen=True)
class RunConfig:
    model: str = "gcngrasp"  # gcngrasp | sgn | sgn-we | random
    variant: str = "tasks+wordnet"  # knowledge-graph variant (kg.variants)
    split: str = "task"  # held-out setting: instance | class | task
    fold: int = 0  # which of the 4 folds is tested
    preset: str = "cpu"  # model size: cpu | paper | tiny (grasp.model.config)
    seed: int = 0  # seeds initialisation, sample order, augmentation and resampling
    epochs: int = 2  # passes over the (sub-sampled) training set
    batch_size: int = 32  # global batch, split evenly over distributed processes
    train_samples: int | None = 800  # annotated grasps drawn per epoch, each with all its labelled tasks; None = all
    tasks_per_grasp: int | None = None  # training pairs drawn per grasp and step (None: all its labelled tasks)
    lr: float | None = None  # learning rate (None: the preset's)
    optimizer: str = "adam"  # adam (the paper) | sgd (momentum 0.9; updates linear in the gradients)
    heldout_edges: str = "all"  # Used-For edges of held-out classes/tasks: "all" (as the release) or "train" only
    stage1_negatives: bool = True  # grasps of Stage-1-negative pairs join training as negatives
    min_score: float = 0.0  # generated edges kept at or above this score (variants with "generated")
    kg: str | None = None  # knowledge-graph spec (None: the shipped ontology)
    data: str | None = None  # dataset folder (None: the embedded procedural dataset)
    eval_points_seed: int = 12345  # resampling seed at test time (the same for every model)

    def validate(self) -> "RunConfig":
        from kg.errors import TogError

        if self.model not in MODELS:
            raise TogError(f"unknown model {self.model!r}; use one of {', '.join(MODELS)}")
        if self.split not in SPLITS:
            raise TogError(f"unknown split {self.split!r}; use one of {', '.join(SPLITS)}")
        if not 0 <= self.fold <= 3:
            raise TogError(f"fold must be 0..3, got {self.fold}")
        if self.heldout_edges not in HELDOUT_EDGES:
            raise TogError(f"--heldout-edges must be all or train, not {self.heldout_edges!r}")
        if self.optimizer not in ("adam", "sgd"):
            raise TogError(f"--optimizer must be adam or sgd, not {self.optimizer!r}")
        if self.epochs < 0 or self.batch_size < 1:
            raise TogError("epochs must be >= 0 and batch size >= 1")
        return self

    def to_json(self) -> dict:
        return asdict(self)

    @classmethod
    def from_json(cls, doc: dict) -> "RunConfig":
        names = {f.name for f in fields(cls)}
        return cls(**{k: v for k, v in doc.items() if k in names})

    @property
    def digest(self) -> str:
        return hashlib.sha256(json.dumps(self.to_json(), sort_keys=True).encode()).hexdigest()[:12]

    @property
    def name(self) -> str:
        """A folder name that says what the run is."""
        v = self.variant.replace("+", "-")
        return f"{self.model}__{v}__{self.split}__fold{self.fold}__s{self.seed}"
