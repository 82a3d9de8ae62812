"""The gymnasium env: API conformance, determinism, every scenario, bounded reward, bad input, rendering."""

import json
import math

import gym_adaptive_wiping
import gymnasium as gym
import numpy as np
import pytest
from gym_adaptive_wiping import NAMED_SPONGES, NAMED_SURFACES, REGISTERED_TASKS, WipingEnv
from gym_adaptive_wiping.demonstrator import run_episode
from gymnasium.utils.env_checker import check_env

TASKS = sorted(REGISTERED_TASKS)


def make(task="Wipe-v0", **kwargs):
    return gym.make(f"gym_adaptive_wiping/{task}", **kwargs)


@pytest.mark.parametrize("task", TASKS)
def test_check_env(task):
    env = make(task, episode_length_s=1.0)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("task", TASKS)
def test_same_seed_same_episode(task):
    def rollout(seed):
        env = make(task, episode_length_s=1.0)
        obs, info = env.reset(seed=seed)
        actions = np.random.default_rng(seed).uniform(env.action_space.low, env.action_space.high, (10, 3))
        out = [obs["agent_pos"], obs["force_torque"], obs["exploration"]]
        rewards = []
        for a in actions:
            obs, r, term, trunc, info = env.step(a.astype(np.float32))
            out += [obs["agent_pos"], obs["force_torque"]]
            rewards.append(r)
        return np.concatenate([o.ravel() for o in out]), np.array(rewards), info

    a, ra, ia = rollout(7)
    b, rb, ib = rollout(7)
    assert np.array_equal(a, b) and np.array_equal(ra, rb)
    assert ia["normal_force_mean"] == ib["normal_force_mean"]


def test_random_sponge_is_seeded():
    env = make("WipeRandomSponge-v0")
    sponges = [env.reset(seed=s)[1]["sponge"] for s in (1, 2, 1)]
    assert sponges[0] == sponges[2] and sponges[0] != sponges[1]
    ranges = gym_adaptive_wiping.SpongeRanges.scene()
    for s in sponges:
        assert ranges.stiffness[0] <= s["stiffness"] <= ranges.stiffness[1]
        assert ranges.friction[0] <= s["friction"] <= ranges.friction[1]


def test_every_named_sponge_and_surface_resets_and_steps():
    env = make(episode_length_s=0.3)
    for surface in NAMED_SURFACES:
        for sponge in NAMED_SPONGES:
            obs, info = env.reset(seed=0, options={"sponge": sponge, "surface": surface})
            assert env.observation_space.contains(obs)
            assert info["reference_force"] > 5.0
            for _ in range(3):
                obs, r, term, trunc, info = env.step(np.array([0.01, 0.0, -0.004], np.float32))
            assert trunc and not term, (surface, sponge, info["physics_error"])
            assert np.isfinite(obs["force_torque"]).all()


def test_reward_is_bounded_and_highest_at_the_reference_force():
    env = make(episode_length_s=3.0)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    rewards = []
    for _ in range(30):
        obs, r, term, trunc, info = env.step(
            rng.uniform(env.action_space.low, env.action_space.high).astype(np.float32)
        )
        rewards.append(r)
        if term or trunc:
            break
    assert all(0.0 <= r <= 1.0 for r in rewards)
    # a force-tracking wiper earns close to the maximum once in contact
    env = make()
    obs, _ = env.reset(seed=0)
    from gym_adaptive_wiping.demonstrator import Demonstrator

    p = env.unwrapped.params
    demo = Demonstrator(p.control_hz, p.max_dz)
    demo.reset(env.unwrapped.reference)
    rewards = []
    while True:
        obs, r, term, trunc, info = env.step(demo(obs)[1])
        rewards.append(r)
        if term or trunc:
            break
    assert np.mean(rewards[30:]) > 0.85 and max(rewards) <= 1.0


@pytest.mark.parametrize("surface", sorted(NAMED_SURFACES))
def test_force_feedback_wiper_keeps_contact_at_the_reference_on_every_surface(surface):
    info = run_episode(make(surface=surface), seed=0)
    assert info["contact_ratio"] >= 0.9, info
    assert 0.85 <= info["force_ratio"] <= 1.15, info
    assert info["is_success"] and info["bottom_out_ratio"] == 0.0


