"""A scripted force-feedback wiper: a reference controller for the env (and the seed of the demonstrator).

It knows the sponge's target force from the exploration (the force at the end of the 20 mm exploratory
press), follows a planar stroke pattern, and corrects the normal position from the measured force error
only (no knowledge of the surface height). ``python -m gym_adaptive_wiping.scripted`` runs it on the
named surfaces and prints the episode metrics.
"""

from __future__ import annotations

import argparse
import math
import time

import gymnasium as gym
import numpy as np

from .simulation import press_force


class ScriptedWiper:
    """Force-error feedback on dz plus a sinusoidal back-and-forth stroke along task x."""

    def __init__(
        self,
        control_hz: float,
        max_dz: float,
        gain_m_per_n: float = 0.0003,
        approach_speed: float = 0.03,
        contact_force: float = 1.0,
        stroke_amplitude: float = 0.06,
        stroke_period_s: float = 4.0,
        stroke_y: float = 0.0,
    ):
        self.control_hz = control_hz
        self.max_dz = max_dz
        self.gain = gain_m_per_n  # per control step: loop gain x contact stiffness stays < 1 at any rate
        self.approach_dz = min(max_dz, approach_speed / control_hz)
        self.contact_force = contact_force
        self.amplitude = stroke_amplitude
        self.period = stroke_period_s
        self.stroke_y = stroke_y
        self.target = None
        self.step_index = 0

    def reset(self, observation: dict) -> None:
        self.target = press_force(observation["exploration"])
        self.step_index = 0

    def __call__(self, observation: dict) -> np.ndarray:
        t = self.step_index / self.control_hz
        self.step_index += 1
        pressing = -float(observation["force_torque"][2])
        if pressing < self.contact_force:  # free space: approach at constant speed until touch
            dz = -self.approach_dz
        else:
            dz = float(np.clip(-self.gain * (self.target - pressing), -self.max_dz, self.max_dz))
        x = self.amplitude * math.sin(2 * math.pi * t / self.period)
        return np.array([x, self.stroke_y, dz], dtype=np.float32)


def run_episode(env: gym.Env, seed: int, **wiper_kwargs) -> dict:
    """One episode of the scripted wiper; returns the final info (episode metrics)."""
    obs, _ = env.reset(seed=seed)
    params = env.unwrapped.params
    wiper = ScriptedWiper(params.control_hz, params.max_dz, **wiper_kwargs)
    wiper.reset(obs)
    while True:
        obs, _, terminated, truncated, info = env.step(wiper(obs))
        if terminated or truncated:
            return info


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--surface", default="inclined")
    parser.add_argument("--sponge", default="normal")
    parser.add_argument("--all-surfaces", action="store_true", help="run every named surface")
    parser.add_argument("--control-hz", type=float, default=10.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    from . import NAMED_SURFACES

    surfaces = list(NAMED_SURFACES) if args.all_surfaces else [args.surface]
    print(
        f"{'surface':10s} {'sponge':8s} {'contact':>8s} {'F mean':>8s} {'F std':>7s} {'F ref':>7s} {'ratio':>6s} {'s':>5s}"
    )
    for surface in surfaces:
        env = gym.make("gym_adaptive_wiping/Wipe-v0", surface=surface, sponge=args.sponge, control_hz=args.control_hz)
        t0 = time.perf_counter()
        info = run_episode(env, args.seed)
        print(
            f"{surface:10s} {args.sponge:8s} {info['contact_ratio']:8.0%} {info['normal_force_mean']:8.2f} "
            f"{info['normal_force_std']:7.2f} {info['reference_force']:7.2f} {info['force_ratio']:6.2f} "
            f"{time.perf_counter() - t0:5.2f}"
        )
        env.close()


if __name__ == "__main__":
    main()
