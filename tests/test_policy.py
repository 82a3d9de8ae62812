"""The adaptive_wiping policy: shapes, learning, save/load, deployment behaviour, bad input, lerobot CLIs."""

import json
import math
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import torch
from policy_helpers import DEMOS, REPO, demo_batches, features, make_policy, retyped_checkpoint  # noqa: F401

from lerobot_adaptive_wiping import AdaptiveWipingConfig
from lerobot_adaptive_wiping.modeling_adaptive_wiping import AdaptiveWipingPolicy, EncoderLoadError


def test_vae_pretraining_loss_falls(encoder_dir):
    _, losses, _ = encoder_dir
    assert np.mean(losses[-20:]) < 0.5 * np.mean(losses[:20])


def _full_batch_losses(policy, batch):
    """Eval-mode (no dropout) height and trajectory losses over the whole dataset."""
    policy.eval()
    with torch.no_grad():
        _, info = policy.forward(batch)
    policy.train()
    return info["height_loss"], info["trajectory_loss"]


def test_policy_losses_fall_and_fit_the_demonstrations(encoder_dir):
    torch.manual_seed(0)
    policy = make_policy(encoder_dir[0])
    assert not any(p.requires_grad for p in policy.sponge_vae.parameters()), "the encoder must be frozen"
    frozen = {k: v.clone() for k, v in policy.sponge_vae.state_dict().items()}
    everything = next(iter(demo_batches(800)))
    height0, traj0 = _full_batch_losses(policy, everything)
    # a larger step for the single linear trajectory layer so that 12 epochs reach its floor (a fit test,
    # not the paper's schedule, which the main job runs)
    opt = torch.optim.Adam(
        [{"params": policy.ft_loop.parameters(), "lr": 1e-3}, {"params": policy.trajectory.parameters(), "lr": 2e-2}]
    )
    policy.train()
    for _epoch in range(12):
        for batch in demo_batches():
            loss, _ = policy.forward(batch)
            opt.zero_grad()
            loss.backward()
            opt.step()
    height, traj = _full_batch_losses(policy, everything)
    assert height < 0.5 * height0 and traj < 0.5 * traj0, (height0, height, traj0, traj)
    # The trajectory decoder sees one sponge (a constant latent): the best it can do is the per-waypoint mean
    # of the demonstrations, whose MSE is the floor.
    target = policy.action_norm(everything["action"])[:, :2]
    k = (everything["timestamp"] / 0.4).round().long()
    on_grid = ((everything["timestamp"] / 0.4 - k).abs() < 1e-3) & (k < 25)
    means = torch.stack([target[on_grid & (k == i)].mean(dim=0) for i in range(25)])
    floor = float(((target[on_grid] - means[k[on_grid]]) ** 2).mean())
    assert traj < 1.3 * floor + 1e-3, (traj, floor)
    # fits: predicted dz explains the labels on the training set
    policy.eval()
    with torch.no_grad():
        z = policy.sponge_vae.latent_mean(everything["observation.exploration"])
        pred = policy._dz_normalised(everything["observation.ft_history"], z)
    dz = policy.action_norm(everything["action"])[:, 2]
    r2 = 1 - ((pred - dz) ** 2).mean() / dz.var()
    assert r2 > 0.6, f"dz fit R^2={float(r2):.2f}"
    assert all(torch.equal(v, policy.sponge_vae.state_dict()[k]) for k, v in frozen.items())


def test_forward_and_backward_shapes(encoder_dir):
    policy = make_policy(encoder_dir[0])
    batch = next(iter(demo_batches(8)))
    loss, info = policy.forward(batch)
    assert loss.dim() == 0 and torch.isfinite(loss)
    loss.backward()
    assert all(p.grad is not None for p in policy.ft_loop.parameters())


def _observation(ft, exploration):
    return {
        "observation.force_torque": torch.as_tensor(ft, dtype=torch.float32)[None],
        "observation.exploration": torch.as_tensor(exploration, dtype=torch.float32)[None],
        "observation.state": torch.zeros(1, 3),
    }


def test_save_and_load_round_trip_gives_identical_actions(encoder_dir, tmp_path):
    policy = make_policy(encoder_dir[0])
    policy.eval()
    policy.save_pretrained(tmp_path / "ckpt")
    assert sorted(p.name for p in (tmp_path / "ckpt").iterdir()) == ["config.json", "model.safetensors"]
    loaded = AdaptiveWipingPolicy.from_pretrained(tmp_path / "ckpt")
    loaded.eval()
    exploration = encoder_dir[2][0].numpy()
    rng = np.random.default_rng(0)
    for p in (policy, loaded):
        p.reset()
    for _ in range(12):
        ft = rng.normal(0, 3, 6)
        a, b = policy.select_action(_observation(ft, exploration)), loaded.select_action(_observation(ft, exploration))
        assert torch.equal(a, b) and a.shape == (1, 3)