def test_wall_and_table_give_the_same_force_in_the_task_frame():
    table = run_episode(make(surface="inclined", sponge="s2f2"), seed=0)
    wall = run_episode(make(surface="wall", sponge="s2f2"), seed=0)
    assert wall["normal_force_mean"] == pytest.approx(table["normal_force_mean"], rel=0.05)


def test_pressing_reads_negative_fz_on_the_wall_in_task_frame_and_base_frame_is_available():
    env = make("WipeWall-v0")
    env.reset(seed=0)
    for i in range(22):  # press 1.5 cm past the nominal wall, then hold while tangential transients decay
        obs, r, term, trunc, info = env.step(np.array([0, 0, -0.005 if i < 11 else 0.0], np.float32))
    assert info["normal_force"] > 3.0
    assert obs["force_torque"][2] < -3.0  # task frame: into the wall is -z
    # base frame: the wall faces -y, so pressing into it pushes the flange force towards +y
    assert info["force_torque_base"][1] > 3.0 and abs(info["force_torque_base"][2]) < 1.5


def test_episode_metrics_and_jsonl(tmp_path):
    path = tmp_path / "metrics.jsonl"
    env = make(metrics_path=str(path), episode_length_s=1.0)
    for seed in (0, 1):
        env.reset(seed=seed)
        for _ in range(10):
            obs, r, term, trunc, info = env.step(np.array([0, 0, -0.005], np.float32))
    env.reset()  # a bare reset is an autoreset: not counted
    for _ in range(10):
        env.step(np.array([0, 0, 0], np.float32))
    env.reset(options={"lerobot_new_rollout": True})
    for _ in range(10):
        env.step(np.array([0, 0, 0], np.float32))
    lines = [json.loads(line) for line in path.read_text().splitlines()]
    assert len(lines) == 3
    for key in (
        "contact_ratio",
        "normal_force_mean",
        "normal_force_std",
        "force_ratio",
        "is_success",
        "sponge",
        "surface",
    ):
        assert key in lines[0]
    assert lines[0]["sponge"]["name"] == "normal" and lines[0]["surface"]["name"] == "inclined"
    assert {"is_success", "contact_ratio", "normal_force_mean", "normal_force_std"} <= set(info)


@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"sponge": "sponge42"}, "unknown sponge 'sponge42'"),
        ({"surface": "ceiling"}, "unknown surface 'ceiling'"),
        ({"sponge": {"stiffness": -3.0, "friction": 1.0}}, "sponge.stiffness must be > 0"),
        ({"sponge": {"stiffness": 100.0, "friction": 1.0, "colour": "red"}}, "unknown sponge parameter"),
        ({"surface": {"family": "table", "height_offset": 0.5}}, "surface.height_offset"),
        ({"control_hz": 7.0}, "control_hz=7.0"),
        ({"sponge_ranges": "everything"}, "unknown sponge_ranges"),
        ({"warp_speed": 9}, "unknown env parameter"),
    ],
)
def test_bad_configuration_is_rejected_clearly(kwargs, message):
    with pytest.raises((ValueError, TypeError), match=message):
        WipingEnv(**kwargs)


@pytest.mark.parametrize(
    ("action", "message"),
    [
        ([0.0, 0.0], r"shape \(3,\)"),
        ([0.0, np.nan, 0.0], "finite"),
        ([0.0, 0.0, -0.5], r"action.dz=-0.5 is outside"),
        ([0.9, 0.0, 0.0], r"action.x=0.9 is outside"),
    ],
)
def test_bad_actions_are_rejected_clearly(action, message):
    env = make()
    env.reset(seed=0)
    with pytest.raises(ValueError, match=message):
        env.step(np.array(action, np.float32))


def test_step_before_reset_is_an_error():
    with pytest.raises(RuntimeError, match="reset"):
        WipingEnv().step(np.zeros(3, np.float32))


