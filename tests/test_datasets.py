"""Our LeRobotDataset datasets: schema, determinism, sharding, demonstrator quality, references, bad input."""

import json
import os
from pathlib import Path

import numpy as np
import pytest

from lerobot_adaptive_wiping.data import generate
from lerobot_adaptive_wiping.data.cli import main as cli
from lerobot_adaptive_wiping.data.features import (
    DEMONSTRATION_FEATURES,
    EXPLORATION_FEATURES,
    DatasetSchemaError,
    validate_dataset,
    validate_features,
)

REPO = Path(__file__).resolve().parents[1]
SHIPPED = REPO / "datasets"


def load(root, repo_id="local/test"):
    from lerobot.datasets.lerobot_dataset import LeRobotDataset

    return LeRobotDataset(repo_id, root=root)


def columns(ds, keys):
    table = ds.hf_dataset.with_format("numpy")
    return {k: np.asarray(table[k]) for k in keys}


@pytest.fixture(scope="module")
def exploration(tmp_path_factory):
    root = tmp_path_factory.mktemp("expl") / "ds"
    job = generate.ExplorationJob(seed=3)
    generate.generate_exploration(root, "local/test", job, num_episodes=4, num_workers=1)
    return root


@pytest.fixture(scope="module")
def demos(tmp_path_factory):
    root = tmp_path_factory.mktemp("demos") / "ds"
    job = generate.DemonstrationJob(seed=5, sponges=("normal", "s3f1"), fps=10)
    generate.generate_demonstrations(root, "local/test", job, num_episodes=4, num_workers=2)
    return root


def test_exploration_schema(exploration):
    ds = load(exploration)
    validate_dataset(ds, "exploration", expected_fps=100)
    assert ds.meta.total_episodes == 4 and ds.meta.total_frames == 1600
    for key, spec in EXPLORATION_FEATURES.items():
        assert ds.meta.features[key]["dtype"] == spec["dtype"]
        assert tuple(ds.meta.features[key]["shape"]) == spec["shape"]
    item = ds[0]
    assert item["observation.force_torque"].shape == (6,) and item["sponge_params"].shape == (4,)
    assert (exploration / "meta" / "stats.json").is_file()


def test_exploration_is_deterministic_and_independent_of_workers(exploration, tmp_path):
    again = tmp_path / "again"
    generate.generate_exploration(again, "local/test", generate.ExplorationJob(seed=3), num_episodes=4, num_workers=2)
    keys = list(EXPLORATION_FEATURES)
    a, b = columns(load(exploration), keys), columns(load(again), keys)
    for k in keys:
        assert np.array_equal(a[k], b[k]), k
    other = tmp_path / "other"
    generate.generate_exploration(other, "local/test", generate.ExplorationJob(seed=4), num_episodes=1)
    assert not np.array_equal(columns(load(other), ["sponge_params"])["sponge_params"][0], a["sponge_params"][0])


def test_shards_by_seed_range_merge_into_the_same_dataset(exploration, tmp_path):
    job = generate.ExplorationJob(seed=3)
    generate.generate_exploration(tmp_path / "s0", "local/s0", job, num_episodes=2, first_episode=0)
    generate.generate_exploration(tmp_path / "s1", "local/s1", job, num_episodes=2, first_episode=2)
    assert cli(["merge", str(tmp_path / "s0"), str(tmp_path / "s1"), "--root", str(tmp_path / "merged")]) == 0
    keys = list(EXPLORATION_FEATURES) + ["episode_index"]
    merged, whole = columns(load(tmp_path / "merged"), keys), columns(load(exploration), keys)
    for k in keys:
        assert np.array_equal(merged[k], whole[k]), k


def test_exploration_features_separate_the_sponges(tmp_path):
    forces = {}
    for name in ("normal", "s1f2", "s2f2", "s3f2"):
        ep = generate.exploration_episode(generate.ExplorationJob(seed=0, sponge=name), 0)
        forces[name] = -ep["observation.force_torque"][190:200, 2].mean()
    values = [forces[n] for n in ("normal", "s1f2", "s2f2", "s3f2")]
    assert np.all(np.diff(values) > 2.0), forces


