"""Docs stay true: the README's examples run (the tour in quick mode: tiny schedules, short episodes)."""

import json
import os
import re
import shutil
import subprocess
import sys

import pytest
from policy_helpers import REPO

README = (REPO / "README.md").read_text()
BIN = REPO / ".venv" / "bin"


def _blocks(lang: str, after: str) -> list[str]:
    section = README[README.index(after) :]
    return re.findall(rf"```{lang}\n(.*?)```", section, flags=re.S)


def _commands(block: str) -> list[str]:
    """Shell commands of a block: comments dropped, backslash continuations joined."""
    out, current = [], ""
    for line in block.splitlines():
        if line.strip().startswith("#") or not line.strip():
            continue
        current += line.rstrip("\\").strip() + " "
        if not line.endswith("\\"):
            out.append(current.strip())
            current = ""
    return out


def _quick(cmd: str) -> str:
    """The tour in quick mode: small schedules and short episodes, same commands."""
    cmd = cmd.replace("--num-episodes 1000", "--num-episodes 6").replace("--num-episodes 24", "--num-episodes 2")
    if cmd.startswith("lerobot-train"):
        cmd += " --steps=10 --save_freq=10 --batch_size=4 --log_freq=5"
    if cmd.startswith("lerobot-eval"):
        cmd = cmd.replace("--eval.n_episodes=2", "--eval.n_episodes=1") + " --env.episode_length_s=2.0"
    return cmd


def test_first_use_python_example_runs():
    (code,) = _blocks("python", "## First use")[:1]
    out = subprocess.run(
        [sys.executable, "-c", code], env={**os.environ, "MUJOCO_GL": "egl", "HF_HUB_OFFLINE": "1"},
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert out.returncode == 0, out.stderr[-2000:]
    contact, force, ratio = (float(v) for v in out.stdout.split()[-3:])
    assert contact > 0.9 and force > 5 and 0.8 < ratio < 1.2  # the demonstrator wipes at the reference


def test_scenario_file_example_parses(tmp_path):
    from lerobot_adaptive_wiping.experiments.scenarios import load_scenarios

    (yaml_text,) = _blocks("yaml", "## Experiments")[:1]
    path = tmp_path / "example.yaml"
    path.write_text(yaml_text)
    names = [s.name for s in load_scenarios(path)]
    assert names[:2] == ["normal/table-0.02m+0deg", "normal/wall"] and "noisy sensor | s2f1/high" in names


@pytest.mark.slow
def test_the_tour_runs_in_quick_mode(tmp_path):
    (block,) = _blocks("bash", "## A 5-minute tour")[:1]
    commands = [c for c in _commands(block) if not c.startswith(("make venv", "export "))]
    assert [c.split()[0] for c in commands] == [
        "adaptive-wiping-data", "lerobot-train", "lerobot-train", "lerobot-eval", "adaptive-wiping-bench",
        "adaptive-wiping-bench",
    ]  # fmt: skip
    for folder in ("configs", "datasets"):
        shutil.copytree(REPO / folder, tmp_path / folder)
    (tmp_path / "configs" / "scenarios" / "paper_40.json").write_text(  # quick mode: 2 short scenarios
        json.dumps({"defaults": {"env": {"sensor": "deployment", "episode_length_s": 2.0}},
                    "scenarios": [{"sponges": ["normal"], "surfaces": ["high", "wall"]}]})
    )  # fmt: skip
    env = {**os.environ, "HF_HUB_OFFLINE": "1", "MUJOCO_GL": "egl", "PATH": f"{BIN}{os.pathsep}{os.environ['PATH']}"}

    def run(cmd: str, env: dict) -> None:
        out = subprocess.run(_quick(cmd), shell=True, cwd=tmp_path, env=env, capture_output=True, text=True,
                             timeout=600)  # fmt: skip
        assert out.returncode == 0, f"{cmd}\n{out.stderr[-3000:]}"

    for cmd in commands:
        run(cmd, env)
    assert len((tmp_path / "outputs" / "eval" / "metrics.jsonl").read_text().splitlines()) == 1
    assert (tmp_path / "outputs" / "eval" / "videos" / "adaptive_wiping_0" / "eval_episode_0.mp4").stat().st_size > 0
    report = (tmp_path / "outputs" / "report" / "REPORT.md").read_text()
    assert "| normal | Ours |" in report and "Table III" in report  # the high table and the wall

    # "Seeing what happens", on the tour's outputs
    (block,) = _blocks("bash", "## Seeing what happens")[:1]
    for cmd in _commands(block):
        run(cmd, env)
    made = ["figures/demo_ep2.png", "figures/normal_high.png", "viz/demo_ep2.rrd", "viz/local_demos_episode_2.rrd"]
    for name in made:
        assert (tmp_path / "outputs" / name).stat().st_size > 1000, name

    # The Hub block as written, <user> = me, writes stopped at the HTTP boundary; reads by repo id from the cache
    from hub_helpers import hub_env, sync_pushed_models

    (block,) = _blocks("bash", "## Datasets and checkpoints on the Hugging Face Hub")[:1]
    hub, hf_home = tmp_path / "hub", tmp_path / "hf_home"
    hub.mkdir()
    henv = hub_env(hub, MUJOCO_GL="egl", HF_HOME=str(hf_home), PATH=env["PATH"])
    hub_commands = [c.replace("<user>", "me") for c in _commands(block) if not c.startswith("hf auth")]
    assert [c.split()[0] for c in hub_commands] == [
        "adaptive-wiping-data", "adaptive-wiping-data", "lerobot-train", "lerobot-train", "lerobot-eval",
    ]  # fmt: skip
    for cmd in hub_commands:
        run(cmd, henv)
        sync_pushed_models(hub, hf_home)
    assert (hub / "datasets" / "me" / "adaptive_wiping_demos_novel24_10hz" / "meta" / "info.json").is_file()
    policy = hub / "models" / "me" / "adaptive_wiping_policy"
    config = json.loads((policy / "config.json").read_text())
    assert config["sponge_encoder_path"] == "me/adaptive_wiping_sponge_vae"  # referenced by Hub id
    card = (policy / "README.md").read_text()
    assert "me/adaptive_wiping_demos_novel24_10hz" in card and "Measured in simulation" in card
    info = json.loads((tmp_path / "outputs" / "hub_eval" / "eval_info.json").read_text())
    assert info["overall"]["n_episodes"] == 1


def test_configuration_reference_in_the_readme_is_current():
    out = subprocess.run(
        [sys.executable, str(REPO / "scripts" / "config_reference.py"), "--check"],
        capture_output=True, text=True, timeout=120, env={**os.environ, "HF_HUB_OFFLINE": "1"},
    )  # fmt: skip
    assert out.returncode == 0, out.stderr