def test_physics_blow_up_ends_the_episode_with_a_flag():
    env = make()
    env.reset(seed=0)
    env.unwrapped.sim.data.qvel[:] = 1e12  # a diverged state
    obs, r, term, trunc, info = env.step(np.zeros(3, np.float32))
    assert term and not trunc
    assert "physics became invalid" in info["physics_error"]
    assert r == 0.0 and not info["is_success"]
    with pytest.raises(RuntimeError):
        env.step(np.zeros(3, np.float32))


def test_pressing_through_triggers_the_safety_stop():
    env = make("WipeHigh-v0", z_limits=(-0.08, 0.08))
    env.reset(seed=0)
    for _ in range(30):
        obs, r, term, trunc, info = env.step(np.array([0, 0, -0.005], np.float32))
        if term:
            break
    assert term and info["safety_stop"] and info["physics_error"] == ""


@pytest.mark.parametrize("task", ["Wipe-v0", "WipeWall-v0"])
def test_render_returns_an_image(task):
    env = make(task, render_mode="rgb_array", render_width=160, render_height=120)
    env.reset(seed=0)
    env.step(np.array([0, 0, -0.004], np.float32))
    frame = env.render()
    assert frame.shape == (120, 160, 3) and frame.dtype == np.uint8
    assert frame.std() > 10  # not a blank image
    env.close()


def _strip_rows(frame, colour):
    """Rows of the frame's right edge that carry exactly ``colour`` (the label text stays at the left)."""
    edge = frame[:, -3]
    return sorted(set(np.flatnonzero((edge == np.array(colour, np.uint8)).all(axis=1)).tolist()))


@pytest.mark.parametrize("level, where", [(1.0, "reference"), (0.0, "bottom"), (5.0, "top")])
def test_force_strip_draws_the_force_at_its_height(level, where):
    from gym_adaptive_wiping.overlay import CONTACT_COLOUR, STRIP_FRACTION, draw_force_strip, force_row

    h, w, ref = 120, 200, 20.0
    t = np.linspace(0.0, 10.0, 1001)
    out = draw_force_strip(
        np.zeros((h, w, 3), np.uint8), contact_t=t, contact_force=np.full_like(t, level * ref),
        sensor_t=np.zeros(0), sensor_force=np.zeros(0), reference=ref, duration=10.0, band=0.2,
    )  # fmt: skip
    top = h - int(round(STRIP_FRACTION * h))
    expected = {"reference": force_row(ref, ref, top, h - top), "bottom": h - 1, "top": top}[where]
    assert _strip_rows(out, CONTACT_COLOUR) == [int(expected)]
    assert (out[:top] == 0).all()  # the scene above the strip is untouched


def test_rendered_frames_carry_the_force_strip_only_at_the_bottom():
    from gym_adaptive_wiping.overlay import CONTACT_COLOUR, STRIP_FRACTION, force_row

    frames = {}
    for overlay in (True, False):
        env = make("WipeHigh-v0", render_mode="rgb_array", render_width=160, render_height=120,
                   render_force_overlay=overlay)  # fmt: skip
        env.reset(seed=0)
        for _ in range(100):  # press to ~the reference, hold to the end: the trace reaches the right edge
            f = env.unwrapped._log["normal"][-1][-1] if env.unwrapped._log["normal"] else 0.0
            dz = -0.002 if f < env.unwrapped.reference else 0.0
            *_, info = env.step(np.array([0, 0, dz], np.float32))
        frames[overlay] = env.render()
        ref, force = env.unwrapped.reference, info["normal_force"]
        env.close()
    top = 120 - int(round(STRIP_FRACTION * 120))
    assert (frames[True][:top] == frames[False][:top]).all()
    assert (frames[True][top:] != frames[False][top:]).any(axis=2).mean() > 0.3
    assert abs(_strip_rows(frames[True], CONTACT_COLOUR)[-1] - force_row(force, ref, top, 120 - top)) <= 1


def test_control_rate_is_a_parameter():
    for hz, steps in ((2.5, 25), (10, 100), (50, 500)):
        env = make(control_hz=hz)
        assert env.unwrapped._max_episode_steps == steps
        assert math.isclose(env.action_space.high[2], 0.05 / hz, rel_tol=1e-6)
