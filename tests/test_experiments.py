"""The experiments: metric definitions on synthetic traces, scenario files, the runner and the report."""

import json
import math

import numpy as np
import pandas as pd
import pytest
from policy_helpers import REPO

from lerobot_adaptive_wiping.experiments.metrics import log_slope, scenario_table, step_contact, summarise
from lerobot_adaptive_wiping.experiments.scenarios import ScenarioError, load_scenarios


# ---- metrics -------------------------------------------------------------------------------------------------
def test_step_contact_counts_steps_after_the_start():
    t = np.arange(1, 26) * 0.4  # 25 steps at 2.5 Hz
    f = np.where(t < 3.0, 0.0, 10.0)  # contact from 3.2 s
    # steps after 2 s: 2.4 ... 10.0 = 20 steps, of which 3.2 ... 10.0 = 18 press
    assert step_contact(f, t, threshold=1.0, start_s=2.0) == pytest.approx(18 / 20)
    assert step_contact(np.full(25, 0.5), t) == 0.0
    with pytest.raises(ValueError, match="shape"):
        step_contact([1.0, 2.0], [0.4])


def test_log_slope_recovers_power_laws_and_floors_missing_contact():
    x = np.array([4.0, 6.5, 8.8, 11.2])
    assert log_slope(x, 3.0 * x) == pytest.approx(1.0)
    assert log_slope(x, np.full(4, 10.0)) == pytest.approx(0.0, abs=1e-12)
    assert log_slope(x, 2.0 * x**0.5) == pytest.approx(0.5)
    assert math.isnan(log_slope([5.0, 5.0], [1.0, 2.0]))
    # zero force (no contact) is floored at 0.1 N, not -inf
    assert np.isfinite(log_slope(x, [0.0, 1.0, 2.0, 3.0]))


def _records(ratios_by_seed, proxies, refs, method="m"):
    rows = []
    for seed, ratios in enumerate(ratios_by_seed):
        for i, (ratio, proxy, ref) in enumerate(zip(ratios, proxies, refs, strict=True)):
            rows.append(
                dict(method=method, seed=seed, scenario=f"s{i}/low", sponge=f"s{i}", surface="low", contact=1.0,
                     contact_onset_s=1.2, force_mean=ratio * ref, force_std=1.0, force_max=2 * ratio * ref,
                     reference=ref, reference_std=2.0, ratio=ratio, bottom_out=0.0, safety_stop=False, guard_steps=0,
                     proxy=proxy)
            )  # fmt: skip
    return pd.DataFrame(rows)


def test_summary_uses_medians_bands_and_seeds_as_documented():
    proxies = np.array([4.0, 6.0, 9.0, 12.0])
    refs = 3.0 * proxies  # references scale with beta = 1
    # seed 0 overshoots two scenarios by 50 %, seed 1 undershoots them: the means cancel, the cells do not
    r = _records([[1.0, 1.0, 1.5, 1.5], [1.0, 1.0, 0.5, 0.5]], proxies, refs)
    s = summarise(r).iloc[0]
    assert s.ratio_mean == pytest.approx(1.0)
    assert s.ratio_median == pytest.approx(1.0)
    assert s.within_band == pytest.approx(0.5)  # 4 of 8 (seed, scenario) cells within +-20 %
    assert s.seeds == 2 and s.scenarios == 4 and s.episodes == 8
    assert s.beta_reference == pytest.approx(1.0)
    # one force for every sponge: beta 0 although the mean ratio can look fine
    flat = _records([[1.6, 1.1, 0.7, 0.55]], proxies, refs)
    flat["force_mean"] = 20.0
    assert summarise(flat).iloc[0].beta_mean == pytest.approx(0.0, abs=1e-9)
    table = scenario_table(r)
    assert table.loc[table.scenario == "s2/low", "ratio"].item() == pytest.approx(1.0)


