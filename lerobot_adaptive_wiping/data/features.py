"""Feature schemas of our LeRobotDataset (v3.0) datasets, and their validation.

Two kinds of dataset:

* ``exploration``: one exploratory action per episode, 400 frames at 100 fps (robot base frame, on the
  exploration pad): the FT reading, the TCP position, the commanded TCP position and the sponge's parameters.
* ``demonstration``: wiping demonstrations at the control rate, in the env's conventions (task frame), so a
  policy trained on them runs in the env unchanged: TCP position, FT reading, the FT readings of the last
  ``FT_HISTORY`` steps, the sponge's exploration
  (repeated every frame; named ``observation.*`` so that LeRobot's processors keep it), the action
  ``[x, y, dz]`` (dz = the intended normal displacement to the next step), the true contact force, the
  sponge's parameters and the demonstrator's target force.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from gym_adaptive_wiping.simulation import EXPLORATION_SAMPLES, SAMPLE_HZ

FT_NAMES = ["fx", "fy", "fz", "tx", "ty", "tz"]
SPONGE_NAMES = ["stiffness", "friction", "width", "damping"]
OBS_STATE = "observation.state"
OBS_FT = "observation.force_torque"
OBS_EXPLORATION = "observation.exploration"
OBS_FT_HISTORY = "observation.ft_history"
ACTION = "action"
# FT readings of the last FT_HISTORY control steps, oldest first, the current one last; steps before the
# episode start repeat the first reading. Stored per frame so that training needs no observation delta
# window (which LeRobot would apply to every observation key, the (400, 6) exploration included).
FT_HISTORY = 20

EXPLORATION_FPS = int(SAMPLE_HZ)
EXPLORATION_FEATURES = {
    OBS_FT: {"dtype": "float32", "shape": (6,), "names": FT_NAMES},
    OBS_STATE: {"dtype": "float32", "shape": (3,), "names": ["x", "y", "z"]},
    ACTION: {"dtype": "float32", "shape": (3,), "names": ["x", "y", "z"]},
    "sponge_params": {"dtype": "float32", "shape": (4,), "names": SPONGE_NAMES},
}

DEMONSTRATION_FEATURES = {
    OBS_STATE: {"dtype": "float32", "shape": (3,), "names": ["x", "y", "z"]},
    OBS_FT: {"dtype": "float32", "shape": (6,), "names": FT_NAMES},
    OBS_FT_HISTORY: {"dtype": "float32", "shape": (FT_HISTORY, 6), "names": ["step", "channel"]},
    OBS_EXPLORATION: {"dtype": "float32", "shape": (EXPLORATION_SAMPLES, 6), "names": ["sample", "channel"]},
    ACTION: {"dtype": "float32", "shape": (3,), "names": ["x", "y", "dz"]},
    "contact_force": {"dtype": "float32", "shape": (1,), "names": ["normal_force"]},
    "sponge_params": {"dtype": "float32", "shape": (4,), "names": SPONGE_NAMES},
    "reference_force": {"dtype": "float32", "shape": (1,), "names": ["target_force"]},
}

# What policy training reads: a dataset recorded on a real robot (lerobot-record) needs these, in the same
# conventions; its other features (cameras, joint states, ...) are allowed and ignored.
ROBOT_DEMONSTRATION_FEATURES = {k: DEMONSTRATION_FEATURES[k] for k in (OBS_FT, OBS_FT_HISTORY, OBS_EXPLORATION, ACTION)}

KINDS = {
    "exploration": EXPLORATION_FEATURES,
    "demonstration": DEMONSTRATION_FEATURES,
    "robot": ROBOT_DEMONSTRATION_FEATURES,
}
OPEN_KINDS = {"robot"}  # schemas that allow features of their own


class DatasetSchemaError(ValueError):
    """A dataset does not match what our tools expect; the message names the dataset and the feature."""


LEROBOT_FEATURES = ("timestamp", "frame_index", "episode_index", "index", "task_index")


def validate_features(name: str, features: dict, kind: str, fps: int | None = None, expected_fps=None) -> None:
    """Check a dataset's feature dict (``meta.features``) and fps against the schema of ``kind``."""
    if kind not in KINDS:
        raise ValueError(f"unknown dataset kind {kind!r}; expected one of {sorted(KINDS)}")
    extra = sorted(set(features) - set(KINDS[kind]) - set(LEROBOT_FEATURES))
    if extra and kind not in OPEN_KINDS:
        raise DatasetSchemaError(
            f"dataset {name}: unexpected feature {extra[0]!r} (not in the {kind} schema; all unexpected: {extra})"
        )
    for key, spec in KINDS[kind].items():
        if key not in features:
            raise DatasetSchemaError(f"dataset {name}: missing feature {key!r} (expected {spec})")
        got = features[key]
        if got.get("dtype") != spec["dtype"]:
            raise DatasetSchemaError(
                f"dataset {name}: feature {key!r} has dtype {got.get('dtype')!r}, expected {spec['dtype']!r}"
            )
        if tuple(got.get("shape", ())) != tuple(spec["shape"]):
            raise DatasetSchemaError(
                f"dataset {name}: feature {key!r} has shape {tuple(got.get('shape', ()))}, "
                f"expected {tuple(spec['shape'])}"
            )
    if expected_fps is not None and fps != expected_fps:
        raise DatasetSchemaError(f"dataset {name}: fps is {fps}, expected {expected_fps}")


