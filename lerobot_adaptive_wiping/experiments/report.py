"""REPORT.md, summary.json and the paper's figures from benchmark runs (``adaptive-wiping-bench report``)."""

from __future__ import annotations

import json
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from .. import paper_numbers as paper
from ..data.plot import pyplot, save_figure
from .metrics import BAND, summarise
from .runner import load_records, load_traces

TABLE_SURFACES = ("low", "high", "sloped")


def paper_method(label: str) -> str | None:
    """Which of the paper's methods a label corresponds to (by its first word)."""
    for name in ("Ours", "Baseline", "AC"):
        if label.split()[0].rstrip("+*:") in (name, f"{name}+"):
            return name
    return None


def _pct(x) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{100 * x:.0f}%"


def _num(x, digits=2) -> str:
    return "-" if x is None or (isinstance(x, float) and math.isnan(x)) else f"{x:.{digits}f}"


def summary_markdown(summary: pd.DataFrame) -> str:
    lines = [
        "| method | seeds | episodes | contact mean / min | scenarios with full contact | latest contact onset [s] | "
        "mean ratio | median ratio | "
        f"cells within +-{BAND:.0%} | scenarios in 75-125% | ratio range | force std / demo std [N] | max force [N] | "
        "bottom-out eps | safety stops | guard eps | beta (seeds) | beta of references |",
        "|" + "---|" * 18,
    ]
    for _, r in summary.iterrows():
        lines.append(
            f"| {r.method} | {r.seeds} | {r.episodes} | {_pct(r.contact_mean)} / {_pct(r.contact_min)} | "
            f"{r.full_contact_scenarios}/{r.scenarios} | {_num(r.contact_onset_max_s, 1)} | "
            f"{_pct(r.ratio_mean)} | {_pct(r.ratio_median)} | "
            f"{_pct(r.within_band)} | {r.scenarios_in_75_125}/{r.scenarios} | "
            f"{_pct(r.ratio_min)}-{_pct(r.ratio_max)} | "
            f"{_num(r.force_std_mean, 1)} / {_num(r.reference_std_mean, 1)} | {_num(r.force_max, 0)} | "
            f"{r.bottom_out_episodes} | {r.safety_stops} | {r.guard_episodes} | "
            f"{_num(r.beta_mean)} +- {_num(r.beta_std)} | {_num(r.beta_reference)} |"
        )
    return "\n".join(lines)


def _cell(d: pd.DataFrame) -> str:
    if d.empty:
        return "- | - | -"
    return (
        f"{_pct(d['contact'].mean())} | {_num(d['force_mean'].mean(), 1)} ({_pct(d['ratio'].mean())}) | "
        f"{_num(d['force_std'].mean(), 1)}"
    )


def table2_markdown(records: pd.DataFrame) -> str:
    """Per sponge and method: contact, mean force (ratio), std on each table, and the average, next to the paper."""
    methods = list(dict.fromkeys(records["method"]))
    head = "| sponge | method | " + " | ".join(
        f"{s} contact | {s} force [N] (ratio) | {s} std" for s in (*TABLE_SURFACES, "average")
    )
    lines = [head + " | paper average ratio |", "|" + "---|" * 16]
    sponges = list(dict.fromkeys(records["sponge"]))
    for sponge in (*paper.SPONGES, *[s for s in sponges if s not in paper.SPONGES]):
        if sponge not in sponges:
            continue
        for m in methods:
            d = records[(records["sponge"] == sponge) & (records["method"] == m)]
            cells = [_cell(d[d["surface"] == s]) for s in TABLE_SURFACES] + [_cell(d)]
            pm = paper_method(m)
            ref = paper.TABLE2.get(pm, {}).get(sponge) if pm else None
            ratios = [v[1] for v in ref.values() if v[1] is not None] if ref else []
            paper_ratio = _pct(float(np.mean(ratios))) if ratios else "-"
            lines.append(f"| {sponge} | {m} | " + " | ".join(cells) + f" | {paper_ratio} ({pm or '-'}) |")
    lines.append("| **average** | | | | | | | | | | | | | | | |")
    for m in methods:
        d = records[records["method"] == m]
        cells = [_cell(d[d["surface"] == s]) for s in TABLE_SURFACES] + [_cell(d)]
        pm = paper_method(m)
        pa = paper.TABLE2_AVERAGE.get(pm, {}).get("average") if pm else None
        lines.append(
            f"| **average** | **{m}** | " + " | ".join(cells) + f" | {_pct(pa[1]) if pa else '-'} ({pm or '-'}) |"
        )
    return "\n".join(lines)


