"""The named-sponge calibration table: parameters and measured forces (prints markdown).

F(10 mm) is the admittance-control target of the paper (force at a 1 cm press), F(20 mm) the force at
the end of the exploratory press, which the simulated demonstrator regulates to (its target). The last
column is the mean normal force the (noise-free, default-style) demonstrator applies on the demo table.
"""

import gym_adaptive_wiping  # noqa: F401
import gymnasium as gym
import numpy as np
from gym_adaptive_wiping import NAMED_SPONGES
from gym_adaptive_wiping.demonstrator import run_episode
from gym_adaptive_wiping.simulation import WipingSimulation, force_at_depth, press_force


def main() -> None:
    sim = WipingSimulation()
    print(
        "| sponge | stiffness k [1/s^2] | friction mu | width w [m] | F(10 mm) [N] | F(20 mm) [N] | |Fx|/|Fz| slide "
        "| demonstrator on demo table [N] |"
    )
    print("|---|---|---|---|---|---|---|---|")
    for name, sponge in NAMED_SPONGES.items():
        e = sim.explore(sponge)
        slide = np.abs(e[230:290, 0]).mean() / np.abs(e[230:290, 2]).mean()
        info = run_episode(gym.make("gym_adaptive_wiping/Wipe-v0", sponge=name), seed=0)
        print(
            f"| {name} | {sponge.stiffness:.0f} | {sponge.friction:.1f} | {sponge.width:.2f} | "
            f"{force_at_depth(e, 0.01):.2f} | {press_force(e):.2f} | {slide:.2f} | {info['normal_force_mean']:.2f} |"
        )


if __name__ == "__main__":
    main()