def check_files(root) -> None:
    """Every parquet file of a dataset must open (footer and schema readable): a truncated or corrupt file
    is named before LeRobot or ``datasets`` fail deep inside their loaders."""
    import pyarrow.parquet as pq

    root = Path(root)
    for path in sorted(root.rglob("*.parquet")):
        try:
            pq.ParquetFile(path).metadata  # noqa: B018  (reading the footer is the check)
        except Exception as exc:  # pyarrow raises ArrowInvalid/OSError variants
            raise DatasetSchemaError(
                f"dataset {root}: {path.relative_to(root)} is truncated or corrupt ({type(exc).__name__}: {exc})"
            ) from exc


def validate_values(name: str, key: str, values: np.ndarray) -> None:
    """Reject NaN/inf values with the dataset, feature and first bad index in the message."""
    arr = np.asarray(values)
    if not np.isfinite(arr).all():
        first = np.argwhere(~np.isfinite(arr))[0].tolist()
        raise DatasetSchemaError(f"dataset {name}: feature {key!r} contains NaN/inf (first at index {first})")


def validate_dataset(dataset, kind: str, expected_fps: int | None = None) -> None:
    """Validate a loaded ``LeRobotDataset``: schema, fps, non-empty episodes and finite values."""
    meta = dataset.meta
    name = getattr(meta, "repo_id", str(getattr(meta, "root", "?")))
    validate_features(name, meta.features, kind, meta.fps, expected_fps)
    if meta.total_episodes == 0 or meta.total_frames == 0:
        raise DatasetSchemaError(f"dataset {name}: has no episodes")
    table = dataset.hf_dataset.with_format("numpy")
    for key in KINDS[kind]:
        validate_values(name, key, np.asarray(table[key]))
    lengths = np.bincount(np.asarray(table["episode_index"]))
    if (lengths[lengths > 0] < 2).any() or (lengths == 0).any():
        raise DatasetSchemaError(f"dataset {name}: has empty or single-frame episodes (lengths {lengths.tolist()})")
    if kind == "exploration" and not (lengths == EXPLORATION_SAMPLES).all():
        bad = int(np.flatnonzero(lengths != EXPLORATION_SAMPLES)[0])
        raise DatasetSchemaError(
            f"dataset {name}: exploration episode {bad} has {lengths[bad]} frames, expected {EXPLORATION_SAMPLES}"
        )


def stats_checksum(stats: dict) -> str:
    """A short, rounding-tolerant fingerprint of dataset statistics (for regeneration checks)."""
    import hashlib

    parts = []
    for key in sorted(stats):
        for stat in ("mean", "std", "min", "max"):
            if stat in stats[key]:
                values = np.asarray(stats[key][stat], dtype=np.float64).ravel()
                parts.append(f"{key}.{stat}:" + ",".join(f"{v:.4g}" if math.isfinite(v) else "nan" for v in values))
    return hashlib.sha256("\n".join(parts).encode()).hexdigest()[:16]