# ---- scenario files ------------------------------------------------------------------------------------------
def test_paper_scenarios_are_the_40_of_the_paper():
    scen = load_scenarios(REPO / "configs" / "scenarios" / "paper_40.json")
    assert len(scen) == 40
    assert sum("table2" in s.tags for s in scen) == 30 and sum("table3" in s.tags for s in scen) == 10
    assert {s.surface_name for s in scen} == {"low", "high", "sloped", "wall"}
    assert all(s.env["sensor"] == "deployment" for s in scen)  # never the pre-training sensor


def test_unseen_yaml_scenarios_parse_with_parameter_labels():
    scen = load_scenarios(REPO / "configs" / "scenarios" / "unseen.yaml")
    assert len(scen) == 20
    assert scen[0].name == "k300-mu0.5-w0.11/table-0.02m+0deg"
    assert len({s.name for s in scen}) == 20


@pytest.mark.parametrize(
    "text, message",
    [
        ('{"scenarios": [\n  {"sponge": "normal", "surface": "low"},\n  {"sponge": }\n]}', "line 3"),
        ('{"scenarios": [{"sponge": "normal", "surface": "low", "colour": "red"}]}', r"scenarios\[0\].*colour"),
        ('{"scenarios": [{"sponge": "nope", "surface": "low"}]}', r"scenarios\[0\]\.sponge"),
        ('{"scenarios": [{"sponges": ["normal", {"stiffness": -1}], "surface": "low"}]}', r"scenarios\[0\]\.sponges\[1\]"),  # noqa: E501
        ('{"scenarios": [{"sponge": "normal", "surface": {"family": "roof"}}]}', r"scenarios\[0\]\.surface"),
        ('{"scenarios": [{"sponge": "normal", "surface": "low", "env": {"ft_latency_steps": 99}}]}', "ft_latency_steps"),  # noqa: E501
        ('{"scenarios": [{"sponge": "normal", "surface": "low", "env": {"sensor": {"noise": 1}}}]}', r"scenarios\[0\]\.env"),  # noqa: E501
        ('{"scenarios": [{"sponge": "normal", "surface": "low", "env": {"control_hz": 5}}]}', "control_hz"),
        ('{"scenarios": [{"sponge": "normal"}]}', "'surface' or 'surfaces'"),
        ('{"scenarios": [{"sponge": "normal", "surface": "low", "reference_force": -3}]}', "reference_force"),
        ('{"scenarios": [{"sponge": "normal", "surface": "low"}, {"sponge": "normal", "surface": "low"}]}', "duplicate"),  # noqa: E501
        ('{"scenarios": []}', "non-empty"),
    ],
)  # fmt: skip
def test_invalid_scenario_files_name_the_line_or_field(tmp_path, text, message):
    path = tmp_path / "bad.json"
    path.write_text(text)
    with pytest.raises(ScenarioError, match=message) as err:
        load_scenarios(path)
    assert "bad.json" in str(err.value)


def test_invalid_yaml_is_reported(tmp_path):
    path = tmp_path / "bad.yaml"
    path.write_text("scenarios:\n  - sponge: normal\n    surface: [low\n")
    with pytest.raises(ScenarioError, match="invalid YAML"):
        load_scenarios(path)


# ---- the runner and the report, end to end on a tiny scenario file --------------------------------------------
@pytest.fixture(scope="module")
def tiny_bench(encoder_dir, tmp_path_factory):
    """An untrained FT-loop policy and its two AC variants on 3 short scenarios, then the report."""
    from lerobot.policies.factory import make_pre_post_processors
    from policy_helpers import make_policy

    from lerobot_adaptive_wiping.baselines.__main__ import build_admittance
    from lerobot_adaptive_wiping.experiments.report import build_report
    from lerobot_adaptive_wiping.experiments.runner import Method, run_benchmark

    root = tmp_path_factory.mktemp("bench")
    policy = make_policy(encoder_dir[0], control_hz=10.0)
    ckpt = root / "ours" / "seed1"
    policy.save_pretrained(ckpt)
    pre, post = make_pre_post_processors(policy.config, dataset_stats=None)
    pre.save_pretrained(ckpt)
    post.save_pretrained(ckpt)
    build_admittance(ckpt, root / "ac" / "seed1", "stable")
    scen = root / "tiny.json"
    scen.write_text(
        json.dumps(
            {
                "defaults": {"env": {"sensor": "deployment", "episode_length_s": 3.0}},
                "scenarios": [
                    {"sponges": ["normal", "s3f1"], "surfaces": ["high"], "tags": ["table2"]},
                    {"sponge": {"stiffness": 500, "friction": 1.0, "width": 0.1}, "surface": "wall"},
                ],
            }
        )
    )
    methods = [Method.parse(f"Ours (untrained)={ckpt}"), Method.parse(f"AC (stable)={root / 'ac' / 'seed*'}")]
    run = run_benchmark(methods, load_scenarios(scen), root / "run", episodes=1, num_workers=1)
    report = build_report(run, root / "report")
    return run, report


