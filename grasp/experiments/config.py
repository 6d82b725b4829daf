"""What one training run is: every input that decides its result, recorded with it."""
from __future__ import annotations

import hashlib
import json
from dataclasses import asdict, dataclass, fields
from pathlib import Path

from grasp.experiments.errors import RunError
from grasp.model.registry import MODELS

CONFIG = "config.json"  # the file name inside a run folder
SPLITS = ("instance", "class", "task", "grasp")  # held-out settings (grasp: every object and task trained on)
HELDOUT_EDGES = ("all", "train")
VAL_WEIGHTS = ("objects", "even")  # RunConfig.val_weights
NODE_TEXTS = ("label+gloss", "label")  # RunConfig.node_text
PRECISIONS = ("fp32", "bf16")  # RunConfig.precision
# the default study (grasp.experiments.study.StudyConfig; here so that the CLI reads them without numpy)
STUDY_VARIANTS = ("tasks+wordnet", "tasks", "wordnet")  # graph variants of GCNGrasp (the first: every model's)
STUDY_SPLITS = ("instance", "task")  # held-out settings
STUDY_ABLATION_SPLITS = ("task",)  # held-out settings on which GCNGrasp runs every variant (Table 3)
STUDY_EPOCHS = 15  # the study's cap of epochs (RunConfig.epochs): on 21 December 2026 the held-out-instance runs
#   capped at 15 scored as those capped at 30 (three seeds' fold means 0.842 / 0.825 against 0.839 / 0.824) and the
#   held-out-task runs the same to the third decimal (their best epochs lay within 15), in 60 % of the time
STUDY_POINTS = {"fast": 128}  # the study's RunConfig.points for these presets (others: the preset's own): on 21
#   December 2026 the `fast` recipe with 128 object points (a 64-point crop) scored as with its 256 on held-out
#   instance (fold means of 4 training seeds 0.841 / 0.819 against 3 seeds' 0.841 / 0.820 in bf16) and
#   held-out task (0.780 / 0.584 against 0.784 / 0.581, one seed) in about 60 % of the time per run
STUDY_MEMBERS = 3  # deep ensembles in the default study (StudyConfig.members): this many models each ...
STUDY_ENSEMBLE_MODELS = ("gcngrasp",)  # ... of these models on the first graph variant ...
STUDY_ENSEMBLE_SPLITS = ("instance",)  # ... on these held-out settings
# fields added after runs were recorded, with the value a record without them was trained with
_BEFORE = {"ema": None, "min_epochs": 1, "support_features": False, "val_weights": "even", "node_text": "label",
           "local_shape": False}
_AFTER = {"split_seed": 0, "transfer": None, "members": 1, "precision": "fp32", "points": None}  # later fields, left out of to_json at these values
#   (a field moves to _BEFORE when a preset's default changes: records without it keep what they trained with)
_TYPES = {"str": (str,), "int": (int,), "float": (int, float), "bool": (bool,), "None": (type(None),)}