def test_force_guard_and_dz_bound(encoder_dir):
    policy = make_policy(encoder_dir[0], max_press_force=20.0, retract_speed=0.02, max_normal_speed=0.04)
    policy.eval()
    exploration = encoder_dir[2][0].numpy()
    policy.reset()
    for ft_z in (0.0, -5.0, -10.0):
        a = policy.select_action(_observation([0, 0, ft_z, 0, 0, 0], exploration))
        assert abs(float(a[0, 2])) <= 0.004 + 1e-9
    a = policy.select_action(_observation([0, 0, -45.0, 0, 0, 0], exploration))  # pressing 45 N > 20 N
    assert math.isclose(float(a[0, 2]), 0.002, rel_tol=1e-6)


def test_nan_reading_gives_a_safe_action_with_a_warning(encoder_dir, caplog):
    policy = make_policy(encoder_dir[0])
    policy.eval()
    exploration = encoder_dir[2][0].numpy()
    policy.reset()
    first = policy.select_action(_observation([0, 0, -3.0, 0, 0, 0], exploration))
    with caplog.at_level("WARNING"):
        a = policy.select_action(_observation([np.nan] * 6, exploration))
    assert torch.isfinite(a).all() and policy.nan_readings == 1
    assert "non-finite FT reading" in caplog.text
    assert first.shape == a.shape


def test_reset_clears_the_queue(encoder_dir):
    policy = make_policy(encoder_dir[0])
    policy.eval()
    exploration = encoder_dir[2][0].numpy()
    policy.reset()
    a1 = [policy.select_action(_observation([0, 0, -2.0 * i, 0, 0, 0], exploration)) for i in range(4)]
    policy.reset()
    a2 = [policy.select_action(_observation([0, 0, -2.0 * i, 0, 0, 0], exploration)) for i in range(4)]
    assert all(torch.equal(x, y) for x, y in zip(a1, a2, strict=True))


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"mode": "finetune"}, "mode must be one of"),
        ({"ft_window": 0}, "ft_window must be a positive integer, got 0"),
        ({"ft_window": 30}, "must not exceed ft_history"),
        ({"vae_dropout": 1.5}, "vae_dropout must be in"),
        ({"ft_filter_cutoff_hz": 9.0, "control_hz": 10.0}, "ft_filter_cutoff_hz=9.0 must be in"),
        ({"ft_inputs": "torque"}, "ft_inputs must be one of"),
        ({"max_normal_speed": -1.0}, "max_normal_speed must be a positive finite number, got -1.0"),
        ({"vae_kl_reduction": "max"}, "vae_kl_reduction must be one of"),
    ],
)
def test_bad_config_values_are_rejected_with_the_value(kwargs, message):
    with pytest.raises(ValueError, match=message):
        AdaptiveWipingConfig(**kwargs)


def test_missing_observation_key_is_named(encoder_dir):
    policy = make_policy(encoder_dir[0])
    policy.eval()
    with pytest.raises(KeyError, match="observation.exploration"):
        policy.select_action({"observation.force_torque": torch.zeros(1, 6)})
    with pytest.raises(ValueError, match=r"observation.force_torque must have shape \(B, 6\)"):
        policy.select_action(
            {"observation.force_torque": torch.zeros(1, 5), "observation.exploration": torch.zeros(1, 400, 6)}
        )


def test_missing_features_in_the_dataset_are_named():
    inputs, outputs = features("policy")
    del inputs["observation.exploration"]
    with pytest.raises(ValueError, match="needs the input feature 'observation.exploration'"):
        AdaptiveWipingPolicy(
            AdaptiveWipingConfig(mode="policy", input_features=inputs, output_features=outputs, sponge_encoder_path="x")
        )


