"""Helpers shared by the policy and baseline tests (the ``encoder_dir`` fixture lives in conftest.py)."""

import json
import shutil
from pathlib import Path

import numpy as np
import torch

from lerobot_adaptive_wiping import AdaptiveWipingConfig
from lerobot_adaptive_wiping.modeling_adaptive_wiping import AdaptiveWipingPolicy

REPO = Path(__file__).resolve().parents[1]
DEMOS = REPO / "datasets" / "demos_normal_10hz"


def features(mode, state=False):
    from lerobot.configs import FeatureType, PolicyFeature

    inputs = {"observation.force_torque": PolicyFeature(FeatureType.STATE, (6,))}
    if mode == "policy":
        inputs["observation.exploration"] = PolicyFeature(FeatureType.STATE, (400, 6))
        inputs["observation.ft_history"] = PolicyFeature(FeatureType.STATE, (20, 6))
    if state:
        inputs["observation.state"] = PolicyFeature(FeatureType.STATE, (3,))
    return inputs, {"action": PolicyFeature(FeatureType.ACTION, (3,))}


def exploration_stats(n=16, seed=0):
    rng = np.random.default_rng(seed)
    return rng.normal(0, 5, (n, 400, 6)).astype(np.float32)


def train_encoder(out_dir):
    """A small pre-trained encoder: the VAE fitted for a few hundred steps on simulated explorations."""
    from gym_adaptive_wiping.simulation import WipingSimulation
    from gym_adaptive_wiping.sponges import SpongeRanges

    torch.manual_seed(0)
    sim, rng = WipingSimulation(), np.random.default_rng(0)
    x = torch.as_tensor(np.stack([sim.explore(SpongeRanges.scene().sample(rng)) for _ in range(48)]))
    inputs, outputs = features("pretrain")
    cfg = AdaptiveWipingConfig(mode="pretrain", device="cpu", input_features=inputs, output_features=outputs)
    stats = {"observation.force_torque": {"min": x.amin(dim=(0, 1)).numpy(), "max": x.amax(dim=(0, 1)).numpy()}}
    policy = AdaptiveWipingPolicy(cfg, dataset_stats=stats)
    opt = torch.optim.Adam(policy.get_optim_params(), lr=3e-3)
    losses = []
    policy.train()
    for _ in range(300):
        loss, info = policy.forward({"observation.force_torque": x})
        opt.zero_grad()
        loss.backward()
        opt.step()
        losses.append(info["recon_mse"])
    out = Path(out_dir) / "pretrained_model"
    policy.save_pretrained(out)
    return out, losses, x


def make_policy(encoder, root=DEMOS, **overrides):
    from lerobot.datasets.lerobot_dataset import LeRobotDatasetMetadata

    meta = LeRobotDatasetMetadata("local/demos", root=root)
    inputs, outputs = features("policy", state=overrides.get("height_control") == "open_loop")
    cfg = AdaptiveWipingConfig(
        mode="policy",
        device="cpu",
        sponge_encoder_path=str(encoder),
        input_features=inputs,
        output_features=outputs,
        **overrides,
    )
    return AdaptiveWipingPolicy(cfg, dataset_stats=meta.stats, dataset_meta=meta)


def demo_batches(batch_size=64, root=DEMOS):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    ds = LeRobotDataset("local/demos", root=root)
    return torch.utils.data.DataLoader(
        ds, batch_size=batch_size, shuffle=True, generator=torch.Generator().manual_seed(0)
    )


def retyped_checkpoint(src: Path, dst: Path, policy_type: str) -> Path:
    """A copy of checkpoint ``src`` at ``dst`` whose config.json claims another policy type."""
    shutil.copytree(src, dst)
    cfg = json.loads((dst / "config.json").read_text())
    cfg["type"] = policy_type
    (dst / "config.json").write_text(json.dumps(cfg))
    return dst
