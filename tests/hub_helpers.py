"""Helpers of the offline Hub tests: run a command under the write-path stand-in (``hub_mock/``), and lay a pushed
folder out as huggingface_hub's local cache so that reads by repo id work with ``HF_HUB_OFFLINE=1``."""

import json
import os
import shutil
from pathlib import Path

HUB_MOCK = Path(__file__).parent / "hub_mock"


def hub_env(hub: Path, **extra) -> dict:
    """The environment of a subprocess whose Hub writes land in ``hub`` (see ``hub_mock/sitecustomize.py``)."""
    return {
        **os.environ,
        "FAKE_HUB_DIR": str(hub),
        "PYTHONPATH": os.pathsep.join([str(HUB_MOCK), os.environ.get("PYTHONPATH", "")]),
        "HF_HUB_OFFLINE": "1",
        **extra,
    }


def hub_calls(hub: Path) -> list[dict]:
    return [json.loads(line) for line in (hub / "calls.jsonl").read_text().splitlines()]


def as_hub_cache(pushed: Path, hf_home: Path, repo_id: str, repo_type: str = "model") -> None:
    """Lay a pushed folder out as huggingface_hub's cache: <type>s--<owner>--<name>/snapshots/<sha> + refs/main
    (replacing an earlier copy: a later push of the same repo wins)."""
    sha = "0" * 40
    base = hf_home / "hub" / f"{repo_type}s--{repo_id.replace('/', '--')}"
    shutil.rmtree(base, ignore_errors=True)
    shutil.copytree(pushed, base / "snapshots" / sha, ignore=shutil.ignore_patterns("checkpoints"))
    (base / "refs").mkdir(parents=True)
    (base / "refs" / "main").write_text(sha)


def sync_pushed_models(hub: Path, hf_home: Path) -> list[str]:
    """Every model repo pushed into ``hub`` so far, made readable by repo id under ``hf_home``."""
    ids = []
    for config in sorted((hub / "models").glob("*/*/config.json")):
        repo_id = f"{config.parent.parent.name}/{config.parent.name}"
        as_hub_cache(config.parent, hf_home, repo_id)
        ids.append(repo_id)
    return ids
