"""The geometry probe: hand-made features of (cloud, grasp pose) + gradient boosting.

The floor every learned model must clear (issue 16). Per (object, grasp, task) sample:

==========================  =====  ==================================================================
feature                     count  definition (cloud mean-centred, metres)
==========================  =====  ==================================================================
centre / extent             3      grasp centre in the object's principal-axis frame (PCA of the cloud,
                                   axes by decreasing variance, each axis's sign fixed so the third
                                   moment of the points along it is >= 0), divided by the extent along it
approach                    3      approach direction (pose x axis) in that frame
abs(closing)                3      absolute closing direction (pose y axis; the jaws are symmetric)
extents                     3      the cloud's extent (max - min) along the three axes
near share                  1      share of the cloud's points within 3 cm of the grasp centre
held share                  1      share of the cloud's points inside the closing region
support                     4      the grasp against gravity (:mod:`grasp.model.support`: height on the
                                   object, approach . up, abs(closing . up), the object's height; z-up)
class, task                 2      categorical (unseen categories count as missing)
==========================  =====  ==================================================================

The classifier is scikit-learn's ``HistGradientBoostingClassifier`` (seeded). Features use the
cloud and the pose only, so the probe works on the released TaskGrasp format as well. The support
features (since 21 December 2026) give it what the `fast` deep models read about gravity, so that
the floor they must clear knows as much: held-out instance 0.823 / 0.766 with them, 0.794 / 0.757
without (fold means).
"""
from __future__ import annotations

import numpy as np

FEATURES = ("cx", "cy", "cz", "ax", "ay", "az", "kx", "ky", "kz", "ex", "ey", "ez", "near", "held",
            "height", "approach_up", "closing_up", "object_height", "class", "task")
POSE_FEATURES = 14  # the numeric ones of object_features (the first 14 of FEATURES), which models can join too
NEAR_RADIUS = 0.03  # metres
FEATURE_POINTS = 4096  # cloud points the shares are computed on


