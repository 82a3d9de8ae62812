"""The simulated demonstrator: a stand-in for the paper's human teacher, and a reference controller.

The paper's teacher was told to wipe "with as much force as possible". We model that as a sponge-dependent
target force that the demonstrator knows: the force at a fixed 20 mm compression of that sponge (the true
contact force at the end of the exploratory press), so references grow with stiffness as in the paper's
Table I. Following FEASIBILITY.md, the demonstrator must teach force regulation, not shortcuts:

* In free space it approaches along the surface normal at a constant speed until it feels contact.
* In contact, its normal correction comes only from the measured force error (restoring: more force than
  the target -> retract), never from the surface height, which it does not know.
* Its execution is noisy (seeded Gaussian noise on the executed dz); the recorded label is the intended dz.
* Each demonstration has its own style, like a person's: stroke direction (uniform, so it cannot predict the
  slope), stroke length and speed, gain, approach speed and a target within a few percent.

``python -m gym_adaptive_wiping.demonstrator`` runs it (noise-free, default style) on the named surfaces and
prints the episode metrics.
"""

from __future__ import annotations

import argparse
import math
import time
from dataclasses import asdict, dataclass

import gymnasium as gym
import numpy as np


@dataclass(frozen=True)
class DemoStyle:
    """How one demonstration is performed.

    Attributes:
        stroke_angle: direction of the back-and-forth stroke in the task plane, radians.
        stroke_amplitude: half stroke length, metres.
        stroke_period_s: duration of one back-and-forth stroke, s.
        gain: normal correction per control step per newton of force error, m/N (restoring).
        approach_speed: free-space approach speed along the normal, m/s.
        target_scale: the target force is this multiple of the sponge's 20 mm force.
        exec_noise: std of the execution noise on dz, metres per step at 2.5 Hz (scaled by sqrt(2.5/hz)).
        contact_force: measured pressing force above which the demonstrator considers itself in contact, N.
    """

    stroke_angle: float = 0.0
    stroke_amplitude: float = 0.06
    stroke_period_s: float = 4.0
    gain: float = 0.0003
    approach_speed: float = 0.03
    target_scale: float = 1.0
    exec_noise: float = 0.0
    contact_force: float = 1.0

    @classmethod
    def sample(cls, rng: np.random.Generator) -> DemoStyle:
        """A person-like random style (seeded)."""
        return cls(
            stroke_angle=float(rng.uniform(0.0, math.pi)),
            stroke_amplitude=float(rng.uniform(0.04, 0.07)),
            stroke_period_s=float(rng.uniform(3.0, 5.0)),
            gain=float(rng.uniform(0.00025, 0.00035)),
            approach_speed=float(rng.uniform(0.025, 0.035)),
            target_scale=float(rng.uniform(0.97, 1.03)),
            exec_noise=0.0015,
        )

    def to_dict(self) -> dict:
        return asdict(self)


class Demonstrator:
    """Force-error feedback on dz along a planar stroke; ``__call__`` returns (intended, executed) actions."""

    def __init__(self, control_hz: float, max_dz: float, style: DemoStyle | None = None, rng=None):
        self.control_hz = float(control_hz)
        self.max_dz = float(max_dz)
        self.style = style or DemoStyle()
        self.rng = rng if rng is not None else np.random.default_rng(0)
        self.approach_dz = min(self.max_dz, self.style.approach_speed / self.control_hz)
        self.noise = self.style.exec_noise * math.sqrt(2.5 / self.control_hz)
        self.target = float("nan")
        self.step_index = 0

    def reset(self, target_force: float) -> None:
        """Start a demonstration with the sponge's known 20 mm force."""
        self.target = float(target_force) * self.style.target_scale
        self.step_index = 0

    def __call__(self, observation: dict) -> tuple[np.ndarray, np.ndarray]:
        s = self.style
        t = (self.step_index + 1) / self.control_hz  # where the stroke should be at the end of this step
        self.step_index += 1
        pressing = -float(observation["force_torque"][2])
        if not math.isfinite(pressing) or pressing < s.contact_force:
            dz = -self.approach_dz
        else:
            dz = float(np.clip(-s.gain * (self.target - pressing), -self.max_dz, self.max_dz))
        along = s.stroke_amplitude * math.sin(2 * math.pi * t / s.stroke_period_s)
        intended = np.array([along * math.cos(s.stroke_angle), along * math.sin(s.stroke_angle), dz], np.float32)
        executed = intended.copy()
        if self.noise > 0:
            executed[2] = np.clip(dz + self.noise * self.rng.standard_normal(), -self.max_dz, self.max_dz)
        return intended, executed


def run_episode(env: gym.Env, seed: int, style: DemoStyle | None = None, rng=None, record: bool = False, options=None):
    """One demonstration. Returns the final info; with ``record`` also the frames and the reset info."""
    obs, reset_info = env.reset(seed=seed, options=options)
    params = env.unwrapped.params
    demo = Demonstrator(params.control_hz, params.max_dz, style, rng)
    demo.reset(reset_info["reference_force"])
    frames = []
    while True:
        intended, executed = demo(obs)
        next_obs, _, terminated, truncated, info = env.step(executed)
        if record:
            frames.append({"obs": obs, "action": intended, "contact_force": info["normal_force"]})
        obs = next_obs
        if terminated or truncated:
            return (info, frames, reset_info) if record else info


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description="Run the simulated demonstrator and print episode metrics.")
    parser.add_argument("--surface", default="inclined")
    parser.add_argument("--sponge", default="normal")
    parser.add_argument("--sensor", default="ideal", help="ideal | deployment")
    parser.add_argument("--all-surfaces", action="store_true", help="run every named surface")
    parser.add_argument("--control-hz", type=float, default=10.0)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args(argv)
    from . import NAMED_SURFACES

    surfaces = list(NAMED_SURFACES) if args.all_surfaces else [args.surface]
    header = ("surface", "sponge", "contact", "F mean", "F std", "F ref", "ratio", "s")
    print("{:10s} {:8s} {:>8s} {:>8s} {:>7s} {:>7s} {:>6s} {:>5s}".format(*header))
    for surface in surfaces:
        env = gym.make(
            "gym_adaptive_wiping/Wipe-v0",
            surface=surface,
            sponge=args.sponge,
            sensor=args.sensor,
            control_hz=args.control_hz,
        )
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