@dataclass(frozen=True)
class RunConfig:
    model: str = "gcngrasp"  # a name of grasp.model.registry.MODELS
    variant: str = "tasks+wordnet"  # knowledge-graph variant (kg.variants)
    split: str = "task"  # held-out setting: instance | class | task | grasp (new grasps of known objects)
    fold: int = 0  # which of the 4 folds is tested
    split_seed: int = 0  # which categories go to which fold: 0 = the dataset's written splits (splits_final, as the
    #   release; the procedural dataset writes seed 0's); another seed draws the folds anew (grasp.data.splits),
    #   so that a held-out result can be checked on more than one assignment
    preset: str = "fast"  # model recipe: fast | cpu | paper | tiny (grasp.model.config)
    seed: int = 0  # seeds initialisation, sample order, augmentation and resampling
    epochs: int = 30  # passes over the (sub-sampled) training set; the cap when early stopping (at 10, every
    #   held-out-instance run but one of the default study still improved in its 10th epoch; with 30 they
    #   stopped after 19-27 epochs, one ran all 30)
    batch_size: int = 32  # global batch, split evenly over distributed processes
    train_samples: int | None = 1000  # annotated grasps drawn per epoch, each with all its labelled tasks; None = all
    tasks_per_grasp: int | None = None  # training pairs drawn per grasp and step (None: all its labelled tasks)
    ema: float | None = 0.98  # decay per step of an exponential moving average of the weights (and BatchNorm
    #   statistics), which is what is validated, kept and tested (None: the weights as trained, as the paper)
    lr: float | None = None  # learning rate (None: the preset's)
    optimizer: str = "adam"  # adam (the paper) | sgd (momentum 0.9; updates linear in the gradients)
    heldout_edges: str = "all"  # Used-For edges of held-out classes/tasks: "all" (as the release) or "train" only
    stage1_negatives: bool = True  # grasps of Stage-1-negative pairs join training as negatives
    min_score: float = 0.0  # generated edges kept at or above this score (variants with "generated")
    kg: str | None = None  # knowledge-graph spec (None: the shipped ontology)
    data: str | None = None  # dataset folder (None: the embedded procedural dataset)
    eval_points_seed: int = 12345  # resampling seed at test time (the same for every model)
    threads: int = 1  # torch intra-op threads; fixed, so results do not depend on the machine (docs/determinism.md)
    augment: str | None = None  # training augmentation, a name of grasp.model.inputs.AUGMENTATIONS (None: the preset's)
    fusion: str | None = None  # how task and class reach the score, grasp.model.config.FUSIONS (None: the preset's)
    transfer: str | None = None  # GCNGrasp: how unseen tasks / classes borrow, grasp.model.config.TRANSFERS (None: the preset's)
    pose_features: bool | None = None  # join the probe's pose features to the shape embedding (None: the preset's)
    support_features: bool | None = None  # join the grasp's features against gravity (grasp.model.support; None: the preset's)
    points: int | None = None  # object points in each grasp's input (EncoderConfig.num_points; None: the preset's);
    #   a gripper-frame preset keeps its crop's share of them (half in `fast`)
    local_shape: bool | None = None  # object points carry local shape descriptors (grasp.model.local_shape; gripper-frame
    #   encoders only; None: the preset's)
    node_text: str = "label+gloss"  # what the text model embeds per graph node: "label+gloss" ("<label>: <gloss>"
    #   where the graph has a definition: WordNet's for the shipped classes and concepts) | "label" (the label
    #   alone, as before 21 December 2026: homonym classes, fork.n.01 and fork.n.04, got the same vector)
    val_grasps: int | None = 400  # early stopping is judged on at most this many validation grasps (None: all)
    patience: int | None = 5  # early stopping: validation AUC (within-task and same-grasp, see val_weights) after every
    #   epoch; stop after this many epochs without improvement and keep the best epoch's model (None: no
    #   validation, keep the last epoch). With the moving average the curve can stay flat for 4-6 epochs
    #   before it rises (2 stopped one held-out-instance run at its 5th epoch, kept its 2nd: 0.634 / 0.652;
    #   the same run with 5 went on to its 20th: 0.739 / 0.801)
    min_epochs: int = 5  # early stopping never stops before this many epochs (the moving average of the weights
    #   lags the first epochs' progress: with 1, runs stopped after 3 epochs, the first kept)
    members: int = 1  # a deep ensemble (grasp.model.ensemble) of this many models, member k trained as a run of its
    #   own with seed + k (in members/<k>/ of the run folder; member 0 is the single model) and scored by the mean
    #   of their logits; trainable models only
    precision: str = "fp32"  # arithmetic of the training steps: "fp32" | "bf16" (forward and backward under
    #   torch.autocast to bfloat16; weights, optimiser, moving average and every score in float32): a `fast`
    #   training step 1.7x as fast on a CPU with AVX512-BF16, slower on one without (emulated)
    val_weights: str = "objects"  # how early stopping's score weighs its two validation AUCs: "objects" (each by
    #   the number of objects that have groups of its kind, the unit the bootstrap resamples; on held-out task a
    #   fold's 5-6 validation tasks give same-grasp groups on 5-24 objects against within-task groups on 40-57)
    #   | "even" (their plain mean, as before 21 December 2026)

    def validate(self) -> "RunConfig":
        """``self`` if every field is usable, else :class:`RunError` naming the first that is not."""
        for f in fields(self):  # a config.json edited by hand may hold anything
            allowed = tuple(t for part in f.type.split("|") for t in _TYPES[part.strip()])
            value = getattr(self, f.name)
            if not isinstance(value, allowed) or (isinstance(value, bool) and bool not in allowed):
                raise RunError(f"run configuration: {f.name} must be {f.type}, got {value!r}")
        if self.model not in MODELS:
            raise RunError(f"unknown model {self.model!r}; use one of {', '.join(MODELS)}")
        if self.split not in SPLITS:
            raise RunError(f"unknown split {self.split!r}; use one of {', '.join(SPLITS)}")
        if not 0 <= self.fold <= 3:
            raise RunError(f"fold must be 0..3, got {self.fold}")
        if self.split_seed < 0:
            raise RunError(f"split seed must be >= 0, got {self.split_seed}")
        if self.heldout_edges not in HELDOUT_EDGES:
            raise RunError(f"--heldout-edges must be all or train, not {self.heldout_edges!r}")
        if self.optimizer not in ("adam", "sgd"):
            raise RunError(f"--optimizer must be adam or sgd, not {self.optimizer!r}")
        if self.ema is not None and not 0 < self.ema < 1:
            raise RunError(f"ema decay must lie in (0, 1), got {self.ema}")
        if self.epochs < 0 or self.batch_size < 1:
            raise RunError("epochs must be >= 0 and batch size >= 1")
        if self.threads < 1:
            raise RunError(f"threads must be >= 1, got {self.threads}")
        from grasp.model.config import AUGMENT_NAMES, FUSIONS, PRESETS, TRANSFERS

        if self.preset not in PRESETS:
            raise RunError(f"unknown model preset {self.preset!r}; use one of {', '.join(PRESETS)}")
        if self.augment is not None and self.augment not in AUGMENT_NAMES:
            raise RunError(f"augmentation must be one of {', '.join(AUGMENT_NAMES)}, not {self.augment!r}")
        if self.fusion is not None and self.fusion not in FUSIONS:
            raise RunError(f"fusion must be one of {', '.join(FUSIONS)}, not {self.fusion!r}")
        if self.transfer is not None and (self.transfer not in TRANSFERS or self.model != "gcngrasp"):
            raise RunError(f"transfer must be one of {', '.join(TRANSFERS)}, for gcngrasp only; got {self.transfer!r}")
        if self.points is not None and self.points < 2:
            raise RunError(f"points must be >= 2, got {self.points}")
        if self.val_grasps is not None and self.val_grasps < 1:
            raise RunError(f"val_grasps must be >= 1, got {self.val_grasps}")
        if self.members < 1:
            raise RunError(f"members must be >= 1, got {self.members}")
        if self.members > 1 and not (MODELS[self.model].trainable and MODELS[self.model].network):
            raise RunError(f"members: an ensemble is of trained networks; {self.model} has nothing to train")
        if self.min_epochs < 1:
            raise RunError(f"min_epochs must be >= 1, got {self.min_epochs}")
        if self.node_text not in NODE_TEXTS:
            raise RunError(f"node_text must be one of {', '.join(NODE_TEXTS)}, not {self.node_text!r}")
        if self.precision not in PRECISIONS:
            raise RunError(f"precision must be one of {', '.join(PRECISIONS)}, not {self.precision!r}")
        if self.val_weights not in VAL_WEIGHTS:
            raise RunError(f"val_weights must be one of {', '.join(VAL_WEIGHTS)}, not {self.val_weights!r}")
        if self.patience is not None and self.patience < 1:
            raise RunError(f"patience must be >= 1, got {self.patience}")
        if self.lr is not None and not self.lr > 0:
            raise RunError(f"learning rate must be positive, got {self.lr}")
        return self

    def to_json(self) -> dict:
        d = asdict(self)
        for k, former in _AFTER.items():  # fields added later are left out at their former value: digests stay
            if d[k] == former:
                del d[k]
        return d

    @classmethod
    def from_json(cls, doc: dict) -> "RunConfig":
        names = {f.name for f in fields(cls)}
        return cls(**{**_BEFORE, **{k: v for k, v in doc.items() if k in names}})

    @classmethod
    def read(cls, run_dir: str | Path) -> "RunConfig":
        """The configuration recorded in a run folder's ``config.json``; :class:`RunError` if there
        is none or it cannot be read."""
        path = Path(run_dir) / CONFIG
        if not path.is_file():
            raise RunError(f"{Path(run_dir)}: not a run folder (no {CONFIG})")
        doc = read_json(path)
        if not isinstance(doc, dict):
            raise RunError(f"{path}: not a run configuration (a JSON object)")
        return cls.from_json(doc)

    @property
    def digest(self) -> str:
        return hashlib.sha256(json.dumps(self.to_json(), sort_keys=True).encode()).hexdigest()[:12]

    @property
    def name(self) -> str:
        """A folder name that says what the run is."""
        v = self.variant.replace("+", "-")
        k = f"__k{self.split_seed}" if self.split_seed else ""
        x = f"__x{self.members}" if self.members > 1 else ""
        return f"{self.model}{x}__{v}__{self.split}{k}__fold{self.fold}__s{self.seed}"


def read_json(path: str | Path):
    """The JSON document in ``path`` (a run's or a study's record); :class:`RunError` if it is
    missing, unreadable or not JSON."""
    try:
        return json.loads(Path(path).read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise RunError(f"{path}: no such file") from None
    except (UnicodeError, ValueError) as exc:
        raise RunError(f"{path}: not readable JSON ({exc})") from None