def principal_frame(cloud: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """``(3, 3)`` axes (columns, decreasing variance, third-moment signs) and ``(3,)`` extents.

    Shapes:
        cloud: (N, 3) mean-centred xyz
    """
    x = cloud - cloud.mean(axis=0)
    w, v = np.linalg.eigh(np.cov(x.T))  # ascending
    v = v[:, ::-1].copy()
    proj = x @ v  # (N, 3)
    sign = np.where((proj ** 3).mean(axis=0) >= 0, 1.0, -1.0)
    if np.linalg.det(v * sign) < 0:  # keep a right-handed frame: flip the least certain axis
        sign[2] = -sign[2]
    v = v * sign
    proj = proj * sign
    return v, np.ptp(proj, axis=0)


def object_features(cloud: np.ndarray, poses: np.ndarray) -> np.ndarray:
    """Numeric features of M grasps of one object.

    Shapes:
        cloud: (N, 3+) object frame; poses: (M, 4, 4) -> (M, 14) float32
    """
    from grasp.geometry import DEFAULT_HAND

    xyz = np.asarray(cloud, float)[:, :3]
    mean = xyz.mean(axis=0)
    xyz = xyz - mean
    if len(xyz) > FEATURE_POINTS:  # a fixed, seeded subset: the shares barely move, 4x faster
        xyz = xyz[np.random.default_rng(0).choice(len(xyz), FEATURE_POINTS, replace=False)]
    axes, ext = principal_frame(xyz)
    poses = np.asarray(poses, float).reshape(-1, 4, 4).copy()
    poses[:, :3, 3] -= mean  # the same origin as the centred cloud (TaskGrasp clouds are centred already)
    centre = poses[:, :3, 3] @ axes / np.maximum(ext, 1e-6)  # (M, 3)
    approach = poses[:, :3, 0] @ axes  # (M, 3)
    closing = np.abs(poses[:, :3, 1] @ axes)  # (M, 3)
    rel = xyz[None] - poses[:, None, :3, 3]  # (M, N, 3)
    near = ((rel ** 2).sum(-1) < NEAR_RADIUS ** 2).mean(axis=1)  # (M,)
    region = DEFAULT_HAND.closing_region()
    local = rel @ poses[:, :3, :3]  # (M, N, 3) gripper frame
    held = region.contains(local).mean(axis=1)  # (M,)
    return np.concatenate([centre, approach, closing, np.broadcast_to(ext, (len(poses), 3)),
                           near[:, None], held[:, None]], axis=1).astype(np.float32)


class GeometryProbe:
    """Fit / predict on lists of :class:`grasp.data.taskgrasp.Sample` of one dataset.

    Args:
        data: a :class:`grasp.data.taskgrasp.TaskGraspData`.
        classes, tasks: the category vocabularies (index = category code); unknown -> missing.
        seed: the booster's random state. max_iter, learning_rate: booster settings.
    """

    kind = "probe"

    def __init__(self, data, classes, tasks, seed: int = 0, max_iter: int = 400, learning_rate: float = 0.1):
        self.data = data
        self.class_code = {c: i for i, c in enumerate(sorted(classes))}
        self.task_code = {t: i for i, t in enumerate(sorted(tasks))}
        self.seed, self.max_iter, self.learning_rate = seed, max_iter, learning_rate
        self._feats: dict[str, dict[int, np.ndarray]] = {}
        self.clf = None

    def _grasp_features(self, obj: str) -> dict[int, np.ndarray]:
        if obj not in self._feats:
            ids = self.data.grasp_ids[obj]
            from grasp.model.support import support_features

            cloud, poses = self.data.cloud(obj), self.data.grasps(obj)
            f = np.concatenate([object_features(cloud, poses), support_features(cloud, poses)], axis=1)  # (G, 18)
            self._feats[obj] = dict(zip(ids, f))
        return self._feats[obj]

    def matrix(self, samples) -> np.ndarray:
        """``(S, 20) float32``: numeric features, then class and task codes (NaN = unknown)."""
        rows = np.empty((len(samples), len(FEATURES)), dtype=np.float32)
        for i, s in enumerate(samples):
            rows[i, :-2] = self._grasp_features(s.obj)[s.grasp_id]
            rows[i, -2] = self.class_code.get(self.data.synsets[s.obj], np.nan)
            rows[i, -1] = self.task_code.get(s.task, np.nan)
        return rows

    def settings(self) -> dict:
        """What a run records of the probe (its ``model_config``)."""
        return {"classifier": "sklearn HistGradientBoostingClassifier", "max_iter": self.max_iter,
                "learning_rate": self.learning_rate, "seed": self.seed, "features": list(FEATURES),
                "near_radius_m": NEAR_RADIUS, "feature_points": FEATURE_POINTS}

    def fit(self, samples) -> "GeometryProbe":
        from sklearn.ensemble import HistGradientBoostingClassifier

        x = self.matrix(samples)
        y = np.array([s.label for s in samples])
        cat = np.zeros(len(FEATURES), dtype=bool)
        cat[-2:] = True
        self.clf = HistGradientBoostingClassifier(max_iter=self.max_iter, learning_rate=self.learning_rate,
                                                  categorical_features=cat, random_state=self.seed,
                                                  early_stopping=False)
        with _one_thread():
            self.clf.fit(x, y)
        return self

    def predict(self, samples) -> np.ndarray:
        """``(S,)`` P(suitable)."""
        x = self.matrix(samples)
        with _one_thread():
            return self.clf.predict_proba(x)[:, 1]


def _one_thread():
    """One OpenMP thread for the booster: on a shared 2-core machine its parallel loops stall
    (measured 121 s with the default threads under load against 9 s with one)."""
    from threadpoolctl import threadpool_limits

    return threadpool_limits(limits=1, user_api="openmp")
