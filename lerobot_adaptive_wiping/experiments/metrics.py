"""Metrics of the experiments, computed from per-episode records (one dict per evaluated episode).

Definitions (the same for every method; see REPORT.md):

* contact: share of the episode's planned control steps after ``start_s`` whose mean true contact normal
  force exceeds ``threshold`` (1 N), per episode; steps an early stop cut off count as not pressing.
  contact onset: the end time of the first step above the threshold (the approach's length).
* force mean / std: of the true contact normal force, 100 Hz samples after 2 s; ratio = mean / reference.
* scenario ratio: the mean ratio over a scenario's episodes and seeds; a method's mean and median ratio are
  over its scenarios. "Within +-20 %" is the share of (seed, scenario) cells whose ratio is in [0.8, 1.2]:
  every trained model in every condition, so seeds cannot cancel each other out.
* beta: per seed, the slope of log(applied force) against log(F at 1 cm of the sponge's exploratory press)
  across sponges (applied force = the sponge's mean over the given scenarios); beta = 1 scales like a
  depth-based reference, beta = 0 is one force for every sponge. The references' own slope is the target.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

BAND = 0.2
FORCE_FLOOR = 0.1  # N: log of a zero or negative mean force (no contact) is taken at this floor


def step_contact(step_forces, step_times, threshold: float = 1.0, start_s: float = 2.0) -> float:
    """Share of control steps after ``start_s`` with the step's mean normal force above ``threshold``."""
    f = np.asarray(step_forces, dtype=float)
    t = np.asarray(step_times, dtype=float)
    if f.shape != t.shape:
        raise ValueError(f"step_forces {f.shape} and step_times {t.shape} differ in shape")
    keep = t > start_s + 1e-9
    return float((f[keep] > threshold).mean()) if keep.any() else 0.0


def log_slope(x, y) -> float:
    """Least-squares slope of log(y) against log(x); y is floored at FORCE_FLOOR, NaN for < 2 distinct x."""
    x = np.asarray(x, dtype=float)
    y = np.maximum(np.asarray(y, dtype=float), FORCE_FLOOR)
    if len(x) < 2 or np.ptp(np.log(x)) < 1e-9:
        return math.nan
    return float(np.polyfit(np.log(x), np.log(y), 1)[0])


def scenario_table(records: pd.DataFrame) -> pd.DataFrame:
    """Per (method, scenario): means over episodes and seeds."""
    g = records.groupby(["method", "scenario"], sort=False)
    out = g.agg(
        sponge=("sponge", "first"),
        surface=("surface", "first"),
        contact=("contact", "mean"),
        full_contact=("contact", lambda c: bool((c >= 1.0 - 1e-9).all())),
        onset=("contact_onset_s", "max"),
        force_mean=("force_mean", "mean"),
        force_std=("force_std", "mean"),
        force_max=("force_max", "max"),
        reference=("reference", "first"),
        reference_std=("reference_std", "first"),
        ratio=("ratio", "mean"),
        ratio_seed_min=("ratio", "min"),
        ratio_seed_max=("ratio", "max"),
        bottom_out=("bottom_out", "sum"),
        safety_stop=("safety_stop", "sum"),
        guard_episodes=("guard_steps", lambda s: int((s > 0).sum())),
        episodes=("ratio", "size"),
    )
    return out.reset_index()


def beta_per_seed(records: pd.DataFrame) -> pd.Series:
    """beta of each (method, seed) over the sponges in ``records``."""
    per = records.groupby(["method", "seed", "sponge"]).agg(force=("force_mean", "mean"), proxy=("proxy", "mean"))
    return per.groupby(level=["method", "seed"]).apply(lambda d: log_slope(d["proxy"], d["force"]))


def reference_beta(records: pd.DataFrame) -> float:
    per = records.groupby("sponge").agg(ref=("reference", "first"), proxy=("proxy", "mean"))
    return log_slope(per["proxy"], per["ref"])


def summarise(records: pd.DataFrame) -> pd.DataFrame:
    """One row per method: the figures of the report's summary table."""
    scen = scenario_table(records)
    cells = records.groupby(["method", "seed", "scenario"]).agg(ratio=("ratio", "mean"))
    betas = beta_per_seed(records)
    rows = []
    for method, s in scen.groupby("method", sort=False):
        c = cells.loc[method]
        b = betas.loc[method]
        r = records[records["method"] == method]
        rows.append(
            {
                "method": method,
                "seeds": int(r["seed"].nunique()),
                "scenarios": len(s),
                "episodes": len(r),
                "contact_mean": float(r["contact"].mean()),
                "contact_min": float(s["contact"].min()),
                "full_contact_scenarios": int(s["full_contact"].sum()),
                "contact_onset_max_s": float(r["contact_onset_s"].max()),
                "ratio_mean": float(s["ratio"].mean()),
                "ratio_median": float(s["ratio"].median()),
                "ratio_min": float(s["ratio"].min()),
                "ratio_max": float(s["ratio"].max()),
                "within_band": float(((c["ratio"] - 1).abs() <= BAND + 1e-12).mean()),
                "scenarios_in_75_125": int(((s["ratio"] >= 0.75) & (s["ratio"] <= 1.25)).sum()),
                "force_std_mean": float(s["force_std"].mean()),
                "reference_std_mean": float(s["reference_std"].mean()),
                "force_max": float(r["force_max"].max()),
                "bottom_out_episodes": int((r["bottom_out"] > 0).sum()),
                "safety_stops": int(r["safety_stop"].sum()),
                "guard_episodes": int((r["guard_steps"] > 0).sum()),
                "beta_mean": float(np.nanmean(b.values)) if np.isfinite(b.values).any() else math.nan,
                "beta_std": float(np.nanstd(b.values)) if np.isfinite(b.values).any() else math.nan,
                "beta_reference": reference_beta(r),
            }
        )
    return pd.DataFrame(rows)
