"""An in-memory column cache for LeRobotDataset reads of numeric (image-free) datasets.

Why: LeRobot 0.6's reader converts every row through a per-row Python transform. For our data that costs
1.2 ms per demonstration frame (the (400, 6) exploration is in every frame) and 125 ms per whole-episode
exploration sample (400 delta indices), which would make the paper's schedules take hours on a CPU. With
the cache a frame costs ~0.05 ms and a whole-episode sample ~0.1 ms; the values are bit-identical (tested
against LeRobot's own path in ``tests/test_fast_reader.py``).

How: ``install()`` wraps ``DatasetReader._load_hf_dataset`` so that, for datasets whose columns are all
numeric, the reader's ``hf_dataset`` becomes a proxy that answers row reads (``ds[i]``) and delta-window
queries from numpy arrays loaded once; everything else is delegated to the real ``datasets.Dataset``.
Datasets with images, videos or strings are left untouched. ``AdaptiveWipingConfig(fast_dataset_reader=True)``
(the default) installs it; ``uninstall()`` restores LeRobot's reader.
"""

from __future__ import annotations

import logging

import numpy as np
import torch

logger = logging.getLogger(__name__)
_ORIGINAL: dict = {}


class CachedFrames:
    """Read-only proxy of an HF dataset with all (numeric) columns held as tensors."""

    def __init__(self, hf_dataset, episodes, shapes: dict):
        self._hf = hf_dataset
        columns = hf_dataset.format.get("columns") or hf_dataset.column_names
        n = len(hf_dataset)
        self.tensors = {}
        for c in columns:  # straight from Arrow: HF's numpy formatting of a column takes ~30 s per 400k rows
            flat = _flat_numpy(hf_dataset.data.column(c))
            shape = (n,) if flat.size == n else (n, *shapes[c])
            self.tensors[c] = torch.from_numpy(np.ascontiguousarray(flat.reshape(shape)))
        # episode bounds, so that delta windows need no per-sample metadata row read
        self.ep_from = np.asarray(episodes["dataset_from_index"], dtype=np.int64)
        self.ep_to = np.asarray(episodes["dataset_to_index"], dtype=np.int64)

    def __len__(self) -> int:
        return len(self._hf)

    def __getitem__(self, key):
        if isinstance(key, (int, np.integer)):
            return {c: t[int(key)].clone() for c, t in self.tensors.items()}
        return self._hf[key]  # columns, slices and index lists: the real dataset

    def __getattr__(self, name):  # everything else: the real dataset
        return getattr(self._hf, name)


def _flat_numpy(column) -> np.ndarray:
    import pyarrow as pa

    array = column.combine_chunks()
    if isinstance(array.type, pa.ExtensionType):
        array = array.storage
    while pa.types.is_list(array.type) or pa.types.is_fixed_size_list(array.type) or pa.types.is_large_list(array.type):
        array = array.flatten()
    return array.to_numpy(zero_copy_only=False)


def _numeric(hf_dataset) -> bool:
    import datasets

    def ok(feature) -> bool:
        if isinstance(feature, datasets.Value):
            return feature.dtype not in ("string", "large_string", "binary")
        if isinstance(feature, (datasets.Array2D, datasets.Array3D, datasets.Array4D, datasets.Array5D)):
            return True
        if isinstance(feature, (datasets.Sequence, datasets.List, datasets.LargeList)):
            return ok(feature.feature)
        return False

    columns = hf_dataset.format.get("columns") or hf_dataset.column_names
    return all(ok(hf_dataset.features[c]) for c in columns)


def install() -> None:
    """Idempotent; affects only numeric datasets loaded afterwards."""
    from lerobot.datasets.dataset_reader import DatasetReader

    if _ORIGINAL:
        return
    _ORIGINAL["load"] = DatasetReader._load_hf_dataset
    _ORIGINAL["query"] = DatasetReader._query_hf_dataset
    _ORIGINAL["indices"] = DatasetReader._get_query_indices

    def _load_hf_dataset(self):
        hf = _ORIGINAL["load"](self)
        if self._meta.video_keys or self._meta.image_keys or not _numeric(hf):
            return hf
        shapes = {k: tuple(v["shape"]) for k, v in self._meta.features.items()}
        return CachedFrames(hf, self._meta.episodes, shapes)

    def _get_query_indices(self, abs_idx, ep_idx):
        cache = self.hf_dataset
        if not isinstance(cache, CachedFrames):
            return _ORIGINAL["indices"](self, abs_idx, ep_idx)
        start, end = cache.ep_from[ep_idx], cache.ep_to[ep_idx]
        query, padding = {}, {}
        for key, delta in self.delta_indices.items():
            target = abs_idx + np.asarray(delta, dtype=np.int64)
            query[key] = np.clip(target, start, end - 1)
            padding[f"{key}_is_pad"] = torch.from_numpy((target < start) | (target >= end))
        return query, padding

    def _query_hf_dataset(self, query_indices):
        if not isinstance(self.hf_dataset, CachedFrames):
            return _ORIGINAL["query"](self, query_indices)
        result = {}
        for key, q_idx in query_indices.items():
            if key in self._meta.video_keys:
                continue
            if self._absolute_to_relative_idx is not None:
                q_idx = [self._absolute_to_relative_idx[int(i)] for i in q_idx]
            result[key] = self.hf_dataset.tensors[key][torch.as_tensor(q_idx)]  # advanced indexing copies
        return result

    DatasetReader._load_hf_dataset = _load_hf_dataset
    DatasetReader._query_hf_dataset = _query_hf_dataset
    DatasetReader._get_query_indices = _get_query_indices
    logger.info("adaptive_wiping: fast in-memory reader installed for numeric LeRobot datasets")


def uninstall() -> None:
    from lerobot.datasets.dataset_reader import DatasetReader

    if _ORIGINAL:
        DatasetReader._load_hf_dataset = _ORIGINAL.pop("load")
        DatasetReader._query_hf_dataset = _ORIGINAL.pop("query")
        DatasetReader._get_query_indices = _ORIGINAL.pop("indices")
