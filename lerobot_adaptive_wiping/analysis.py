"""Is the sponge latent informative? Active units and separability of the 10 named sponges.

``python -m lerobot_adaptive_wiping.analysis --checkpoint <pretrained_model>`` prints the report.
"""

from __future__ import annotations

import argparse
import json

import numpy as np
import torch
from gym_adaptive_wiping import NAMED_SPONGES
from gym_adaptive_wiping.sensor import get_sensor
from gym_adaptive_wiping.simulation import WipingSimulation, press_force


def named_explorations(repeats: int = 6, sensor: str = "deployment", seed: int = 0) -> dict[str, np.ndarray]:
    """(repeats, 400, 6) explorations of each named sponge; repeats differ by their sensor noise draw."""
    sim = WipingSimulation(sensor=get_sensor(sensor))
    out = {}
    for i, (name, sponge) in enumerate(NAMED_SPONGES.items()):
        trajs = []
        for r in range(repeats):
            sim.sensor.reset(np.random.default_rng([seed, i, r]))
            trajs.append(sim.explore(sponge))
        out[name] = np.stack(trajs)
    return out


def random_explorations(count: int = 200, seed: int = 123) -> np.ndarray:
    """(count, 400, 6) explorations of domain-randomised sponges (the pre-training distribution)."""
    from gym_adaptive_wiping.sponges import SpongeRanges

    sim, rng = WipingSimulation(), np.random.default_rng(seed)
    return np.stack([sim.explore(SpongeRanges.scene().sample(rng)) for _ in range(count)])


def active_units(latent_means: np.ndarray, threshold: float = 0.01) -> int:
    """Burda et al.'s active units: latent dimensions whose mean varies across inputs (Cov > threshold)."""
    return int((latent_means.var(axis=0) > threshold).sum())


def latent_report(policy, explorations: dict[str, np.ndarray], randomised: np.ndarray | None = None) -> dict:
    """Nearest-centroid accuracy (centroids from the first half of the repeats, tested on the rest),
    the ratio of the smallest between-centroid distance to the largest within-sponge spread, active units,
    and the correlation of each latent dimension with log stiffness and friction."""
    names = list(explorations)
    with torch.no_grad():
        z = {n: policy.sponge_latent(explorations[n]).cpu().numpy() for n in names}
    half = next(iter(z.values())).shape[0] // 2
    centroids = np.stack([z[n][:half].mean(axis=0) for n in names])
    correct = total = 0
    for i, n in enumerate(names):
        d = np.linalg.norm(z[n][half:, None, :] - centroids[None], axis=-1)
        correct += int((d.argmin(axis=1) == i).sum())
        total += d.shape[0]
    spread = max(float(np.linalg.norm(z[n] - z[n].mean(axis=0), axis=1).max()) for n in names)
    between = min(
        float(np.linalg.norm(centroids[i] - centroids[j])) for i in range(len(names)) for j in range(i + 1, len(names))
    )
    all_z = np.concatenate([z[n] for n in names])
    stiff = np.repeat([np.log(NAMED_SPONGES[n].stiffness) for n in names], len(z[names[0]]))
    fric = np.repeat([NAMED_SPONGES[n].friction for n in names], len(z[names[0]]))
    corr = lambda a, b: float(np.corrcoef(a, b)[0, 1]) if a.std() > 1e-9 else 0.0  # noqa: E731
    report_random = {}
    if randomised is not None:
        with torch.no_grad():
            x = torch.as_tensor(randomised, dtype=torch.float32)
            mean, logvar = policy.sponge_vae.encode(policy.sponge_vae.preprocess(x))
        zr, posterior_var = mean.numpy(), logvar.exp().mean(dim=0).numpy()
        report_random = {
            "active_units_randomised": active_units(zr),
            "latent_std_randomised": np.round(zr.std(axis=0), 4).tolist(),
            # variance of the posterior means across sponges over the mean posterior variance: > 1 means the
            # dimension carries information about the sponge beyond the encoder's own noise
            "signal_to_noise_per_dim": np.round(zr.var(axis=0) / posterior_var, 2).tolist(),
        }
    return {
        **report_random,
        "nearest_centroid_accuracy": correct / total,
        "separation_ratio": between / max(spread, 1e-12),
        "active_units": active_units(all_z),
        "latent_dim": int(all_z.shape[1]),
        "latent_std_per_dim": np.round(all_z.std(axis=0), 4).tolist(),
        "max_abs_corr_log_stiffness": max(abs(corr(all_z[:, d], stiff)) for d in range(all_z.shape[1])),
        "max_abs_corr_friction": max(abs(corr(all_z[:, d], fric)) for d in range(all_z.shape[1])),
        "press_force_N": {n: round(float(np.mean([press_force(e) for e in explorations[n]])), 2) for n in names},
    }


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--checkpoint", required=True, help="a pretrained_model folder of adaptive_wiping")
    parser.add_argument("--repeats", type=int, default=6)
    parser.add_argument("--random", type=int, default=200, help="randomised sponges for the active-unit count")
    args = parser.parse_args(argv)
    from .modeling_adaptive_wiping import AdaptiveWipingPolicy

    policy = AdaptiveWipingPolicy.from_pretrained(args.checkpoint)
    policy.eval()
    report = latent_report(policy, named_explorations(args.repeats), random_explorations(args.random))
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
