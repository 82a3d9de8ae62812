import os

os.environ.setdefault("MUJOCO_GL", "egl")
os.environ.setdefault("PYOPENGL_PLATFORM", "egl")
os.environ.setdefault("HF_HUB_OFFLINE", "1")

import numpy as np
import pytest
from gym_adaptive_wiping.simulation import WipingSimulation


@pytest.fixture(scope="module")
def sim() -> WipingSimulation:
    """One compiled scene per test module (sponge and surface are set in place)."""
    return WipingSimulation()


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(0)


@pytest.fixture(scope="module")
def encoder_dir(tmp_path_factory):
    """A small pre-trained encoder: the VAE fitted for a few hundred steps on simulated explorations."""
    from policy_helpers import train_encoder

    return train_encoder(tmp_path_factory.mktemp("enc"))