def test_demonstration_schema_and_contact(demos):
    ds = load(demos)
    validate_dataset(ds, "demonstration", expected_fps=10)
    assert ds.meta.total_episodes == 4 and ds.meta.total_frames == 400
    item = ds[3]
    assert item["observation.exploration"].shape == (400, 6)
    assert item["action"].shape == (3,)
    c = columns(ds, ["contact_force", "timestamp", "episode_index", "observation.exploration"])
    wiping = c["timestamp"] >= 2.0
    assert (c["contact_force"].reshape(-1)[wiping] > 1.0).all(), "demonstrations must keep contact after 2 s"
    # the exploration is constant within an episode and differs between sponges
    e = c["observation.exploration"]
    first = {int(i): e[np.flatnonzero(c["episode_index"] == i)] for i in range(4)}
    assert all(np.array_equal(v[0], v[-1]) for v in first.values())
    assert np.abs(first[0][0] - first[1][0]).max() > 5.0


def test_demonstrator_corrects_from_the_force_error(demos):
    """Hold phase: the labelled dz is explained by the normal force (R^2 > 0.5) with a restoring slope."""
    ds = load(demos)
    c = columns(ds, ["action", "observation.force_torque", "timestamp", "episode_index", "reference_force"])
    for ep in range(4):
        m = (c["episode_index"] == ep) & (c["timestamp"] >= 3.0)
        dz = c["action"][m, 2]
        error = c["reference_force"].reshape(-1)[m] - (-c["observation.force_torque"][m, 2])  # target - pressing
        slope, intercept = np.polyfit(error, dz, 1)
        residual = dz - (slope * error + intercept)
        r2 = 1 - residual.var() / dz.var()
        assert slope < 0, "restoring: pressing less than the target must move towards the surface (dz < 0)"
        assert r2 > 0.5, f"episode {ep}: R^2={r2:.2f}"


def test_demonstrations_are_deterministic(demos, tmp_path):
    again = tmp_path / "again"
    job = generate.DemonstrationJob(seed=5, sponges=("normal", "s3f1"), fps=10)
    generate.generate_demonstrations(again, "local/test", job, num_episodes=4, num_workers=1)
    keys = list(DEMONSTRATION_FEATURES)
    a, b = columns(load(demos), keys), columns(load(again), keys)
    assert all(np.array_equal(a[k], b[k]) for k in keys)


def test_demonstrations_differ_like_a_persons():
    job = generate.DemonstrationJob(seed=1, sponges=("normal",), fps=10)
    styles = [generate.demonstration_episode(job, i)["_info"]["style"] for i in range(3)]
    angles = [s["stroke_angle"] for s in styles]
    assert len(set(angles)) == 3 and all(0 <= a <= np.pi for a in angles)
    assert all(0.97 <= s["target_scale"] <= 1.03 for s in styles)


def test_shipped_datasets_load_offline_and_match_the_schema():
    for name, kind, fps in (
        ("demos_normal_10hz", "demonstration", 10),
        ("demos_normal_2.5hz", "demonstration", 2.5),
        ("exploration_normal", "exploration", 100),
        ("references_10hz", "demonstration", 10),
    ):
        root = SHIPPED / name
        ds = load(root, f"local/{name}")
        validate_dataset(ds, kind, expected_fps=fps)
        assert (root / "README.md").read_text().startswith("---\nlicense: apache-2.0")
    assert load(SHIPPED / "demos_normal_10hz").meta.total_episodes == 8


@pytest.mark.parametrize("refs", ["references_10hz", "references_2.5hz"])
def test_reference_forces_are_ordered_by_stiffness_and_in_the_papers_range(refs):
    table = json.loads((SHIPPED / refs / "references.json").read_text())
    assert len(table) == 10 and all(r["contact"] == 1.0 for r in table.values())
    level = {s: np.mean([table[f"s{s}f{f}"]["reference_force"] for f in (1, 2, 3)]) for s in (1, 2, 3)}
    assert table["normal"]["reference_force"] < level[1] < level[2] < level[3]
    forces = [r["reference_force"] for r in table.values()]
    assert 9.0 <= min(forces) and max(forces) <= 42.0


