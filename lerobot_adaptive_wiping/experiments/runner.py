"""The benchmark runner: evaluate checkpoints (one per training seed) of several methods over a scenario file.

Each episode runs in the deployment env exactly as ``lerobot-eval`` runs it (LeRobot's
``preprocess_observation``, the checkpoint's own pre/post-processors, ``select_action``), but many episodes
share one process (no per-run start-up) and a process pool spreads them over the cores. Episode seeds depend
on (scenario, episode) only, so every method meets the same sensor noise in the same scenario.
Records (one JSON line per episode) are written to a partial file and moved into place when complete.
"""

from __future__ import annotations

import glob
import json
import os
import re
import time
import zlib
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from gym_adaptive_wiping import default_config
from tqdm import tqdm

from .metrics import step_contact
from .scenarios import Scenario

REPO = Path(__file__).resolve().parents[2]
REFERENCE_DEMOS = 2  # demonstrations per custom sponge for its reference force (as the shipped references)
# The env's own metric definitions (one source): a step presses above 1 N; the approach before 2 s is not wiping.
CONTACT_THRESHOLD = default_config().contact_threshold
METRICS_START_S = default_config().metrics_start_s


@dataclass(frozen=True)
class Method:
    """A labelled method and its checkpoints (one per training seed)."""

    label: str
    checkpoints: tuple[str, ...]

    @staticmethod
    def parse(text: str) -> Method:
        """``LABEL=PATH[,PATH...]``; each PATH may be a glob (``outputs/ours/seed*/pretrained_model``)."""
        if "=" not in text:
            raise ValueError(f"--method expects LABEL=PATH[,PATH...], got {text!r}")
        label, paths = text.split("=", 1)
        found: list[str] = []
        for part in paths.split(","):
            matches = sorted(glob.glob(part)) if any(c in part for c in "*?[") else [part]
            for m in matches:
                if not (Path(m) / "config.json").is_file():
                    raise ValueError(f"--method {label!r}: {m} is not a checkpoint folder (no config.json)")
            found += matches
        if not label.strip() or not found:
            raise ValueError(f"--method {text!r}: needs a label and at least one checkpoint")
        return Method(label.strip(), tuple(found))


def seed_of(path: str, index: int) -> int:
    """The training seed in a checkpoint path (``.../seed3/...``), else its position in the list."""
    m = re.search(r"seed(\d+)", path)
    return int(m.group(1)) if m else index


# ---- per-process caches ----------------------------------------------------------------------------------
_POLICIES: dict = {}
_ENVS: dict = {}


def _init_worker() -> None:
    import torch

    torch.set_num_threads(1)


def _policy(path: str):
    if path not in _POLICIES:
        from lerobot.policies.factory import make_pre_post_processors

        from ..modeling_adaptive_wiping import AdaptiveWipingPolicy

        policy = AdaptiveWipingPolicy.from_pretrained(path)
        policy.eval()
        pre, post = make_pre_post_processors(policy.config, pretrained_path=path)
        _POLICIES[path] = (policy, pre, post)
    return _POLICIES[path]


def _env(control_hz: float, env: dict):
    key = (control_hz, json.dumps(env, sort_keys=True))
    if key not in _ENVS:
        from gym_adaptive_wiping import WipingEnv

        _ENVS[key] = WipingEnv(control_hz=control_hz, **env)
    return _ENVS[key]


