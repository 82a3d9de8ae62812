"""Render one frame of the wiping scene (the README picture): ``python scripts/render_scene.py [out.png]``.

Runs the demonstrator for 3 s with the s2f1 sponge on the demonstration table, then renders with MuJoCo's
offscreen renderer (``MUJOCO_GL=egl`` headless).
"""

import os
import sys

os.environ.setdefault("MUJOCO_GL", "egl")

import gym_adaptive_wiping  # noqa: E402, F401
import gymnasium as gym  # noqa: E402
import numpy as np  # noqa: E402
from gym_adaptive_wiping.demonstrator import Demonstrator  # noqa: E402


def main(out: str = "results/figures/scene.png") -> None:
    import matplotlib.pyplot as plt

    env = gym.make(
        "gym_adaptive_wiping/Wipe-v0",
        sponge="s2f1",
        render_mode="rgb_array",
        render_width=640,
        render_height=480,
        render_force_overlay=False,  # the bare scene; lerobot-eval videos carry the force strip
    )
    obs, info = env.reset(seed=0)
    demo = Demonstrator(control_hz=10, max_dz=env.unwrapped.params.max_dz)
    demo.reset(info["reference_force"])
    for _ in range(30):
        _, executed = demo(obs)
        obs, *_ = env.step(executed)
    frame = env.render()
    env.close()
    assert frame is not None and frame.std() > 1.0, "the rendered frame is blank"
    plt.imsave(out, np.ascontiguousarray(frame))
    print(out)


if __name__ == "__main__":
    main(*sys.argv[1:])
