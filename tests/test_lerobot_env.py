"""The env as LeRobot sees it: plugin discovery, make_env from the registered config, lerobot's rollout."""

import json
import subprocess
import sys

import numpy as np
import pytest
import torch
from gym_adaptive_wiping.demonstrator import Demonstrator
from gym_adaptive_wiping.simulation import press_force
from torch import nn

from lerobot_adaptive_wiping import AdaptiveWipingEnvConfig


def test_plugin_is_discovered_by_distribution_name():
    """In a fresh interpreter, lerobot's own discovery (not our import) registers the env type."""
    code = (
        "from lerobot.utils.import_utils import register_third_party_plugins;"
        "register_third_party_plugins();"
        "from lerobot.envs.configs import EnvConfig;"
        "import sys; sys.exit(0 if 'adaptive_wiping' in EnvConfig.get_known_choices() else 3)"
    )
    assert subprocess.run([sys.executable, "-c", code], timeout=240).returncode == 0


class ScriptedPolicy(nn.Module):
    """A batch-1 wrapper of the simulated demonstrator with the policy API lerobot's rollout uses.

    It estimates its target from the observed exploration (end of the 20 mm press), as a policy must.
    """

    def __init__(self, control_hz: float, max_dz: float):
        super().__init__()
        self.wiper = Demonstrator(control_hz, max_dz)
        self.started = False

    def reset(self):
        self.started = False

    def select_action(self, batch):
        obs = {
            "force_torque": batch["observation.force_torque"][0].numpy(),
            "exploration": batch["observation.exploration"][0].numpy(),
        }
        if not self.started:
            self.wiper.reset(press_force(obs["exploration"]))
            self.started = True
        return torch.from_numpy(self.wiper(obs)[0])[None]


def _make(**kwargs):
    from lerobot.envs.factory import make_env

    cfg = AdaptiveWipingEnvConfig(**kwargs)
    return cfg, make_env(cfg, n_envs=1)["adaptive_wiping"][0]


@pytest.mark.parametrize("task", ["Wipe-v0", "WipeWall-v0"])
def test_lerobot_rollout_with_a_scripted_policy(task, tmp_path):
    from lerobot.processor import PolicyProcessorPipeline
    from lerobot.processor.converters import policy_action_to_transition, transition_to_policy_action
    from lerobot.scripts.lerobot_eval import rollout

    metrics = tmp_path / "m.jsonl"
    cfg, env = _make(task=task, episode_length_s=6.0, metrics_path=str(metrics), render_mode="")
    assert env.call("_max_episode_steps")[0] == 60
    identity = PolicyProcessorPipeline(steps=[])
    action_identity = PolicyProcessorPipeline(
        steps=[], to_transition=policy_action_to_transition, to_output=transition_to_policy_action
    )
    policy = ScriptedPolicy(cfg.fps, 0.05 / cfg.fps)
    out = rollout(env, policy, identity, identity, identity, action_identity, seeds=[0])
    assert out["done"][0, -1] and out["success"][0].any()
    assert out["reward"].shape[1] == 60 and float(out["reward"][0, 30:].mean()) > 0.8
    line = json.loads(metrics.read_text().splitlines()[0])
    assert line["contact_ratio"] == 1.0 and 0.85 < line["force_ratio"] < 1.15
    env.close()


def test_custom_sponge_and_surface_from_cli_style_json():
    cfg, env = _make(
        sponge='{"stiffness": 500, "friction": 1.2, "width": 0.12}',
        surface='{"family": "table", "height_offset": -0.015, "tilt_deg": 3}',
        episode_length_s=0.5,
        render_mode="rgb_array",
        render_width=64,
        render_height=48,
    )
    obs, info = env.reset(seed=[0])
    assert obs["exploration"].shape == (1, 400, 6)
    assert env.call("task_description")[0] == "wipe the custom surface with the custom sponge"
    assert env.call("task")[0] == "wipe-custom"
    obs, r, term, trunc, info = env.step(np.zeros((1, 3), np.float32))
    assert env.call("render")[0].shape == (48, 64, 3)
    env.close()


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"task": "Mop-v0"}, "env.task='Mop-v0' is not registered"),
        ({"sponge": "{not json"}, "env.sponge: invalid JSON"),
        ({"sponge": "squishy"}, "unknown sponge 'squishy'"),
        ({"surface": '{"family": "ceiling"}'}, "surface.family"),
    ],
)
def test_bad_env_config_is_rejected(kwargs, message):
    with pytest.raises(ValueError, match=message):
        AdaptiveWipingEnvConfig(**kwargs)


def test_features_map_every_feature():
    cfg = AdaptiveWipingEnvConfig()
    assert set(cfg.features) == set(cfg.features_map)
    assert cfg.features_map["agent_pos"] == "observation.state"
    assert cfg.features["exploration"].shape == (400, 6)
