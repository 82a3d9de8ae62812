"""Bad input everywhere: corrupt datasets and checkpoints get clear errors; property tests of the numerics."""

import shutil
import subprocess

import numpy as np
import pytest
import torch
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from policy_helpers import DEMOS, REPO, make_policy, retyped_checkpoint

from lerobot_adaptive_wiping.baselines.admittance import AdmittanceGains, AdmittanceLaw, stability_limit
from lerobot_adaptive_wiping.data.cli import main as data_cli
from lerobot_adaptive_wiping.data.features import DEMONSTRATION_FEATURES, DatasetSchemaError, validate_features
from lerobot_adaptive_wiping.modeling_adaptive_wiping import AdaptiveWipingPolicy, CheckpointError
from lerobot_adaptive_wiping.modules import CausalFilter, RangeNormalizer


# ---- datasets ------------------------------------------------------------------------------------------------
def test_truncated_parquet_is_named_and_nothing_is_written(tmp_path, capsys):
    root = tmp_path / "demos"
    shutil.copytree(DEMOS, root)
    data = sorted((root / "data").rglob("*.parquet"))[0]
    data.write_bytes(data.read_bytes()[: data.stat().st_size // 2])
    before = sorted(p.relative_to(root) for p in root.rglob("*"))
    assert data_cli(["validate", "--root", str(root), "--kind", "demonstration"]) == 2
    err = capsys.readouterr().err
    assert str(data.relative_to(root)) in err and "truncated or corrupt" in err
    assert sorted(p.relative_to(root) for p in root.rglob("*")) == before


def test_unexpected_features_are_named():
    features = {k: dict(v) for k, v in DEMONSTRATION_FEATURES.items()}
    features["observation.images.top"] = {"dtype": "video", "shape": (3, 64, 64)}
    with pytest.raises(DatasetSchemaError, match="unexpected feature 'observation.images.top'"):
        validate_features("demo", features, "demonstration")


def test_wrong_fps_is_named(capsys):
    assert data_cli(["validate", "--root", str(DEMOS), "--kind", "demonstration", "--fps", "30"]) == 2
    assert "fps is 10, expected 30" in capsys.readouterr().err


# ---- checkpoints ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="module")
def checkpoint(encoder_dir, tmp_path_factory):
    out = tmp_path_factory.mktemp("ckpt") / "pretrained_model"
    make_policy(encoder_dir[0]).save_pretrained(out)
    return out


def test_truncated_weights_are_named(checkpoint, tmp_path):
    bad = tmp_path / "bad"
    shutil.copytree(checkpoint, bad)
    weights = bad / "model.safetensors"
    weights.write_bytes(weights.read_bytes()[:1000])
    with pytest.raises(CheckpointError, match=r"model\.safetensors.*truncated or corrupt"):
        AdaptiveWipingPolicy.from_pretrained(bad)


def test_a_checkpoint_of_another_policy_type_is_named(checkpoint, tmp_path):
    bad = retyped_checkpoint(checkpoint, tmp_path / "act", "act")
    with pytest.raises(CheckpointError, match="type is 'act', expected 'adaptive_wiping'"):
        AdaptiveWipingPolicy.from_pretrained(bad)
    (bad / "config.json").write_text("{not json")
    with pytest.raises(CheckpointError, match="config.json is not valid JSON"):
        AdaptiveWipingPolicy.from_pretrained(bad)


def test_checkpoints_hold_no_pickles(checkpoint):
    assert not [p for p in checkpoint.rglob("*") if p.suffix in (".pt", ".pth", ".bin", ".pkl")]


# ---- property-based tests ------------------------------------------------------------------------------------
finite = st.floats(-1e3, 1e3, allow_nan=False, width=32)


@settings(max_examples=60, deadline=None)
@given(
    lo=arrays(np.float32, 6, elements=st.floats(-100, 0, width=32)),
    span=arrays(np.float32, 6, elements=st.floats(0.125, 100, width=32)),
    x=arrays(np.float32, (4, 6), elements=finite),
)
def test_range_normalizer_is_invertible_and_clipping_is_bounded(lo, span, x):
    norm = RangeNormalizer(6, 0.0, 0.9)
    norm.fit(lo, lo + span)
    xt = torch.as_tensor(x)
    y = norm(xt)
    assert torch.isfinite(y).all()
    torch.testing.assert_close(norm.inverse(y), xt, atol=2e-2, rtol=1e-4)
    c = norm(xt, clip=True)
    assert float(c.min()) >= 0.0 and float(c.max()) <= 0.9


@settings(max_examples=40, deadline=None)
@given(x=arrays(np.float64, (2, 20, 6), elements=st.floats(-200, 200, allow_nan=False)))
def test_causal_filter_is_finite_causal_and_bounded(x):
    f = CausalFilter(2, 1.0, 10.0)
    y = f(torch.as_tensor(x)).numpy()
    assert np.isfinite(y).all()
    # a 2nd-order Butterworth low-pass overshoots a step by ~4 %; its peak gain on any input is below 1.6
    assert np.abs(y).max() <= 1.6 * np.abs(x).max() + 1e-9
    # causal: changing the last sample changes nothing before it
    x2 = x.copy()
    x2[:, -1] += 50.0
    np.testing.assert_allclose(f(torch.as_tensor(x2)).numpy()[:, :-1], y[:, :-1])


@settings(max_examples=40, deadline=None)
@given(error=st.floats(-50, 50, allow_nan=False), scale=st.floats(0.1, 10))
def test_admittance_law_is_linear_and_settles_at_f_over_k(error, scale):
    gains = AdmittanceGains()
    a, b = AdmittanceLaw(gains), AdmittanceLaw(gains)
    for _ in range(400):
        xa, xb = a.step(error), b.step(scale * error)
    assert xb == pytest.approx(scale * xa, rel=1e-9, abs=1e-12)
    assert xa == pytest.approx(error / gains.stiffness, rel=1e-6, abs=1e-9)


@settings(max_examples=30, deadline=None)
@given(k=st.floats(1.0, 5000.0))
def test_admittance_in_a_spring_loop_is_stable_exactly_below_its_limit(k):
    gains = AdmittanceGains()
    law, force, xs = AdmittanceLaw(gains), 0.0, []
    for _ in range(300):
        x = law.step(force - 5.0)  # the measured force lags one period, as on the robot
        force = -k * x  # a spring contact at x = 0, pressing for x < 0
        xs.append(x)
        if abs(x) > 1e6:
            break
    diverged = abs(xs[-1]) > 1e6 or np.abs(np.diff(xs[-20:])).max() > np.abs(np.diff(xs[100:120])).max() * 1.01
    limit = stability_limit(gains)
    if k < 0.9 * limit:
        assert not diverged and np.abs(np.diff(xs[-20:])).max() < 1e-6
        assert xs[-1] == pytest.approx(-5.0 / (k + gains.stiffness), rel=1e-3)  # settles where F - 5 = -K x
    elif k > 1.1 * limit:
        assert diverged


# ---- interrupted training resumes --------------------------------------------------------------------------
@pytest.mark.slow
def test_lerobot_train_resumes_from_its_last_checkpoint_on_the_same_curve(encoder_dir, tmp_path):
    """Train 40 steps in one go, and 20 + 20 with an interruption: the final losses agree."""
    bin_dir = REPO / ".venv" / "bin"
    lerobot_train = str(bin_dir / "lerobot-train") if (bin_dir / "lerobot-train").exists() else "lerobot-train"
    common = [
        "--config_path=configs/train_policy_paper_2.5hz.json",
        f"--policy.sponge_encoder_path={encoder_dir[0]}",
        "--log_freq=10",
        "--batch_size=16",
    ]

    def run(args):
        out = subprocess.run(
            [lerobot_train, *args], cwd=REPO, capture_output=True, text=True, timeout=600,
            env={**__import__("os").environ, "HF_HUB_OFFLINE": "1"},
        )  # fmt: skip
        assert out.returncode == 0, out.stderr[-3000:]
        return out.stdout + out.stderr

    def losses(log):
        import re

        return {int(k): float(v) for k, v in re.findall(r"step:(\d+) .*? loss:([0-9.]+)", log)}

    full = run([*common, "--steps=40", "--save_freq=20", f"--output_dir={tmp_path / 'full'}"])
    part = tmp_path / "part"
    run([*common, "--steps=20", "--save_freq=20", f"--output_dir={part}"])
    cfg = part / "checkpoints" / "last" / "pretrained_model" / "train_config.json"
    resumed = losses(run([f"--config_path={cfg}", "--resume=true", "--steps=40", "--save_freq=20"]))
    full = losses(full)
    assert sorted(resumed) == [30, 40], resumed  # it went on from step 20, not from scratch
    # same curve: the resumed loss matches the uninterrupted run's (batches differ only by the sampler state)
    assert resumed[40] == pytest.approx(full[40], rel=0.25), (full, resumed)
    assert (part / "checkpoints" / "000040").is_dir()


def test_single_frame_episodes_are_rejected(tmp_path, capsys):
    from lerobot_adaptive_wiping.data import generate

    job = generate.DemonstrationJob(seed=0, sponges=("normal",), fps=10, episode_length_s=0.1)
    root = tmp_path / "short"
    generate.generate_demonstrations(root, "local/short", job, num_episodes=2)
    assert data_cli(["validate", "--root", str(root), "--kind", "demonstration"]) == 2
    assert "empty or single-frame episodes (lengths [1, 1])" in capsys.readouterr().err
