"""The paper's baselines as modes of the policy: open-loop replay and admittance control (Eq. 8)."""

import numpy as np
import pytest
import torch
from policy_helpers import REPO, demo_batches, make_policy

from lerobot_adaptive_wiping.baselines.__main__ import build_admittance
from lerobot_adaptive_wiping.modeling_adaptive_wiping import AdaptiveWipingPolicy

DEMOS_25 = REPO / "datasets" / "demos_normal_2.5hz"


def _obs(pressing, exploration, z=0.04):
    return {
        "observation.force_torque": torch.tensor([[0.0, 0.0, -pressing, 0.0, 0.0, 0.0]]),
        "observation.exploration": torch.as_tensor(exploration, dtype=torch.float32)[None],
        "observation.state": torch.tensor([[0.0, 0.0, z]]),
    }


def _exploration(target_at_1cm: float) -> np.ndarray:
    """A synthetic exploration whose press reads ``target_at_1cm`` N at 1 cm (sample 100 at 1 cm/s, 100 Hz)."""
    x = np.zeros((400, 6), np.float32)
    x[:200, 2] = -target_at_1cm * np.arange(1, 201) / 100.0
    return x


def _spring_loop(policy, k: float, gap: float, steps: int, exploration) -> np.ndarray:
    """A spring surface ``gap`` m below the start: pressing = k * depth; the commanded dz moves the tool."""
    policy.reset()
    z, pressing, history = 0.0, 0.0, []
    for _ in range(steps):
        z += float(policy.select_action(_obs(pressing, exploration))[0, 2])
        pressing = k * max(0.0, -gap - z)
        history.append(pressing)
    return np.array(history)


@pytest.fixture(scope="module")
def policy_25(encoder_dir):
    return make_policy(encoder_dir[0], root=DEMOS_25, control_hz=2.5, ft_filter_cutoff_hz=1.0)


def test_admittance_as_written_bounces_and_the_stable_variant_holds_the_target(policy_25):
    exploration = _exploration(5.0)
    policy_25.config.height_control = "admittance"
    try:
        forces = _spring_loop(policy_25, k=400.0, gap=0.01, steps=40, exploration=exploration)
        assert float(policy_25.admittance_target) == pytest.approx(5.0, rel=0.02)
        late = forces[-20:]
        # 400 N/m is far above the law's 52.5 N/m stability limit at T = 0.4 s: contact is lost and regained
        assert (late == 0).any() and late.max() > 2 * 5.0, late
        policy_25.config.height_control = "admittance_stable"
        forces = _spring_loop(policy_25, k=400.0, gap=0.01, steps=60, exploration=exploration)
        assert (forces[-10:] > 0).all()
        assert np.abs(forces[-10:] - 5.0).max() < 0.1 * 5.0 + 15.0 * 0.03, forces[-10:]  # K x offset remains
    finally:
        policy_25.config.height_control = "ft_loop"


def test_admittance_ignores_the_ft_loop_and_obeys_the_guard(policy_25):
    exploration = _exploration(5.0)
    policy_25.config.height_control = "admittance_stable"
    try:
        policy_25.reset()
        policy_25.select_action(_obs(0.0, exploration))
        dz = float(policy_25.select_action(_obs(200.0, exploration))[0, 2])
        assert dz == pytest.approx(policy_25.config.retract_dz)  # over the force limit: retract
    finally:
        policy_25.config.height_control = "ft_loop"


def test_open_loop_baseline_learns_the_height_and_replays_it_without_ft_feedback(encoder_dir):
    torch.manual_seed(0)
    policy = make_policy(encoder_dir[0], root=DEMOS_25, control_hz=2.5, height_control="open_loop")
    assert policy.trajectory.channels == 3
    batch = next(iter(demo_batches(400, root=DEMOS_25)))
    policy.eval()
    loss0 = float(policy.forward(batch)[0].detach())
    opt = torch.optim.Adam(policy.trajectory.parameters(), lr=2e-2)
    policy.train()
    for _ in range(300):
        loss, info = policy.forward(batch)
        opt.zero_grad()
        loss.backward()
        opt.step()
    policy.eval()
    loss1 = float(policy.forward(batch)[0].detach())
    assert "height_loss" not in info and loss1 < 0.3 * loss0, (loss0, loss1)
    # Replay: the commanded height follows the generated z waypoints, whatever the FT sensor reads.
    exploration = batch["observation.exploration"][0].numpy()
    runs = []
    for pressing in (0.0, 5.0):  # below the force limit: the guard stays out of it
        policy.reset()
        z = [0.04]
        for _ in range(25):  # the robot executes every command (nothing pending for the guard)
            z.append(z[-1] + float(policy.select_action(_obs(pressing, exploration, z=z[-1]))[0, 2]))
        runs.append(np.array(z))
    np.testing.assert_allclose(runs[0], runs[1], atol=1e-7)
    # ... and reaches down to the demonstrated contact height (the demo table is 4 cm below the start)
    demo_z = batch["observation.state"][:, 2].numpy()
    assert runs[0].min() == pytest.approx(np.median(demo_z[batch["frame_index"].numpy() > 10]), abs=0.01)


def test_training_an_admittance_controller_is_refused(policy_25):
    policy_25.config.height_control = "admittance"
    try:
        batch = next(iter(demo_batches(4, root=DEMOS_25)))
        with pytest.raises(ValueError, match="nothing to train"):
            policy_25.forward(batch)
    finally:
        policy_25.config.height_control = "ft_loop"


def test_build_admittance_checkpoint_round_trip_and_errors(policy_25, tmp_path):
    from lerobot.policies.factory import make_pre_post_processors

    src = tmp_path / "ours"
    policy_25.save_pretrained(src)
    pre, post = make_pre_post_processors(policy_25.config, dataset_stats=None)
    pre.save_pretrained(src)
    post.save_pretrained(src)
    out = build_admittance(src, tmp_path / "ac", "paper")
    loaded = AdaptiveWipingPolicy.from_pretrained(out)
    assert loaded.config.height_control == "admittance"
    assert (out / "policy_preprocessor.json").is_file() and "Eq. 8" in (out / "README.md").read_text()
    with pytest.raises(FileExistsError, match="already exists"):
        build_admittance(src, out, "paper")
    with pytest.raises(ValueError, match="FT-loop policy"):
        build_admittance(out, tmp_path / "ac2", "stable")
    with pytest.raises(ValueError, match="variant"):
        build_admittance(src, tmp_path / "ac3", "fast")
    assert not any(p.name.startswith(".ac") for p in tmp_path.iterdir())  # no partial folders left
