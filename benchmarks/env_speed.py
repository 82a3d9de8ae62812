"""Physics speed of the wiping env on one core: steps/s, real-time factor, exploratory-action cost.

Prints figures; no pass/fail (targets: RTF >= 40 with IK at the physics rate; SIM.md: bare MuJoCo ~120k
steps/s in this scene, robosuite's Wipe 6-8x real time).  Usage: python benchmarks/env_speed.py [--episodes N]
"""

import argparse
import os
import platform
import time

import gym_adaptive_wiping  # noqa: F401
import gymnasium as gym
import mujoco
import numpy as np
from gym_adaptive_wiping import NAMED_SPONGES
from gym_adaptive_wiping.demonstrator import Demonstrator
from gym_adaptive_wiping.simulation import WipingSimulation
from tqdm import trange


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--episodes", type=int, default=5)
    parser.add_argument("--explorations", type=int, default=100)
    args = parser.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {sorted(os.sched_getaffinity(0))[0]})  # one core, as the target says
    print(f"mujoco {mujoco.__version__}, python {platform.python_version()}, one core")

    env = gym.make("gym_adaptive_wiping/Wipe-v0", control_hz=10.0)
    params = env.unwrapped.params
    wall, physics_steps, contact = 0.0, 0, []
    for ep in trange(args.episodes, desc="wiping episodes"):
        obs, reset_info = env.reset(seed=ep)
        demo = Demonstrator(params.control_hz, params.max_dz)
        demo.reset(reset_info["reference_force"])
        t0 = time.perf_counter()
        while True:
            obs, _, term, trunc, info = env.step(demo(obs)[1])
            if term or trunc:
                break
        wall += time.perf_counter() - t0
        physics_steps += params.max_episode_steps * params.physics_steps_per_control
        contact.append(info["contact_ratio"])
    sim_time = physics_steps * 0.002
    print(f"wiping episode in contact (IK + servo every 2 ms step, contact {np.mean(contact):.0%} after 2 s):")
    print(f"  {physics_steps / wall:,.0f} physics steps/s, real-time factor {sim_time / wall:.1f}")

    sim = env.unwrapped.sim  # the last episode left the sponge pressed and sliding: time bare mj_step there
    data = mujoco.MjData(sim.model)
    mujoco.mj_copyData(data, sim.model, sim.data)
    n = 20000
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(sim.model, data)
    bare = n / (time.perf_counter() - t0)
    print(f"  bare mj_step in contact (controls frozen): {bare:,.0f} steps/s (ncon={data.ncon})")

    explorer = WipingSimulation()
    sponge = NAMED_SPONGES["normal"]
    t0 = time.perf_counter()
    for _ in trange(args.explorations, desc="exploratory actions"):
        explorer.explore(sponge)
    dt = time.perf_counter() - t0
    print(
        f"{args.explorations} exploratory actions: {dt:.2f} s ({dt / args.explorations * 1000:.0f} ms each, "
        f"placement + 0.2 s settle/tare + 0.2 s approach + 4 s recorded)"
    )


if __name__ == "__main__":
    main()