def test_dataloader_with_delta_timestamps_and_lerobot_sampler():
    import torch
    from lerobot.datasets.lerobot_dataset import LeRobotDataset
    from lerobot.datasets.sampler import EpisodeAwareSampler

    root = SHIPPED / "demos_normal_10hz"
    window = [-0.4, -0.3, -0.2, -0.1, 0.0]
    ds = LeRobotDataset("local/demos", root=root, delta_timestamps={"observation.force_torque": window})
    sampler = EpisodeAwareSampler(
        ds.meta.episodes["dataset_from_index"], ds.meta.episodes["dataset_to_index"], shuffle=True, seed=0
    )
    batch = next(iter(torch.utils.data.DataLoader(ds, batch_size=16, sampler=sampler)))
    assert batch["observation.force_torque"].shape == (16, 5, 6)
    assert batch["observation.force_torque_is_pad"].shape == (16, 5)
    assert batch["observation.exploration"].shape == (16, 400, 6)


# ---- bad input ------------------------------------------------------------------------------------------


def test_existing_root_is_refused_and_untouched(tmp_path, capsys):
    root = tmp_path / "exists"
    root.mkdir()
    (root / "keep.txt").write_text("mine")
    with pytest.raises(SystemExit, match="already exists"):
        cli(["demos", "--root", str(root), "--num-episodes", "1"])
    assert [p.name for p in root.iterdir()] == ["keep.txt"]


def test_unknown_sponge_or_surface_is_named(tmp_path, capsys):
    assert cli(["demos", "--root", str(tmp_path / "a"), "--sponges", "normal,mop"]) == 2
    assert "unknown sponge 'mop'" in capsys.readouterr().err
    assert cli(["demos", "--root", str(tmp_path / "b"), "--surface", "ceiling"]) == 2
    assert "unknown surface 'ceiling'" in capsys.readouterr().err
    assert not (tmp_path / "a").exists() and not (tmp_path / "b").exists()


@pytest.mark.parametrize("count", ["0", "-3"])
def test_non_positive_episode_count_is_rejected(tmp_path, count, capsys):
    with pytest.raises(SystemExit):
        cli(["exploration", "--root", str(tmp_path / "x"), "--num-episodes", count])
    assert "must be a positive integer" in capsys.readouterr().err


def test_interrupted_generation_leaves_nothing_behind(tmp_path, monkeypatch):
    real = generate.exploration_episode

    def flaky(job, index):
        if index == 2:
            raise KeyboardInterrupt  # as if the user pressed Ctrl-C mid-way
        return real(job, index)

    monkeypatch.setattr(generate, "exploration_episode", flaky)
    with pytest.raises(KeyboardInterrupt):
        generate.generate_exploration(tmp_path / "ds", "local/x", generate.ExplorationJob(seed=0), num_episodes=4)
    assert os.listdir(tmp_path) == []


def test_schema_errors_name_the_dataset_and_the_feature():
    features = {k: dict(v) for k, v in DEMONSTRATION_FEATURES.items()}
    del features["observation.force_torque"]
    with pytest.raises(DatasetSchemaError, match="dataset demo: missing feature 'observation.force_torque'"):
        validate_features("demo", features, "demonstration")
    features = {k: dict(v) for k, v in DEMONSTRATION_FEATURES.items()}
    features["observation.exploration"]["shape"] = (400, 3)
    with pytest.raises(
        DatasetSchemaError, match=r"'observation.exploration' has shape \(400, 3\), expected \(400, 6\)"
    ):
        validate_features("demo", features, "demonstration")
    features["observation.exploration"]["shape"] = (400, 6)
    features["action"]["dtype"] = "float64"
    with pytest.raises(DatasetSchemaError, match="'action' has dtype 'float64', expected 'float32'"):
        validate_features("demo", features, "demonstration")
    with pytest.raises(DatasetSchemaError, match="fps is 30, expected 10"):
        validate_features("demo", DEMONSTRATION_FEATURES, "demonstration", fps=30, expected_fps=10)