def run_episode(job: dict) -> dict:
    """One episode of one checkpoint in one scenario -> a record (metrics, optionally the step trace)."""
    import torch
    from gym_adaptive_wiping.simulation import force_at_depth
    from lerobot.envs.utils import preprocess_observation

    policy, pre, post = _policy(job["checkpoint"])
    hz = float(policy.config.control_hz)
    scen = job["scenario"]
    env = _env(hz, scen["env"])
    obs, _ = env.reset(seed=job["episode_seed"], options={"sponge": scen["sponge"], "surface": scen["surface"]})
    policy.reset()
    pre.reset()
    post.reset()
    forces, times, readings, heights = [], [], [], []
    while True:
        batch = preprocess_observation({k: np.asarray(v)[None] for k, v in obs.items()})
        batch["task"] = [env.task_description]
        with torch.inference_mode():
            action = post(policy.select_action(pre(batch)))
        obs, _, terminated, truncated, info = env.step(np.asarray(action[0], dtype=np.float32))
        forces.append(info["normal_force"])
        times.append(len(forces) / hz)
        readings.append(-float(obs["force_torque"][2]))
        heights.append(float(obs["agent_pos"][2]))
        if terminated or truncated:
            break
    reference = job["reference"]
    # Steps an early termination (safety stop, physics error) cut off count as not pressing: the robot stopped.
    planned = env.params.max_episode_steps
    all_forces = forces + [0.0] * (planned - len(forces))
    all_times = [(i + 1) / hz for i in range(planned)]
    touching = [t for t, f in zip(times, forces, strict=True) if f > CONTACT_THRESHOLD]
    record = {
        "method": job["method"],
        "seed": job["seed"],
        "checkpoint": job["checkpoint"],
        "scenario": scen["name"],
        "sponge": job["sponge_label"],
        "surface": job["surface_label"],
        "tags": scen["tags"],
        "episode": job["episode"],
        "control_hz": hz,
        "contact": step_contact(all_forces, all_times, CONTACT_THRESHOLD, METRICS_START_S),
        "contact_onset_s": touching[0] if touching else None,
        "force_mean": info["normal_force_mean"],
        "force_std": info["normal_force_std"],
        "force_max": info["normal_force_max"],
        "reference": reference,
        "reference_std": job["reference_std"],
        "ratio": info["normal_force_mean"] / reference,
        "bottom_out": info["bottom_out_ratio"],
        "safety_stop": bool(info["safety_stop"]),
        "physics_error": info["physics_error"],
        "guard_steps": policy.guard_stats["retract_steps"],
        "guard_capped_steps": policy.guard_stats["capped_steps"],
        "force_limit": policy.guard_stats["force_limit"],
        "tool_check_failed": policy.guard_stats["tool_check_failed"],
        "proxy": force_at_depth(obs["exploration"], 0.01),
        "steps": len(forces),
    }
    if job["trace"]:
        record["trace"] = {
            "t": [round(t, 4) for t in times],
            "force": [round(f, 3) for f in forces],
            "reading": [round(f, 3) for f in readings],
            "z": [round(z, 5) for z in heights],
        }
    return record


# ---- references ------------------------------------------------------------------------------------------
def _reference_job(args) -> tuple[float, float]:
    """The demonstrator's mean (std) contact force after 2 s with a sponge on the demonstration table."""
    from ..data.generate import DemonstrationJob, demonstration_episode

    sponge, hz = args
    job = DemonstrationJob(seed=0, sponges=(sponge,), fps=hz, sensor="deployment")
    parts = []
    for i in range(REFERENCE_DEMOS):
        ep = demonstration_episode(job, i)
        t = np.arange(len(ep["contact_force"])) / hz
        parts.append(ep["contact_force"][t >= METRICS_START_S - 1e-6, 0])
    f = np.concatenate(parts)
    return float(f.mean()), float(f.std())


def shipped_references(hz: float) -> dict:
    name = "references_2.5hz" if abs(hz - 2.5) < 1e-9 else f"references_{int(round(hz))}hz"
    path = REPO / "datasets" / name / "references.json"
    return json.loads(path.read_text()) if path.is_file() else {}


def resolve_references(scenarios: list[Scenario], rates: set[float], pool=None) -> dict:
    """{(hz, sponge label): (reference, std)}: shipped for named sponges, else from the demonstrator."""
    out, todo = {}, {}
    for hz in sorted(rates):
        shipped = shipped_references(hz)
        for s in scenarios:
            key = (hz, s.sponge_name)
            if s.reference_force is not None:
                out[key] = (s.reference_force, float("nan"))
            elif s.sponge_name in shipped:
                out[key] = (shipped[s.sponge_name]["reference_force"], shipped[s.sponge_name]["std"])
            elif key not in out:
                todo[key] = (s.sponge, hz)
    if todo:
        keys = list(todo)
        args = [todo[k] for k in keys]
        results = pool.map(_reference_job, args) if pool is not None else map(_reference_job, args)
        for key, value in zip(keys, tqdm(results, total=len(keys), desc="references", leave=False), strict=True):
            out[key] = value
    return out


