"""A first look at a trained adaptive_wiping policy in the deployment env: force ratio and beta.

For each of the 10 named sponges on one surface it runs episodes in the deployment variant, and prints the
mean contact normal force after 2 s, its ratio to the sponge's reference force (the shipped reference table
of the same control rate), and beta: the slope of log(applied force) against log(F at 10 mm of the sponge's
exploration), next to the same slope of the references (what beta should be). Usage:
  python benchmarks/policy_first_look.py --checkpoint <pretrained_model> [--surface inclined] [--episodes 1]
"""

import argparse
import json
import time
from pathlib import Path

import gym_adaptive_wiping  # noqa: F401
import gymnasium as gym
import numpy as np
import torch
from gym_adaptive_wiping import NAMED_SPONGES
from gym_adaptive_wiping.simulation import force_at_depth
from tqdm import tqdm

from lerobot_adaptive_wiping.modeling_adaptive_wiping import AdaptiveWipingPolicy

REPO = Path(__file__).resolve().parents[1]


def run(policy, env, seed):
    obs, _ = env.reset(seed=seed)
    policy.reset()
    while True:
        batch = {
            f"observation.{k}" if k != "agent_pos" else "observation.state": torch.as_tensor(v)[None]
            for k, v in obs.items()
        }
        action = policy.select_action(batch)[0].numpy()
        obs, _, term, trunc, info = env.step(action.astype(np.float32))
        if term or trunc:
            return info, obs["exploration"]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", required=True)
    parser.add_argument("--surface", default="inclined")
    parser.add_argument("--episodes", type=int, default=1)
    args = parser.parse_args()
    policy = AdaptiveWipingPolicy.from_pretrained(args.checkpoint)
    policy.eval()
    hz = policy.config.control_hz
    refs_dir = REPO / "datasets" / ("references_2.5hz" if hz == 2.5 else f"references_{int(hz)}hz")
    refs = json.loads((refs_dir / "references.json").read_text())
    rows, t0 = [], time.perf_counter()
    for name in tqdm(NAMED_SPONGES, desc="sponges", leave=False):
        env = gym.make(
            "gym_adaptive_wiping/Wipe-v0", sponge=name, surface=args.surface, sensor="deployment", control_hz=hz
        )
        forces, contact, proxy = [], [], []
        for ep in range(args.episodes):
            info, exploration = run(policy, env, seed=1000 + ep)
            forces.append(info["normal_force_mean"])
            contact.append(info["contact_ratio"])
            proxy.append(force_at_depth(exploration, 0.01))
        ref = refs[name]["reference_force"]
        rows.append((name, np.mean(contact), np.mean(forces), ref, np.mean(forces) / ref, np.mean(proxy)))
    print(
        f"checkpoint {args.checkpoint}, surface {args.surface}, {hz} Hz, deployment sensor, "
        f"{args.episodes} episode(s) per sponge, {time.perf_counter() - t0:.0f} s"
    )
    print("| sponge | contact | force [N] | reference [N] | ratio |\n|---|---|---|---|---|")
    for name, c, f, ref, ratio, _ in rows:
        print(f"| {name} | {c:.0%} | {f:.2f} | {ref:.2f} | {ratio:.2f} |")
    proxy = np.log([r[5] for r in rows])
    applied = np.log([max(r[2], 1e-3) for r in rows])
    reference = np.log([r[3] for r in rows])
    ratios = np.array([r[4] for r in rows])
    print(
        f"mean ratio {ratios.mean():.2f}, median {np.median(ratios):.2f}, "
        f"within +-20 %: {np.mean(np.abs(ratios - 1) <= 0.2):.0%}"
    )
    print(
        f"beta (log force vs log F(10 mm)): policy {np.polyfit(proxy, applied, 1)[0]:.2f}, "
        f"references {np.polyfit(proxy, reference, 1)[0]:.2f}"
    )


if __name__ == "__main__":
    main()
