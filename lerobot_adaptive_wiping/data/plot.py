"""Plot one episode of one of our datasets: FT channels, contact force and TCP height over time (Fig. 5/6 style)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .features import ACTION, OBS_FT, OBS_STATE


def episode_columns(dataset, episode: int) -> dict[str, np.ndarray]:
    """Every column of episode ``episode`` of a loaded ``LeRobotDataset``, as arrays (rows in frame order)."""
    table = dataset.hf_dataset.with_format("numpy")
    episodes = np.asarray(table["episode_index"]).reshape(-1)
    if episode not in set(episodes.tolist()):
        raise ValueError(
            f"dataset {dataset.meta.repo_id}: no episode {episode} (it has {dataset.meta.total_episodes} episodes)"
        )
    rows = np.flatnonzero(episodes == episode)
    part = table.select(rows)
    return {name: np.asarray(part[name]) for name in part.column_names}


def pyplot():
    """matplotlib.pyplot on the headless Agg backend (every figure of the project is a file)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_figure(fig, path: str | Path, dpi: int) -> Path:
    """Lay out, write (creating the folder) and close ``fig``; returns the path."""
    path = Path(path)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=dpi)
    pyplot().close(fig)
    return path


def plot_episode(dataset, episode: int, output: str | Path) -> Path:
    """Draw episode ``episode`` of a loaded ``LeRobotDataset`` to ``output`` (PNG); returns the path."""
    plt = pyplot()
    cols = episode_columns(dataset, episode)
    t, ft, state = cols["timestamp"].reshape(-1), cols[OBS_FT], cols[OBS_STATE]
    has_contact = "contact_force" in dataset.meta.features
    fig, axes = plt.subplots(3, 1, figsize=(8, 7), sharex=True)
    for i, name in enumerate(("Fx", "Fy", "Fz")):
        axes[0].plot(t, ft[:, i], label=name)
    axes[0].set_ylabel("force [N] (task frame)")
    axes[0].legend(fontsize=8)
    for i, name in enumerate(("Tx", "Ty", "Tz")):
        axes[1].plot(t, ft[:, 3 + i], label=name)
    if has_contact:
        ax = axes[1].twinx()
        ax.plot(t, cols["contact_force"].reshape(len(t), -1)[:, 0], "k--", label="true contact force")
        ax.set_ylabel("contact normal force [N]")
        ax.legend(fontsize=8, loc="upper right")
    axes[1].set_ylabel("torque [N m]")
    axes[1].legend(fontsize=8, loc="upper left")
    axes[2].plot(t, 1000 * state[:, 2], label="TCP z")
    if ACTION in dataset.meta.features and dataset.meta.features[ACTION]["names"][-1] == "dz":
        axes[2].step(t, 1000 * cols[ACTION][:, 2], where="post", label="action dz")
    axes[2].set_ylabel("height [mm]")
    axes[2].set_xlabel("time [s]")
    axes[2].legend(fontsize=8)
    fig.suptitle(f"{Path(dataset.root).name} ({dataset.meta.repo_id}), episode {episode}", fontsize=10)
    return save_figure(fig, output, dpi=110)