def test_benchmark_records_every_episode_with_metrics(tiny_bench):
    run, _ = tiny_bench
    rows = [json.loads(line) for line in (run / "episodes.jsonl").read_text().splitlines()]
    assert len(rows) == 2 * 3
    meta = json.loads((run / "run.json").read_text())
    assert meta["total_episodes"] == 6 and meta["scenarios"] == 3
    for r in rows:
        assert 0.0 <= r["contact"] <= 1.0 and r["proxy"] > 0
        assert r["steps"] == 30 or r["safety_stop"] or r["physics_error"]  # 3 s at 10 Hz unless stopped
        assert r["reference"] > 0 and r["ratio"] == pytest.approx(r["force_mean"] / r["reference"])
    ac = [r for r in rows if r["method"].startswith("AC")]
    # The stable AC reaches the high table (1 cm below the start) and presses near its F(1 cm) target.
    assert all(r["steps"] == 30 and r["contact"] > 0.5 for r in ac)
    custom = [r for r in rows if r["surface"] == "wall"]
    assert custom[0]["sponge"] == "k500-mu1-w0.1" and custom[0]["reference"] > 5  # from the demonstrator
    assert "trace" in ac[0] and len(ac[0]["trace"]["force"]) == 30


def test_report_renders_tables_and_figures(tiny_bench):
    _, report = tiny_bench
    text = report.read_text()
    assert "## Summary: the 30 table scenarios" in text and "Table III" in text
    assert "Ours (untrained)" in text and "AC (stable)" in text
    for fig in ("ratio_box.png", "ratio_heights.png", "ratio_sponges.png"):
        assert (report.parent / "figures" / fig).stat().st_size > 1000
    summary = json.loads((report.parent / "summary.json").read_text())
    assert {r["method"] for r in summary["main"]["summary_all"]} == {"Ours (untrained)", "AC (stable)"}


def test_plot_draws_every_method_of_a_traced_scenario(tiny_bench, tmp_path, capsys):
    from lerobot_adaptive_wiping.experiments.cli import main

    run, _ = tiny_bench
    out = tmp_path / "ep.png"
    assert main(["plot", "--run", str(run), "--scenario", "s3f1/high", "--output", str(out)]) == 0
    assert out.stat().st_size > 20_000
    assert main(["plot", "--run", str(run), "--scenario", "s3f1/low", "--output", str(out)]) == 2
    err = capsys.readouterr().err
    assert "no traced episode of scenario 's3f1/low'" in err and "'s3f1/high'" in err and "AC (stable)" in err


def test_bench_cli_rejects_bad_input(tmp_path, capsys):
    from lerobot_adaptive_wiping.experiments.cli import main

    assert main(["run", "--method", "no-equals-sign", "--output", str(tmp_path)]) == 2
    assert "LABEL=PATH" in capsys.readouterr().err
    assert main(["run", "--method", f"x={tmp_path}", "--output", str(tmp_path)]) == 2
    assert "not a checkpoint folder" in capsys.readouterr().err
    assert main(["report", "--main", str(tmp_path / "missing"), "--output", str(tmp_path)]) == 2
    assert "does not exist" in capsys.readouterr().err