def test_bad_encoder_checkpoints_are_rejected_clearly(encoder_dir, tmp_path):
    good = encoder_dir[0]
    truncated = tmp_path / "truncated"
    shutil.copytree(good, truncated)
    data = (truncated / "model.safetensors").read_bytes()
    (truncated / "model.safetensors").write_bytes(data[: len(data) // 2])
    with pytest.raises(EncoderLoadError, match="unreadable"):
        make_policy(truncated)
    other = retyped_checkpoint(good, tmp_path / "other_type", "act")
    with pytest.raises(EncoderLoadError, match="config type is 'act'"):
        make_policy(other)
    mismatch = tmp_path / "mismatch"
    shutil.copytree(good, mismatch)
    cfg = json.loads((mismatch / "config.json").read_text())
    cfg["latent_dim"] = 7
    (mismatch / "config.json").write_text(json.dumps(cfg))
    with pytest.raises(EncoderLoadError, match="latent_dim=7 but this policy has 5"):
        make_policy(mismatch)
    with pytest.raises(EncoderLoadError, match="neither a local checkpoint folder"):
        make_policy(tmp_path / "does_not_exist")


def test_checkpoint_whose_weights_do_not_match_its_config_is_rejected(encoder_dir, tmp_path):
    policy = make_policy(encoder_dir[0])
    policy.save_pretrained(tmp_path / "ckpt")
    cfg = json.loads((tmp_path / "ckpt" / "config.json").read_text())
    cfg["tcn_channels"] = 32
    (tmp_path / "ckpt" / "config.json").write_text(json.dumps(cfg))
    with pytest.raises(RuntimeError, match="size mismatch"):
        AdaptiveWipingPolicy.from_pretrained(tmp_path / "ckpt", strict=True)


def _cli(args, timeout=600):
    env = {"HF_HUB_OFFLINE": "1", "MUJOCO_GL": "egl", "PATH": str(Path(sys.executable).parent) + ":/usr/bin:/bin"}
    import os

    env = {**os.environ, **env}
    return subprocess.run(args, cwd=REPO, env=env, capture_output=True, text=True, timeout=timeout)


@pytest.mark.slow
def test_lerobot_train_both_stages_and_lerobot_eval(tmp_path):
    """lerobot-train (pre-training on generated explorations, then policy training on the shipped demos)
    and lerobot-eval, unchanged, with no extra flags."""
    from lerobot_adaptive_wiping.data import generate

    bin_dir = Path(sys.executable).parent
    expl = tmp_path / "expl"
    generate.generate_exploration(expl, "local/expl", generate.ExplorationJob(seed=0), num_episodes=12, num_workers=2)
    r = _cli(
        [
            str(bin_dir / "lerobot-train"),
            "--config_path=configs/pretrain_sponge_vae.json",
            f"--dataset.root={expl}",
            "--steps=20",
            "--save_freq=20",
            f"--output_dir={tmp_path / 'pre'}",
        ]
    )
    assert r.returncode == 0, r.stderr[-3000:]
    encoder = tmp_path / "pre" / "checkpoints" / "last" / "pretrained_model"
    r = _cli(
        [
            str(bin_dir / "lerobot-train"),
            "--config_path=configs/train_policy_10hz.json",
            f"--policy.sponge_encoder_path={encoder}",
            "--steps=20",
            "--save_freq=20",
            "--batch_size=32",
            f"--output_dir={tmp_path / 'pol'}",
        ]
    )
    assert r.returncode == 0, r.stderr[-3000:]
    ckpt = tmp_path / "pol" / "checkpoints" / "last" / "pretrained_model"
    assert (ckpt / "model.safetensors").is_file() and (ckpt / "policy_preprocessor.json").is_file()
    metrics = tmp_path / "eval" / "metrics.jsonl"
    r = _cli(
        [
            str(bin_dir / "lerobot-eval"),
            f"--policy.path={ckpt}",
            "--env.type=adaptive_wiping",
            "--eval.n_episodes=1",
            "--eval.batch_size=1",
            "--env.episode_length_s=3",
            "--policy.device=cpu",
            f"--env.metrics_path={metrics}",
            f"--output_dir={tmp_path / 'eval'}",
        ]
    )
    assert r.returncode == 0, r.stderr[-3000:]
    info = json.loads((tmp_path / "eval" / "eval_info.json").read_text())
    assert info["overall"]["n_episodes"] == 1
    line = json.loads(metrics.read_text().splitlines()[0])
    assert line["episode_steps"] == 30 and 0.0 <= line["contact_ratio"] <= 1.0
    # the episode's video (PyAV must be installed: lerobot-eval's writer thread fails silently without it)
    import av

    (video,) = info["overall"]["video_paths"]
    with av.open(video) as container:
        frames = [f.to_ndarray(format="rgb24") for f in container.decode(video=0)]
    assert len(frames) == 30 and frames[0].shape == (240, 320, 3)
    strip = frames[-1][-60:].astype(float)  # the force strip: a darkened band with the traces over it
    assert strip.mean() < frames[-1][:120].astype(float).mean()


def test_model_card_names_the_paper_the_dataset_and_the_encoder(encoder_dir, monkeypatch):
    from huggingface_hub.repocard import RepoCard

    monkeypatch.setattr(RepoCard, "validate", lambda self, repo_type=None: None)  # the Hub's validator is online
    policy = make_policy(encoder_dir[0])
    card = policy.generate_model_card("me/adaptive_wiping_demos", "adaptive_wiping", None, ["force-torque"])
    text = str(card)
    assert "Adaptive Wiping" in text and "me/adaptive_wiping_demos" in text
    assert str(encoder_dir[0]) in text and "lerobot-eval --policy.path" in text
    # the report's measured figures, the same as results/summary.json says
    from lerobot_adaptive_wiping.experiments.report import headline

    h = headline(json.loads((REPO / "results" / "summary.json").read_text())["main"])
    assert json.loads((REPO / "lerobot_adaptive_wiping" / "reported_results.json").read_text()) == h
    for row in h["rows"]:
        assert f"| {row['method']} | {row['seeds']} | {row['contact_mean']:.0%} |" in text