def table2_average_markdown(records: pd.DataFrame) -> str:
    """The paper's average rows: contact and ratio per table height, ours next to the paper's."""
    lines = [
        "| method | " + " | ".join(f"{s}: contact, ratio (paper)" for s in (*TABLE_SURFACES, "average")) + " |",
        "|---|---|---|---|---|",
    ]
    for m in dict.fromkeys(records["method"]):
        d = records[records["method"] == m]
        pm = paper_method(m)
        cells = []
        for s in (*TABLE_SURFACES, "average"):
            e = d if s == "average" else d[d["surface"] == s]
            pa = paper.TABLE2_AVERAGE.get(pm, {}).get(s) if pm else None
            theirs = f"({_pct(pa[0])}, {_pct(pa[1])})" if pa else "(-)"
            ratio = e.groupby("scenario")["ratio"].mean().mean()
            cells.append(f"{_pct(e['contact'].mean())}, {_pct(ratio)} {theirs}")
        lines.append(f"| {m} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def table3_markdown(records: pd.DataFrame) -> str:
    methods = list(dict.fromkeys(records["method"]))
    lines = [
        "| sponge | " + " | ".join(f"{m}: contact, force [N] (ratio), std" for m in methods) + " | paper Ours |",
        "|" + "---|" * (len(methods) + 2),
    ]
    for sponge in dict.fromkeys(records["sponge"]):
        cells = []
        for m in methods:
            d = records[(records["sponge"] == sponge) & (records["method"] == m)]
            cells.append(_cell(d).replace(" | ", ", "))
        p = paper.TABLE3.get(sponge)
        lines.append(f"| {sponge} | " + " | ".join(cells) + f" | {_pct(p[1]) if p else '-'} |")
    avg = []
    for m in methods:
        d = records[records["method"] == m]
        avg.append(f"{_pct(d['contact'].mean())}, ratio {_pct(d.groupby('scenario')['ratio'].mean().mean())}")
    lines.append("| **average** | " + " | ".join(avg) + f" | {_pct(paper.TABLE3_AVERAGE_RATIO)} |")
    return "\n".join(lines)


def table4_markdown(records: pd.DataFrame) -> str:
    lines = [
        "| variant | seeds | contact | average ratio | median ratio | cells within +-20% | paper average ratio |",
        "|---|---|---|---|---|---|---|",
    ]
    for m in dict.fromkeys(records["method"]):
        d = records[records["method"] == m]
        scen = d.groupby("scenario")["ratio"].mean()
        cells = d.groupby(["seed", "scenario"])["ratio"].mean()
        p = paper.TABLE4.get(m)
        lines.append(
            f"| {m} | {d['seed'].nunique()} | {_pct(d['contact'].mean())} | {_pct(scen.mean())} | "
            f"{_pct(scen.median())} | "
            f"{_pct(((cells - 1).abs() <= BAND).mean())} | {_pct(p) if p else '-'} |"
        )
    return "\n".join(lines)


def fault_matrix_markdown(records: pd.DataFrame) -> str:
    """Per fault (the scenario name's prefix) and method: contact, force ratio, peak force vs the guard limit."""
    r = records.assign(fault=records["scenario"].str.split(" | ", regex=False).str[0])
    methods = list(dict.fromkeys(r["method"]))
    lines = [
        "| fault | "
        + " | ".join(f"{m}: contact, mean ratio, max force / limit [N], guard eps" for m in methods)
        + " |",
        "|" + "---|" * (len(methods) + 1),
    ]
    for fault, d in r.groupby("fault", sort=False):
        cells = []
        for m in methods:
            e = d[d["method"] == m]
            limit = e["force_limit"].min() if "force_limit" in e else float("nan")
            over = (e["force_max"] / e["force_limit"]).max() if "force_limit" in e else float("nan")
            tool = int(e["tool_check_failed"].sum()) if "tool_check_failed" in e else 0
            cells.append(
                f"{_pct(e['contact'].mean())}, {_pct(e.groupby('scenario')['ratio'].mean().mean())}, "
                f"{_num(e['force_max'].max(), 0)} / {_num(limit, 0)} (peak/limit {_num(over)}), "
                f"{int((e['guard_steps'] > 0).sum())}/{len(e)}" + (f", tool check {tool}/{len(e)}" if tool else "")
            )
        lines.append(f"| {fault} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


# ---- figures -------------------------------------------------------------------------------------------------
def figure_box(records: pd.DataFrame, path: Path) -> None:
    plt = pyplot()
    methods = list(dict.fromkeys(records["method"]))
    data = [records[records["method"] == m].groupby(["seed", "scenario"])["ratio"].mean().values for m in methods]
    fig, ax = plt.subplots(figsize=(1.6 * len(methods) + 2, 4))
    ax.boxplot(data)
    ax.set_xticks(range(1, len(methods) + 1), methods, rotation=15, ha="right", fontsize=8)
    ax.axhline(1.0, ls=":", c="k")
    ax.axhspan(1 - BAND, 1 + BAND, color="g", alpha=0.08)
    ax.set_ylabel("applied / reference force")
    ax.set_title("Force ratio per (seed, scenario)")
    save_figure(fig, path, dpi=120)


def figure_lines(records: pd.DataFrame, key: str, order: list, path: Path, title: str) -> None:
    plt = pyplot()
    fig, ax = plt.subplots(figsize=(max(5, 0.7 * len(order) + 3), 4))
    for m in dict.fromkeys(records["method"]):
        d = records[records["method"] == m]
        per_seed = d.groupby(["seed", key])["ratio"].mean().unstack(key).reindex(columns=order)
        mean = per_seed.mean().values
        lo, hi = per_seed.min().values, per_seed.max().values
        x = np.arange(len(order))
        ax.plot(x, mean, marker="o", label=m)
        ax.fill_between(x, lo, hi, alpha=0.15)
    ax.set_xticks(np.arange(len(order)), order, fontsize=8)
    ax.axhline(1.0, ls=":", c="k")
    ax.set_ylabel("applied / reference force (band: seed range)")
    ax.set_title(title)
    ax.legend(fontsize=7)
    save_figure(fig, path, dpi=120)


def figure_profiles(traces: list[dict], sponge: str, surfaces: list, methods: list, path: Path, title: str) -> bool:
    plt = pyplot()
    chosen = [t for t in traces if t["sponge"] == sponge and t["surface"] in surfaces and t["method"] in methods]
    if not chosen:
        return False
    fig, axes = plt.subplots(1, len(surfaces), figsize=(4 * len(surfaces), 3.2), sharey=True, squeeze=False)
    for ax, surface in zip(axes[0], surfaces, strict=True):
        for t in chosen:
            if t["surface"] == surface:
                ax.plot(t["trace"]["t"], t["trace"]["force"], label=t["method"])
                ax.axhline(t["reference"], ls=":", c="k")
        ax.set_title(f"{sponge} / {surface}", fontsize=9)
        ax.set_xlabel("time [s]")
    axes[0][0].set_ylabel("contact normal force [N] (dotted: reference)")
    axes[0][-1].legend(fontsize=7)
    fig.suptitle(title, fontsize=10)
    save_figure(fig, path, dpi=120)
    return True


def figure_episode(traces: list[dict], scenario: str, path: Path, methods: list | None = None) -> Path:
    """One scenario's traced episode of every (or each chosen) method: contact force, FT reading and reference
    above, TCP height below (the paper's Fig. 5/6 style). Raises ValueError naming what was traced."""
    chosen = [t for t in traces if t["scenario"] == scenario and (not methods or t["method"] in methods)]
    if not chosen:
        have = sorted({t["scenario"] for t in traces})
        labels = sorted({t["method"] for t in traces})
        raise ValueError(
            f"no traced episode of scenario {scenario!r}"
            + (f" for methods {methods}" if methods else "")
            + f"; traced scenarios: {have[:12]}{' ...' if len(have) > 12 else ''}; methods: {labels}"
        )
    plt = pyplot()
    fig, (ax_f, ax_z) = plt.subplots(2, 1, figsize=(8, 5.5), sharex=True)
    for t in chosen:
        tr = t["trace"]
        line = ax_f.plot(tr["t"], tr["force"], lw=1.2, label=f"{t['method']} (seed {t['seed']})")[0]
        ax_f.plot(tr["t"], tr["reading"], lw=0.8, ls="--", c=line.get_color())
        ax_z.plot(tr["t"], 1000 * np.asarray(tr["z"]), lw=1.2, c=line.get_color())
    ax_f.axhline(chosen[0]["reference"], ls=":", c="k", label="reference")
    ax_f.set_ylabel("normal force [N]\n(solid: contact, dashed: FT)")
    ax_f.legend(fontsize=7)
    ax_z.set_ylabel("TCP height [mm] (task frame)")
    ax_z.set_xlabel("time [s]")
    fig.suptitle(f"{scenario}", fontsize=10)
    return save_figure(fig, path, dpi=120)


def figure_wall(traces: list[dict], method: str, path: Path) -> bool:
    plt = pyplot()
    chosen = [t for t in traces if t["surface"] == "wall" and t["method"] == method]
    if not chosen:
        return False
    fig, ax = plt.subplots(figsize=(7, 3.5))
    for t in chosen:
        line = ax.plot(t["trace"]["t"], t["trace"]["reading"], label=t["sponge"], lw=1)[0]
        ax.axhline(t["reference"], ls=":", c=line.get_color(), lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("FT normal reading [N] (dotted: reference)")
    ax.set_title(f"Wall wiping, {method}: FT profiles", fontsize=10)
    ax.legend(fontsize=6, ncol=2)
    save_figure(fig, path, dpi=120)
    return True


def figure_ablation(records: pd.DataFrame, path: Path) -> None:
    plt = pyplot()
    methods = list(dict.fromkeys(records["method"]))
    ours = [records[records["method"] == m].groupby("scenario")["ratio"].mean().mean() for m in methods]
    theirs = [paper.TABLE4.get(m, np.nan) for m in methods]
    x = np.arange(len(methods))
    fig, ax = plt.subplots(figsize=(1.0 * len(methods) + 3, 3.8))
    ax.bar(x - 0.2, ours, 0.4, label="ours (simulation)")
    ax.bar(x + 0.2, theirs, 0.4, label="paper (Table IV)")
    ax.axhline(1.0, ls=":", c="k")
    ax.set_xticks(x, methods, rotation=20, ha="right", fontsize=8)
    ax.set_ylabel("average applied / reference force")
    ax.legend(fontsize=8)
    save_figure(fig, path, dpi=120)


# ---- the report ------------------------------------------------------------------------------------------------
HEADLINE_KEYS = ("method", "seeds", "episodes", "contact_mean", "ratio_mean", "ratio_median", "within_band",
                 "safety_stops")  # fmt: skip


def headline(main: dict) -> dict:
    """The few figures a model card quotes, from summary.json's ``main`` section."""
    run = main["run"]
    return {
        "commit": run.get("commit"),
        "scenario_file": run.get("scenario_file"),
        "scenarios": run.get("scenarios"),
        "rows": [
            {k: (round(r[k], 4) if isinstance(r[k], float) else r[k]) for k in HEADLINE_KEYS}
            for r in main["summary_all"]
        ],
    }


def build_report(
    main_run: str | Path,
    output: str | Path,
    unseen_run: str | Path | None = None,
    ablation_run: str | Path | None = None,
    extra_runs: dict | None = None,
    notes: str | Path | None = None,
    timings: str | Path | None = None,
    fault_run: str | Path | None = None,
) -> Path:
    """Write REPORT.md, summary.json, headline.json (what model cards quote) and figures/ under ``output``;
    returns the REPORT.md path."""
    output = Path(output)
    figs = output / "figures"
    figs.mkdir(parents=True, exist_ok=True)
    records = load_records(main_run)
    meta = json.loads((Path(main_run) / "run.json").read_text())
    traces = load_traces(main_run)
    table = records[records["surface"].isin(TABLE_SURFACES)]
    wall = records[records["surface"] == "wall"]
    summary_all, summary_table = summarise(records), summarise(table) if len(table) else None
    out_json: dict = {"main": {"run": meta, "summary_all": summary_all.to_dict("records")}}
    md = [
        "# Adaptive wiping in simulation: the paper's experiments",
        "",
        f"Generated {time.strftime('%Y-%m-%d %H:%M')} from commit `{meta.get('commit')}` by "
        f"`adaptive-wiping-bench report`; {meta['total_episodes']} evaluation episodes ({meta['scenarios']} "
        f"scenarios x {meta['episodes_per_scenario']} "
        f"episode(s) x every seed of every method) in the env's deployment variant, scenario file "
        f"`{meta.get('scenario_file')}`. Evaluation took {meta['seconds']:.0f} s.",
        "",
        "Metrics: contact = share of the planned control steps after 2 s with the true contact normal force above 1 N "
        "(steps cut off by a safety stop count as not pressing); contact onset = end of the first such step; force = "
        "mean (std) of that force at 100 Hz after 2 s; ratio = force / the sponge's reference force (the simulated "
        "demonstrator's mean force with that sponge on the demonstration table, `datasets/references_*`). Mean and "
        "median ratio are over scenarios (each averaged over seeds and episodes); *cells within +-20 %* counts every "
        "(seed, scenario) pair, so seeds cannot cancel out. beta = slope of log force vs log F(1 cm of the "
        "exploratory press) across sponges, per seed (mean +- std); the references' own slope is the target. "
        "Guard eps = episodes where the policy's force guard retracted (a reading above the episode's force limit); "
        "safety "
        "stops = the env's 150 N limit ended the episode.",
        "",
    ]
    if summary_table is not None:
        md += ["## Summary: the 30 table scenarios (Table II)", "", summary_markdown(summary_table), ""]
        out_json["main"]["summary_table"] = summary_table.to_dict("records")
    md += ["## Summary: all scenarios of the file (tables and wall)", "", summary_markdown(summary_all), ""]
    if len(wall):
        sw = summarise(wall)
        out_json["main"]["summary_wall"] = sw.to_dict("records")
        md += ["## Summary: wall (Table III)", "", summary_markdown(sw), ""]
    if len(table):
        md += [
            "## Table II, average rows (ours vs the paper's in brackets)",
            "",
            table2_average_markdown(table),
            "",
            "## Table II: per sponge",
            "",
            table2_markdown(table),
            "",
        ]
    if len(wall):
        md += ["## Table III: wall wiping (models trained on table demonstrations)", "", table3_markdown(wall), ""]
    if unseen_run:
        u = load_records(unseen_run)
        su = summarise(u)
        out_json["unseen"] = {
            "run": json.loads((Path(unseen_run) / "run.json").read_text()),
            "summary": su.to_dict("records"),
        }
        md += [
            "## Unseen sponges and surfaces (our own scenario file; no demonstration or tuning run saw them)",
            "",
            summary_markdown(su),
            "",
            "Per scenario (mean ratio over seeds):",
            "",
            _scenario_matrix(u),
            "",
        ]
    if ablation_run:
        a = load_records(ablation_run)
        out_json["ablation"] = {
            "run": json.loads((Path(ablation_run) / "run.json").read_text()),
            "summary": summarise(a).to_dict("records"),
        }
        md += ["## Table IV: ablations ({low, high} x {normal, s2f1})", "", table4_markdown(a), ""]
        figure_ablation(a, figs / "ablation.png")
        md += ["![ablations](figures/ablation.png)", ""]
    for title, run in (extra_runs or {}).items():
        e = load_records(run)
        out_json[title] = {"summary": summarise(e).to_dict("records")}
        md += [f"## {title}", "", summary_markdown(summarise(e)), ""]

    if fault_run:
        f = load_records(fault_run)
        out_json["faults"] = {"run": json.loads((Path(fault_run) / "run.json").read_text())}
        md += [
            "## Fault matrix (FT faults, latency, a rigid tool)",
            "",
            f"{len(f)} episodes; each cell: contact, mean force ratio, the largest peak force against the smallest "
            "per-episode guard limit (and the largest peak/limit ratio of any episode), episodes with a guard "
            "retreat. A rigid tool's ratio is against the normal sponge's reference, only for scale.",
            "",
            fault_matrix_markdown(f),
            "",
        ]
    figure_box(table if len(table) else records, figs / "ratio_box.png")
    figure_lines(
        records,
        "surface",
        [s for s in (*TABLE_SURFACES, "wall") if s in set(records["surface"])],
        figs / "ratio_heights.png",
        "Force ratio across surfaces",
    )
    order = [s for s in paper.SPONGES if s in set(records["sponge"])]
    figure_lines(
        table if len(table) else records, "sponge", order, figs / "ratio_sponges.png", "Force ratio across sponges"
    )
    md += [
        "## Figures",
        "",
        "![ratio box](figures/ratio_box.png)",
        "",
        "![heights](figures/ratio_heights.png)",
        "",
        "![sponges](figures/ratio_sponges.png)",
        "",
    ]
    methods = list(dict.fromkeys(records["method"]))
    pick = [m for m in methods if paper_method(m) in ("Ours", "Baseline")]
    if figure_profiles(
        traces,
        "s2f1",
        list(TABLE_SURFACES),
        pick,
        figs / "ft_heights_s2f1.png",
        "Unseen sponge s2f1 on the three tables (first seed)",
    ):
        md += ["![FT profiles, three heights](figures/ft_heights_s2f1.png)", ""]
    for i, m in enumerate([m for m in methods if paper_method(m) == "Ours"]):
        name = f"wall_ft_{i}.png"
        if figure_wall(traces, m, figs / name):
            md += [f"![wall FT profiles {m}](figures/{name})", ""]
    if timings and Path(timings).is_file():
        md += ["## Time of each stage (this machine)", "", "```", Path(timings).read_text().strip(), "```", ""]
    if notes and Path(notes).is_file():
        md += [Path(notes).read_text().strip(), ""]
    summary_text = json.dumps(out_json, indent=2, default=_json_default)
    (output / "summary.json").write_text(summary_text + "\n")
    summary_main = json.loads(summary_text)["main"]  # plain JSON values, as a reader of summary.json sees them
    (output / "headline.json").write_text(json.dumps(headline(summary_main), indent=2) + "\n")
    report = output / "REPORT.md"
    report.write_text("\n".join(md) + "\n")
    return report


def _scenario_matrix(records: pd.DataFrame) -> str:
    methods = list(dict.fromkeys(records["method"]))
    lines = [
        "| scenario | reference [N] | " + " | ".join(f"{m}: contact, ratio" for m in methods) + " |",
        "|" + "---|" * (len(methods) + 2),
    ]
    for scen, d in records.groupby("scenario", sort=False):
        cells = []
        for m in methods:
            e = d[d["method"] == m]
            cells.append(f"{_pct(e['contact'].mean())}, {_pct(e['ratio'].mean())}")
        lines.append(f"| {scen} | {d['reference'].iloc[0]:.1f} | " + " | ".join(cells) + " |")
    return "\n".join(lines)


def _json_default(o):
    if isinstance(o, (np.integer,)):
        return int(o)
    if isinstance(o, (np.floating,)):
        return float(o)
    if isinstance(o, np.bool_):
        return bool(o)
    raise TypeError(type(o))
