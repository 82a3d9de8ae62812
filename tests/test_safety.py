"""The force guard and the tool check: per-episode limits, capped steps, retreat, rigid tools."""

import logging

import numpy as np
import pytest
import torch
from policy_helpers import REPO, make_policy

from lerobot_adaptive_wiping.modeling_adaptive_wiping import ToolCheckError, press_profile

DEMOS_25 = REPO / "datasets" / "demos_normal_2.5hz"


def exploration(end_force: float, contact_mm: float = 2.0) -> np.ndarray:
    """A press that is linear from ``contact_mm`` to 20 mm, reaching ``end_force`` N (Fz reads negative)."""
    x = np.zeros((400, 6), np.float32)
    depth = np.arange(1, 201) / 10.0  # mm
    x[:200, 2] = -end_force * np.clip((depth - contact_mm) / (20.0 - contact_mm), 0, None)
    return x


def obs(pressing, expl, xy=(0.01, -0.02), z=0.04):
    return {
        "observation.force_torque": torch.tensor([[0.0, 0.0, -pressing, 0.0, 0.0, 0.0]]),
        "observation.exploration": torch.as_tensor(expl)[None],
        "observation.state": torch.tensor([[xy[0], xy[1], z]]),
    }


@pytest.fixture(scope="module")
def policy(encoder_dir):
    return make_policy(encoder_dir[0], root=DEMOS_25, control_hz=2.5, ft_filter_cutoff_hz=1.0)


def test_press_profile_reads_the_end_force_and_the_stiffest_slope():
    end, slope = press_profile(exploration(18.0, contact_mm=2.0))
    assert end == pytest.approx(18.0 * (19.7 - 2.0) / 18.0, rel=0.02)  # mean of the last 5 samples
    assert slope == pytest.approx(18.0 / 0.018, rel=0.02)  # N/m
    assert press_profile(np.zeros((400, 6)))[1] == 200.0  # floored: no press, no infinite step
    clean = exploration(18.0)
    spiked = clean.copy()
    spiked[[40, 90, 91, 150], 2] -= 50.0  # FT spikes of 50 N, one of them two samples long
    (end, slope), (end_clean, slope_clean) = press_profile(spiked), press_profile(clean)
    assert end == pytest.approx(end_clean) and slope == pytest.approx(slope_clean, rel=0.15)  # raw: ~26x


def test_force_limit_comes_from_the_demonstrations_and_the_sponge(policy):
    demo_max = float(policy.demo_max_pressing)
    assert 15 < demo_max < 40  # the normal sponge's demonstrations peak at ~23 N
    policy.reset()
    policy.select_action(obs(0.0, exploration(5.0)))
    assert float(policy.force_limit) == pytest.approx(1.25 * demo_max)  # soft sponge: the demos' maximum rules
    policy.reset()
    policy.select_action(obs(0.0, exploration(40.0)))
    assert float(policy.force_limit) == pytest.approx(1.25 * 2.0 * press_profile(exploration(40.0))[0])


def test_downward_steps_are_capped_by_the_force_they_would_add(policy):
    policy.config.height_control = "admittance_stable"  # its approach commands a fixed 12 mm step at 2.5 Hz
    try:
        stiff = exploration(40.0, contact_mm=19.0)  # 40 N over the last 1 mm: 40 N/mm
        policy.reset()
        dz = float(policy.select_action(obs(0.5, stiff))[0, 2])
        limit, slope = float(policy.force_limit), press_profile(stiff)[1]
        assert dz == pytest.approx(-(limit - 0.5) / slope, rel=1e-4)  # would reach exactly the limit
        assert policy.guard_stats["capped_steps"] == 1
        policy.reset()
        dz_soft = float(policy.select_action(obs(0.5, exploration(40.0)))[0, 2])
        assert dz_soft == pytest.approx(-0.012)  # a soft slope leaves the approach step alone
    finally:
        policy.config.height_control = "ft_loop"


def test_commanded_motion_not_yet_executed_counts_against_the_budget(policy):
    """The robot low-pass filters its references: what was commanded but not yet done still becomes force."""
    policy.config.height_control = "admittance_stable"  # a fixed 12 mm approach step, capped by the guard
    try:
        stiff = exploration(40.0, contact_mm=19.0)
        policy.reset()
        dz1 = float(policy.select_action(obs(0.5, stiff, z=0.04))[0, 2])
        budget = (float(policy.force_limit) - 0.5) / press_profile(stiff)[1]
        assert dz1 == pytest.approx(-budget, rel=1e-4)
        dz2 = float(policy.select_action(obs(0.5, stiff, z=0.04))[0, 2])  # nothing executed yet: no more press
        assert dz2 == pytest.approx(0.0, abs=1e-6)
        dz3 = float(policy.select_action(obs(0.5, stiff, z=0.04 + dz1))[0, 2])  # executed: the budget is back
        assert dz3 == pytest.approx(-budget, rel=1e-3)
        dz4 = float(policy.select_action(obs(0.5, stiff, z=0.04))[0, 2])  # stuck: 2 budgets pending, lift one
        assert dz4 == pytest.approx(budget, rel=1e-3)
        for _ in range(3):  # stuck far above its commands: the lift never exceeds the speed bound
            dz = float(policy.select_action(obs(0.5, stiff, z=0.10))[0, 2])
            assert 0 < dz <= policy.config.max_dz + 1e-9
    finally:
        policy.config.height_control = "ft_loop"


def test_over_the_limit_the_policy_retracts_and_stops_sliding(policy):
    e = exploration(12.0)
    policy.reset()
    a0 = policy.select_action(obs(0.0, e))
    a1 = policy.select_action(obs(500.0, e))
    assert float(a1[0, 2]) == pytest.approx(policy.config.retract_dz)
    torch.testing.assert_close(a1[0, :2], a0[0, :2])  # planar target held
    assert policy.guard_stats["retract_steps"] == 1


def test_rigid_tool_is_capped_or_refused(policy, caplog):
    brick = exploration(330.0, contact_mm=19.5)
    with caplog.at_level(logging.WARNING):
        policy.reset()
        a = policy.select_action(obs(0.0, brick, xy=(0.01, -0.02)))
    assert "tool check" in caplog.text and policy.guard_stats["tool_check_failed"]
    assert float(policy.force_limit) == pytest.approx(1.25 * float(policy.demo_max_pressing))
    np.testing.assert_allclose(a[0, :2].numpy(), [0.01, -0.02], atol=1e-6)  # no sliding in capped mode
    policy.config.tool_check = "refuse"
    try:
        policy.reset()
        with pytest.raises(ToolCheckError, match=r"reached 198\.0 N, above tool_max_press_force=60"):
            policy.select_action(obs(0.0, brick))
    finally:
        policy.config.tool_check = "cap"


def test_fixed_limit_overrides_the_derived_one(policy):
    policy.config.max_press_force = 33.0
    try:
        policy.reset()
        policy.select_action(obs(0.0, exploration(40.0)))
        assert float(policy.force_limit) == 33.0
    finally:
        policy.config.max_press_force = None
