"""Generate our datasets in simulation, deterministically by seed, in parallel, written atomically.

Episode ``i`` of a generation with seed ``s`` draws everything (sponge, sensor noise, demonstration
style, execution noise) from ``numpy.random.default_rng([s, i, ...])``: the data depend on (seed, index)
only, not on the number of workers or shards, so a range of episodes can be generated anywhere and the
shards merged with LeRobot's ``aggregate_datasets``.

Datasets are written to a hidden temporary folder beside the target root and moved into place only when
complete: an interrupted generation leaves no half-written dataset at the target.
"""

from __future__ import annotations

import contextlib
import os
import shutil
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from gym_adaptive_wiping import get_sponge, get_surface
from gym_adaptive_wiping.demonstrator import DemoStyle, run_episode
from gym_adaptive_wiping.sensor import get_sensor
from gym_adaptive_wiping.simulation import WipingSimulation
from gym_adaptive_wiping.sponges import sponge_ranges
from tqdm import tqdm

from .features import (
    ACTION,
    DEMONSTRATION_FEATURES,
    EXPLORATION_FEATURES,
    EXPLORATION_FPS,
    FT_HISTORY,
    OBS_EXPLORATION,
    OBS_FT,
    OBS_FT_HISTORY,
    OBS_STATE,
)

EXPLORATION_TASK = "exploratory action: press 1 cm/s for 2 s, slide 5 cm/s left and right for 1 s each"

# Per-process simulation caches (a worker compiles its scene once).
_SIMS: dict = {}
_ENVS: dict = {}


@dataclass(frozen=True)
class ExplorationJob:
    """Exploration episodes: one sponge each, domain-randomised (``sponge="random"``) or fixed."""

    seed: int
    sponge: object = "random"
    sponge_ranges: str = "scene"
    sensor: object = "ideal"


@dataclass(frozen=True)
class DemonstrationJob:
    """Demonstration episodes of the simulated demonstrator.

    ``sponges`` is cycled over the episodes (a name, a parameter dict, or "random" for a fresh
    domain-randomised sponge per episode, drawn from ``sponge_ranges``).
    """

    seed: int
    sponges: tuple = ("normal",)
    surface: object = "inclined"
    fps: float = 10
    sensor: object = "deployment"
    sponge_ranges: str = "scene"
    episode_length_s: float = 10.0
    noise_free: bool = False
    env_overrides: dict = field(default_factory=dict)


def _sim(sensor) -> WipingSimulation:
    key = repr(get_sensor(sensor))
    if key not in _SIMS:
        _SIMS[key] = WipingSimulation(sensor=get_sensor(sensor))
    return _SIMS[key]


def exploration_episode(job: ExplorationJob, index: int) -> dict:
    """One exploration episode as arrays (400 frames)."""
    rng = np.random.default_rng([job.seed, index])
    sponge = sponge_ranges(job.sponge_ranges).sample(rng) if job.sponge == "random" else get_sponge(job.sponge)
    sim = _sim(job.sensor)
    sim.sensor.reset(np.random.default_rng([job.seed, index, 1]))
    traj, samples = sim.explore(sponge, record=True)
    n = len(traj)
    return {
        "task": EXPLORATION_TASK,
        OBS_FT: traj,
        OBS_STATE: samples.tcp.astype(np.float32),
        ACTION: samples.reference.astype(np.float32),
        "sponge_params": np.repeat(sponge.as_vector()[None], n, axis=0),
        "_info": {"sponge": sponge.to_dict(), "press_force": sim.true_press_force},
    }


def _demo_env(job: DemonstrationJob):
    from gym_adaptive_wiping import WipingEnv

    key = (job.fps, repr(get_sensor(job.sensor)), job.episode_length_s, repr(sorted(job.env_overrides.items())))
    if key not in _ENVS:
        _ENVS[key] = WipingEnv(
            control_hz=float(job.fps),
            sensor=job.sensor,
            episode_length_s=job.episode_length_s,
            sponge_ranges=job.sponge_ranges,
            **job.env_overrides,
        )
    return _ENVS[key]


def demonstration_episode(job: DemonstrationJob, index: int) -> dict:
    """One demonstration episode as arrays (control-rate frames)."""
    rng = np.random.default_rng([job.seed, index])
    spec = job.sponges[index % len(job.sponges)]
    sponge = sponge_ranges(job.sponge_ranges).sample(rng) if spec == "random" else get_sponge(spec)
    style = DemoStyle() if job.noise_free else DemoStyle.sample(rng)
    env = _demo_env(job)
    options = {"sponge": sponge, "surface": get_surface(job.surface)}
    info, frames, reset_info = run_episode(
        env,
        seed=int(rng.integers(2**31)),
        style=style,
        rng=np.random.default_rng([job.seed, index, 2]),
        record=True,
        options=options,
    )
    if info.get("physics_error") or info.get("safety_stop"):
        raise RuntimeError(f"demonstration {index} failed: {info.get('physics_error') or 'safety stop'}")
    n = len(frames)
    reference = np.float32(reset_info["reference_force"] * style.target_scale)
    ft = np.stack([f["obs"]["force_torque"] for f in frames])
    return {
        "task": env.task_description,
        OBS_STATE: np.stack([f["obs"]["agent_pos"] for f in frames]),
        OBS_FT: ft,
        OBS_FT_HISTORY: ft_history(ft),
        OBS_EXPLORATION: np.repeat(frames[0]["obs"]["exploration"][None], n, axis=0),
        ACTION: np.stack([f["action"] for f in frames]),
        "contact_force": np.array([[f["contact_force"]] for f in frames], np.float32),
        "sponge_params": np.repeat(sponge.as_vector()[None], n, axis=0),
        "reference_force": np.full((n, 1), reference, np.float32),
        "_info": {
            "sponge": sponge.to_dict(),
            "style": style.to_dict(),
            "metrics": {k: info[k] for k in ("contact_ratio", "normal_force_mean", "normal_force_std", "force_ratio")},
            "press_force": reset_info["reference_force"],
        },
    }