def test_nan_values_are_rejected(tmp_path):
    from gym_adaptive_wiping.sensor import FTSensorParams

    job = generate.DemonstrationJob(
        seed=0,
        sponges=("normal",),
        fps=10,
        episode_length_s=1.0,
        sensor=FTSensorParams(dropout_prob=0.5, dropout_mode="nan"),
    )
    root = tmp_path / "nan"
    generate.generate_demonstrations(root, "local/nan", job, num_episodes=1)
    with pytest.raises(DatasetSchemaError, match="'observation.force_torque' contains NaN"):
        validate_dataset(load(root), "demonstration")
    assert cli(["validate", "--root", str(root), "--kind", "demonstration"]) == 2


def test_validate_rejects_a_non_dataset_and_the_wrong_kind(tmp_path, capsys):
    assert cli(["validate", "--root", str(tmp_path), "--kind", "exploration"]) == 2
    assert "not a LeRobotDataset" in capsys.readouterr().err
    assert cli(["validate", "--root", str(SHIPPED / "demos_normal_10hz"), "--kind", "exploration"]) == 2
    # a demonstration is no exploration
    assert "unexpected feature 'contact_force' (not in the exploration schema" in capsys.readouterr().err


def test_robot_kind_checks_only_what_training_reads(capsys):
    """Data recorded on a robot carries other features (cameras, joints) and no simulator truth: allowed."""
    assert cli(["validate", "--root", str(SHIPPED / "demos_normal_10hz"), "--kind", "robot"]) == 0
    capsys.readouterr()
    assert cli(["validate", "--root", str(SHIPPED / "exploration_normal"), "--kind", "robot"]) == 2
    assert "missing feature 'observation.ft_history' (expected" in capsys.readouterr().err


@pytest.mark.slow
def test_full_exploration_set_regenerates_with_the_recorded_checksum(tmp_path):
    """The 1000-episode pre-training set is not shipped: it must regenerate identically from its seed."""
    recorded = (SHIPPED / "exploration_checksum.txt").read_text().split()[0]
    root = tmp_path / "expl"
    assert (
        cli(
            [
                "exploration",
                "--root",
                str(root),
                "--num-episodes",
                "1000",
                "--num-workers",
                "2",
                "--seed",
                "0",
                "--no-record-command",
            ]
        )
        == 0
    )
    from lerobot.datasets.lerobot_dataset import LeRobotDatasetMetadata

    from lerobot_adaptive_wiping.data.features import stats_checksum

    assert stats_checksum(LeRobotDatasetMetadata("local/x", root=root).stats) == recorded


def test_demos_over_a_json_list_of_custom_sponges(tmp_path):
    sponges = '[{"stiffness": 450, "friction": 0.6}, {"stiffness": 900, "friction": 1.4, "width": 0.09}]'
    root = tmp_path / "custom"
    assert cli(["demos", "--root", str(root), "--num-episodes", "2", "--sponges", sponges, "--num-workers", "1"]) == 0
    params = columns(load(root), ["sponge_params", "episode_index"])
    first = {int(e): params["sponge_params"][params["episode_index"] == e][0] for e in (0, 1)}
    assert first[0][0] == 450 and first[1][0] == 900 and abs(first[1][2] - 0.09) < 1e-6


def test_novel_training_sponges_avoid_the_presets_and_nest():
    from gym_adaptive_wiping import NAMED_SPONGES
    from gym_adaptive_wiping.sponges import NOVEL_RANGES, novel_sponges

    s24, s8 = novel_sponges(24), novel_sponges(8)
    assert [s.to_dict() for s in s24[:8]] == [s.to_dict() for s in s8]  # 8 / 16 / 24 demonstrations nest
    span = np.log(NOVEL_RANGES.stiffness[1] / NOVEL_RANGES.stiffness[0])
    for s in s24:
        assert NOVEL_RANGES.stiffness[0] <= s.stiffness <= NOVEL_RANGES.stiffness[1]
        for p in NAMED_SPONGES.values():
            d = np.linalg.norm(
                [np.log(s.stiffness / p.stiffness) / span, (s.friction - p.friction) / 2, (s.width - p.width) / 0.05]
            )
            assert d >= 0.15 - 1e-3, (s, p)
    ks = sorted(s.stiffness for s in s24)
    assert ks[0] < 300 and ks[-1] > 850  # they span the presets' stiffness range (380-1000)
    with pytest.raises(ValueError, match="positive integer"):
        novel_sponges(0)


