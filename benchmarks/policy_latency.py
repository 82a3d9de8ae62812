"""select_action latency at batch 1 on CPU: adaptive_wiping vs LeRobot's ACT on a comparable input.

Prints p50/p99 over N calls (default 10,000; target p99 < 1 ms for a 500 Hz loop) and the ratio to ACT,
measured in the same process. ACT gets the same observation (a 6-d state, the FT reading, no images is not
allowed by ACT, so it sees the exploration as its environment state) with a chunk of 1 so every call runs its
network. Usage: python benchmarks/policy_latency.py [--checkpoint <pretrained_model>] [--calls 10000]
"""

import argparse
import platform
import time

import numpy as np
import torch
from lerobot.configs import FeatureType, PolicyFeature

from lerobot_adaptive_wiping import AdaptiveWipingConfig
from lerobot_adaptive_wiping.modeling_adaptive_wiping import AdaptiveWipingPolicy


def percentiles(fn, calls: int, warmup: int = 200) -> tuple[float, float]:
    for _ in range(warmup):
        fn()
    times = np.empty(calls)
    for i in range(calls):
        t0 = time.perf_counter()
        fn()
        times[i] = time.perf_counter() - t0
    return float(np.percentile(times, 50) * 1e3), float(np.percentile(times, 99) * 1e3)


def ours(checkpoint: str | None):
    if checkpoint:
        policy = AdaptiveWipingPolicy.from_pretrained(checkpoint)
    else:  # untrained weights time the same
        cfg = AdaptiveWipingConfig(
            mode="pretrain",
            device="cpu",
            input_features={
                "observation.force_torque": PolicyFeature(FeatureType.STATE, (6,)),
                "observation.exploration": PolicyFeature(FeatureType.STATE, (400, 6)),
            },
            output_features={"action": PolicyFeature(FeatureType.ACTION, (3,))},
        )
        policy = AdaptiveWipingPolicy(cfg)
        policy.config.mode = "policy"
    policy.eval()
    return policy


def act():
    from lerobot.policies.act.configuration_act import ACTConfig
    from lerobot.policies.act.modeling_act import ACTPolicy

    cfg = ACTConfig(
        device="cpu",
        chunk_size=1,
        n_action_steps=1,
        input_features={
            "observation.state": PolicyFeature(FeatureType.STATE, (9,)),
            "observation.environment_state": PolicyFeature(FeatureType.ENV, (2400,)),
        },
        output_features={"action": PolicyFeature(FeatureType.ACTION, (3,))},
    )
    policy = ACTPolicy(cfg)
    policy.eval()
    return policy


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", default=None)
    parser.add_argument("--calls", type=int, default=10_000)
    args = parser.parse_args()
    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    exploration = torch.as_tensor(rng.normal(0, 5, (1, 400, 6)), dtype=torch.float32)
    ft = torch.as_tensor(rng.normal(0, 5, (1, 6)), dtype=torch.float32)
    policy = ours(args.checkpoint)
    policy.reset()
    batch = {"observation.force_torque": ft, "observation.exploration": exploration}
    with torch.inference_mode():
        p50, p99 = percentiles(lambda: policy.select_action(batch), args.calls)
        act_policy = act()
        act_batch = {
            "observation.state": torch.zeros(1, 9),
            "observation.environment_state": exploration.reshape(1, -1),
        }
        a50, a99 = percentiles(lambda: act_policy.select_action(act_batch), max(1000, args.calls // 10))
    print(f"torch {torch.__version__}, python {platform.python_version()}, 1 thread, batch 1, CPU")
    print(
        f"adaptive_wiping select_action: p50 {p50:.3f} ms, p99 {p99:.3f} ms over {args.calls} calls (target p99 < 1 ms)"
    )
    print(f"ACT select_action (chunk 1):    p50 {a50:.3f} ms, p99 {a99:.3f} ms")
    print(f"ratio ACT / adaptive_wiping: p50 {a50 / p50:.1f}x, p99 {a99 / p99:.1f}x")


if __name__ == "__main__":
    main()