def ft_history(ft: np.ndarray, length: int = FT_HISTORY) -> np.ndarray:
    """(n, 6) readings -> (n, length, 6) windows ending at each step, padded with the first reading."""
    padded = np.concatenate([np.repeat(ft[:1], length - 1, axis=0), ft])
    idx = np.arange(len(ft))[:, None] + np.arange(length)[None, :]
    return padded[idx].astype(np.float32)


def _run(args):
    fn, job, index = args
    return fn(job, index)


def iter_episodes(
    fn: Callable[[object, int], dict], job, indices: Iterable[int], num_workers: int = 1, desc: str = ""
) -> Iterator[dict]:
    """Episodes in index order, produced by a process pool of ``num_workers`` (1: in this process)."""
    indices = list(indices)
    bar = tqdm(total=len(indices), desc=desc, unit="ep", leave=False)
    try:
        if num_workers <= 1:
            for i in indices:
                yield fn(job, i)
                bar.update()
        else:
            with ProcessPoolExecutor(max_workers=num_workers) as pool:
                chunk = max(1, min(16, len(indices) // (4 * num_workers)))
                for ep in pool.map(_run, ((fn, job, i) for i in indices), chunksize=chunk):
                    yield ep
                    bar.update()
    finally:
        bar.close()


@contextlib.contextmanager
def _no_image_embedding():
    """LeRobot embeds image bytes per row with ``datasets.map`` on every save, even for datasets without
    images (87 % of the write time here). Our datasets have no images, so that pass is a no-op: skip it."""
    import lerobot.datasets.dataset_writer as writer

    original = writer.embed_images
    writer.embed_images = lambda dataset: dataset
    try:
        yield
    finally:
        writer.embed_images = original


def write_dataset(
    root: Path | str,
    repo_id: str,
    fps: int,
    features: dict,
    episodes: Iterable[dict],
    on_episode: Callable[[dict], None] | None = None,
) -> Path:
    """Write episodes into a new LeRobotDataset at ``root`` (which must not exist), atomically."""
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    root = Path(root)
    if root.exists():
        raise FileExistsError(f"dataset root {root} already exists; choose a new root or remove it first")
    root.parent.mkdir(parents=True, exist_ok=True)
    tmp = root.parent / f".{root.name}.partial-{os.getpid()}"
    if tmp.exists():
        shutil.rmtree(tmp)
    if any(spec["dtype"] in ("image", "video") for spec in features.values()):
        raise ValueError("write_dataset writes numeric datasets only (no image/video features)")
    ds = None
    try:
        ds = LeRobotDataset.create(repo_id, fps, features=features, root=tmp, robot_type="ur5e", use_videos=False)
        with _no_image_embedding():
            for ep in episodes:
                n = len(ep[ACTION])
                buffer = {
                    "size": n,
                    "task": [ep["task"]] * n,
                    "episode_index": ds.meta.total_episodes,
                    "frame_index": np.arange(n),
                    "timestamp": (np.arange(n) / fps).astype(np.float32),
                    "index": None,
                    "task_index": None,
                }
                for key in features:
                    buffer[key] = ep[key]
                ds.save_episode(episode_data=buffer)
                if on_episode is not None:
                    on_episode(ep)
        ds.finalize()
        os.replace(tmp, root)
    except BaseException:
        if ds is not None:  # close the writer first: its finaliser would otherwise write into tmp again later
            with contextlib.suppress(Exception):
                ds.finalize()
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return root


def _generate(episode_fn, job, root, repo_id, fps, features, num_episodes, first_episode, num_workers, desc):
    infos: list[dict] = []
    indices = range(first_episode, first_episode + num_episodes)
    episodes = iter_episodes(episode_fn, job, indices, num_workers, desc=desc)
    write_dataset(root, repo_id, fps, features, episodes, on_episode=lambda ep: infos.append(ep["_info"]))
    return infos


def generate_exploration(
    root, repo_id: str, job: ExplorationJob, num_episodes: int, first_episode: int = 0, num_workers: int = 1
) -> list[dict]:
    """Write an exploration dataset; returns per-episode info (sponge, true press force)."""
    return _generate(
        exploration_episode,
        job,
        root,
        repo_id,
        EXPLORATION_FPS,
        EXPLORATION_FEATURES,
        num_episodes,
        first_episode,
        num_workers,
        "exploration",
    )


def generate_demonstrations(
    root, repo_id: str, job: DemonstrationJob, num_episodes: int, first_episode: int = 0, num_workers: int = 1
) -> list[dict]:
    """Write a demonstration dataset; returns per-episode info (sponge, style, metrics)."""
    return _generate(
        demonstration_episode,
        job,
        root,
        repo_id,
        job.fps,
        DEMONSTRATION_FEATURES,
        num_episodes,
        first_episode,
        num_workers,
        "demonstrations",
    )
