"""The in-memory reader returns exactly what LeRobot's own reader returns, windows and padding included."""

from pathlib import Path

import pytest
import torch

from lerobot_adaptive_wiping import fast_reader
from lerobot_adaptive_wiping.data import generate

REPO = Path(__file__).resolve().parents[1]


def _items(root, delta_timestamps, indices):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("local/x", root=root, delta_timestamps=delta_timestamps)
    return ds, [ds[i] for i in indices]


def _same(a, b):
    assert set(a) == set(b)
    for key in a:
        if torch.is_tensor(a[key]):
            assert a[key].dtype == b[key].dtype and torch.equal(a[key], b[key]), key
        else:
            assert a[key] == b[key], key


@pytest.fixture
def lerobot_reader():
    """Run a block with LeRobot's own reader, then restore whatever was installed."""
    was_installed = bool(fast_reader._ORIGINAL)
    fast_reader.uninstall()
    yield
    if was_installed:
        fast_reader.install()


@pytest.mark.parametrize(
    "delta",
    [None, {"observation.force_torque": [-0.4, -0.2, -0.1, 0.0, 0.1], "action": [0.0, 0.5, 1.0]}],
)
def test_demonstration_items_are_identical(delta, lerobot_reader):
    root = REPO / "datasets" / "demos_normal_10hz"
    indices = [0, 1, 57, 99, 100, 450, 799]
    _, reference = _items(root, delta, indices)
    fast_reader.install()
    ds, fast = _items(root, delta, indices)
    assert isinstance(ds.hf_dataset, fast_reader.CachedFrames)
    for a, b in zip(reference, fast, strict=True):
        _same(a, b)


def test_whole_episode_windows_are_identical(tmp_path, lerobot_reader):
    root = tmp_path / "expl"
    generate.generate_exploration(root, "local/x", generate.ExplorationJob(seed=0), num_episodes=3)
    delta = {"observation.force_torque": [i / 100 for i in range(400)]}
    indices = [0, 400, 800, 1199, 650]  # episode starts, the last frame (padded), mid-episode
    _, reference = _items(root, delta, indices)
    fast_reader.install()
    _, fast = _items(root, delta, indices)
    for a, b in zip(reference, fast, strict=True):
        _same(a, b)
    assert fast[3]["observation.force_torque_is_pad"][1:].all()  # past the episode end: padded


def test_returned_rows_are_copies(lerobot_reader):
    fast_reader.install()
    ds, (item,) = _items(REPO / "datasets" / "demos_normal_10hz", None, [3])
    item["observation.force_torque"] += 100.0
    assert not torch.equal(ds[3]["observation.force_torque"], item["observation.force_torque"])