# ---- the benchmark ---------------------------------------------------------------------------------------
def run_benchmark(
    methods: list[Method],
    scenarios: list[Scenario],
    output: str | Path,
    episodes: int = 1,
    num_workers: int = 2,
    trace_episodes: int = 1,
    scenario_file: str = "",
) -> Path:
    """Evaluate every (method, seed, scenario, episode); writes ``episodes.jsonl`` and ``run.json``."""
    from ..configuration_adaptive_wiping import AdaptiveWipingConfig

    output = Path(output)
    output.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    rates = {}
    for m in methods:
        for ckpt in m.checkpoints:
            rates[ckpt] = float(AdaptiveWipingConfig.from_pretrained(ckpt).control_hz)
    ctx = None
    pool = ProcessPoolExecutor(max_workers=num_workers, initializer=_init_worker) if num_workers > 1 else ctx
    try:
        refs = resolve_references(scenarios, set(rates.values()), pool)
        jobs = []
        for m in methods:
            for i, ckpt in enumerate(m.checkpoints):
                for s in scenarios:
                    ref, ref_std = refs[(rates[ckpt], s.sponge_name)]
                    for e in range(episodes):
                        jobs.append(
                            {
                                "method": m.label,
                                "seed": seed_of(ckpt, i),
                                "checkpoint": ckpt,
                                "scenario": s.to_dict(),
                                "sponge_label": s.sponge_name,
                                "surface_label": s.surface_name,
                                "episode": e,
                                "episode_seed": zlib.crc32(f"{s.name}|{e}".encode()),
                                "reference": ref,
                                "reference_std": ref_std,
                                "trace": i == 0 and e < trace_episodes,
                            }
                        )
        partial = output / f".episodes.jsonl.partial-{os.getpid()}"
        results = pool.map(run_episode, jobs, chunksize=4) if pool is not None else map(run_episode, jobs)
        with open(partial, "w") as f:
            for record in tqdm(results, total=len(jobs), desc="episodes", unit="ep"):
                f.write(json.dumps(record) + "\n")
        os.replace(partial, output / "episodes.jsonl")
    finally:
        if pool is not None:
            pool.shutdown()
    meta = {
        "scenario_file": scenario_file,
        "scenarios": len(scenarios),
        "episodes_per_scenario": episodes,
        "methods": {m.label: list(m.checkpoints) for m in methods},
        "total_episodes": len(jobs),
        "seconds": round(time.perf_counter() - t0, 1),
        "commit": _commit(),
    }
    (output / "run.json").write_text(json.dumps(meta, indent=2) + "\n")
    return output


def _commit() -> str:
    import subprocess

    try:
        head = subprocess.run(
            ["git", "rev-parse", "--short", "HEAD"], cwd=REPO, capture_output=True, text=True, check=True
        ).stdout.strip()
        dirty = subprocess.run(
            # the report's own outputs (results/, the packaged headline) do not make the code "uncommitted"
            ["git", "status", "--porcelain", "--untracked-files=no", "--", ".", ":(exclude)results",
             ":(exclude)lerobot_adaptive_wiping/reported_results.json"],
            cwd=REPO, capture_output=True, text=True,
        ).stdout.strip()  # fmt: skip
        return head + ("+uncommitted changes" if dirty else "")
    except (OSError, subprocess.CalledProcessError):
        return "unknown"


def _episodes(run_dir: str | Path) -> list[dict]:
    path = Path(run_dir) / "episodes.jsonl"
    if not path.is_file():
        raise FileNotFoundError(f"{path} does not exist: run `adaptive-wiping-bench run --output {run_dir}` first")
    return [json.loads(line) for line in path.read_text().splitlines() if line.strip()]


def load_records(run_dir: str | Path):
    """The episode records of a run folder as a DataFrame (traces dropped)."""
    import pandas as pd

    rows = _episodes(run_dir)
    for r in rows:
        r.pop("trace", None)
    return pd.DataFrame(rows)


def load_traces(run_dir: str | Path) -> list[dict]:
    """The records that kept their step traces (the first seed's first episodes)."""
    return [r for r in _episodes(run_dir) if "trace" in r]