def test_demos_over_novel_sponges_from_the_cli(tmp_path, capsys):
    root = tmp_path / "novel"
    args = ["demos", "--root", str(root), "--num-episodes", "2", "--sponges", "novel:3", "--num-workers", "1"]
    assert cli(args) == 0
    params = columns(load(root), ["sponge_params", "episode_index"])
    from gym_adaptive_wiping.sponges import novel_sponges

    assert params["sponge_params"][params["episode_index"] == 1][0][0] == pytest.approx(novel_sponges(3)[1].stiffness)
    assert cli(["demos", "--root", str(tmp_path / "x"), "--sponges", "novel:many"]) == 2
    assert "novel:N" in capsys.readouterr().err


def test_plot_draws_an_episode_and_names_a_missing_one(tmp_path, capsys):
    out = tmp_path / "ep.png"
    assert cli(["plot", "--root", str(SHIPPED / "demos_normal_10hz"), "--episode", "1", "--output", str(out)]) == 0
    assert out.stat().st_size > 20_000
    assert cli(["plot", "--root", str(SHIPPED / "demos_normal_10hz"), "--episode", "99", "--output", str(out)]) == 2
    assert "no episode 99 (it has 8 episodes)" in capsys.readouterr().err


def _rrd_chunks(path):
    """entity path -> {column name: values} of an .rrd file, static and temporal chunks merged."""
    import rerun as rr

    out: dict[str, dict[str, list]] = {}
    for chunk in rr.recording.load_recording(str(path)).chunks():
        batch = chunk.to_record_batch()
        cols = out.setdefault(chunk.entity_path, {})
        for name in batch.schema.names:
            cols.setdefault(name, []).extend(batch.column(name).to_pylist())
    return out


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_viz_logs_every_channel_named_with_the_dataset_values(tmp_path):
    root = SHIPPED / "demos_normal_10hz"
    out = tmp_path / "ep2.rrd"
    assert cli(["viz", "--root", str(root), "--episode", "2", "--save", str(out)]) == 0
    assert not list(tmp_path.glob("*.tmp"))  # written whole, then moved into place
    chunks = _rrd_chunks(out)
    names = {path: cols["SeriesLines:names"][0] for path, cols in chunks.items() if "SeriesLines:names" in cols}
    assert names["/force_torque/force"] == ["fx [N]", "fy [N]", "fz [N]"]
    assert names["/force_torque/torque"] == ["tx [N m]", "ty [N m]", "tz [N m]"]
    assert names["/normal_force"] == ["true contact force [N]", "target force [N]"]
    assert names["/action"] == ["x", "y", "dz"] and len(names["/exploration/force"]) == 3
    ds = load(root)
    table = ds.hf_dataset.with_format("numpy")
    rows = np.asarray(table["episode_index"]).reshape(-1) == 2
    logged = np.array(chunks["/force_torque/force"]["Scalars:scalars"])
    np.testing.assert_allclose(logged[:, 2], np.asarray(table["observation.force_torque"])[rows, 2], rtol=1e-6)
    assert len(chunks["/exploration/force"]["Scalars:scalars"]) == 400  # the exploratory action, 100 Hz
    assert cli(["viz", "--root", str(tmp_path / "missing"), "--save", str(out)]) == 2


@pytest.mark.filterwarnings("ignore::DeprecationWarning")
def test_lerobot_dataset_viz_reads_our_datasets(tmp_path):
    """LeRobot's own viewer (rerun) runs on a shipped dataset unchanged; it draws state and action."""
    import subprocess
    import sys

    tool = Path(sys.executable).parent / "lerobot-dataset-viz"
    out = subprocess.run(
        [str(tool), "--repo-id", "local/demos", "--root", str(SHIPPED / "demos_normal_10hz"), "--episode-index", "1",
         "--save", "1", "--output-dir", str(tmp_path), "--num-workers", "0"],
        capture_output=True, text=True, timeout=300, env={**os.environ, "HF_HUB_OFFLINE": "1"},
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-3000:]
    chunks = _rrd_chunks(tmp_path / "local_demos_episode_1.rrd")
    assert len(chunks["/state"]["Scalars:scalars"]) == 100 and len(chunks["/action"]["Scalars:scalars"]) == 100
