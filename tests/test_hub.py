"""Hub round trips, offline: LeRobot's own push code runs up to the HTTP boundary (``hub_mock/sitecustomize.py``
copies into a local folder), and the pushed folder, laid out as the local Hub cache, loads by repo id."""

import os
import shutil
import subprocess
import sys

import pytest
from hub_helpers import as_hub_cache, hub_calls, hub_env
from policy_helpers import REPO

BIN = REPO / ".venv" / "bin"


def _tool(name: str) -> str:
    return str(BIN / name) if (BIN / name).exists() else name


def test_dataset_push_writes_data_meta_card_and_the_version_tag(tmp_path):
    hub, root = tmp_path / "hub", tmp_path / "demos"
    hub.mkdir()
    shutil.copytree(REPO / "datasets" / "demos_normal_10hz", root)
    out = subprocess.run(
        [_tool("adaptive-wiping-data"), "push", "--root", str(root), "--repo-id", "me/aw_demos", "--private"],
        env=hub_env(hub), capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    pushed = hub / "datasets" / "me" / "aw_demos"
    assert (pushed / "meta" / "info.json").is_file() and list((pushed / "data").rglob("*.parquet"))
    card = (pushed / "README.md").read_text()
    assert "license: apache-2.0" in card and "force-torque" in card and "Simulated wiping demonstrations" in card
    assert "adaptive-wiping" in card and "Adaptive Wiping" in card  # tags, the paper in the citation
    calls = hub_calls(hub)
    assert any(c["call"] == "create_tag" and c["tag"] == "v3.0" for c in calls)  # what LeRobot looks up on pull
    assert any(c["call"] == "create_repo" and c["private"] == "True" for c in calls)
    # pull: LeRobot resolves a repo id under HF_LEROBOT_HOME offline
    lerobot_home = tmp_path / "lerobot_home"
    shutil.copytree(pushed, lerobot_home / "me" / "aw_demos")
    code = "from lerobot.datasets.lerobot_dataset import LeRobotDataset as D; d = D('me/aw_demos'); print(d.num_frames)"
    out = subprocess.run(
        [sys.executable, "-c", code], env={**os.environ, "HF_HUB_OFFLINE": "1", "HF_LEROBOT_HOME": str(lerobot_home)},
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    assert out.stdout.strip().splitlines()[-1] == "800"


@pytest.mark.slow
def test_lerobot_train_pushes_a_complete_policy_that_loads_back_by_repo_id(encoder_dir, tmp_path):
    hub = tmp_path / "hub"
    hub.mkdir()
    out = subprocess.run(
        [
            _tool("lerobot-train"), "--config_path=configs/train_policy_paper_2.5hz.json",
            f"--policy.sponge_encoder_path={encoder_dir[0]}", "--steps=10", "--save_freq=5", "--log_freq=5",
            "--policy.push_to_hub=true", "--policy.repo_id=me/aw_policy", "--save_checkpoint_to_hub=true",
            f"--output_dir={tmp_path / 'train'}",
        ],
        cwd=REPO, env=hub_env(hub), capture_output=True, text=True, timeout=600,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    pushed = hub / "models" / "me" / "aw_policy"
    for name in ("config.json", "model.safetensors", "README.md", "train_config.json", "policy_preprocessor.json",
                 "policy_postprocessor.json"):  # fmt: skip
        assert (pushed / name).is_file(), sorted(p.name for p in pushed.iterdir())
    assert (pushed / "checkpoints" / "000005" / "pretrained_model" / "model.safetensors").is_file()
    card = (pushed / "README.md").read_text()
    assert "Adaptive Wiping" in card and "adaptive_wiping/demos_normal_2.5hz" in card
    # read path: the pushed folder as the local Hub cache, loaded by repo id with HF_HUB_OFFLINE=1
    hf_home = tmp_path / "hf_home"
    as_hub_cache(pushed, hf_home, "me/aw_policy")
    code = f"""
import torch
from lerobot.policies.factory import make_pre_post_processors
from lerobot_adaptive_wiping.modeling_adaptive_wiping import AdaptiveWipingPolicy
obs = {{"observation.force_torque": torch.zeros(1, 6), "observation.exploration": torch.zeros(1, 400, 6),
       "observation.state": torch.tensor([[0.0, 0.0, 0.04]])}}
acts = []
for path in ("me/aw_policy", "{tmp_path / "train" / "checkpoints" / "last" / "pretrained_model"}"):
    p = AdaptiveWipingPolicy.from_pretrained(path); p.eval()
    pre, post = make_pre_post_processors(p.config, pretrained_path=path)
    acts.append(post(p.select_action(pre(dict(obs)))))
print(float((acts[0] - acts[1]).abs().max()))
"""
    out = subprocess.run(
        [sys.executable, "-c", code], env={**os.environ, "HF_HUB_OFFLINE": "1", "HF_HOME": str(hf_home)},
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    assert float(out.stdout.strip().splitlines()[-1]) == 0.0
