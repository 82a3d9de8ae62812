"""One episode of our datasets in rerun, every channel named.

``lerobot-dataset-viz`` reads our datasets too, but it draws only ``action`` and ``observation.state``; the
force-torque channels, the true contact force against the demonstrator's target and the exploratory FT
trajectory (what the sponge encoder sees) are what a wiping episode is about, so this view logs them all, with
the channel names from the dataset's ``meta/info.json``.
"""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

import numpy as np

from .features import ACTION, EXPLORATION_FPS, OBS_EXPLORATION, OBS_FT, OBS_STATE
from .plot import episode_columns

TIMELINE = "time"  # episode time, s
EXPLORATION_TIMELINE = "exploration_time"  # time within the exploratory action, s (EXPLORATION_FPS samples)


def _names(dataset, key: str, dim: int) -> list[str]:
    names = dataset.meta.features[key].get("names")
    if isinstance(names, list) and len(names) == dim:
        return [str(n) for n in names]
    return [f"{key}_{i}" for i in range(dim)]


def episode_series(dataset, episode: int) -> tuple[np.ndarray, dict[str, tuple[str, list[str], np.ndarray]]]:
    """What one episode logs: its frame times (s) and entity path -> (timeline, series names, values (n, k))."""
    cols = episode_columns(dataset, episode)
    t = cols["timestamp"].reshape(-1).astype(float)
    series: dict[str, tuple[str, list[str], np.ndarray]] = {}
    ft_names = _names(dataset, OBS_FT, 6)
    series["force_torque/force"] = (TIMELINE, [f"{n} [N]" for n in ft_names[:3]], cols[OBS_FT][:, :3])
    series["force_torque/torque"] = (TIMELINE, [f"{n} [N m]" for n in ft_names[3:]], cols[OBS_FT][:, 3:])
    if "contact_force" in cols:
        values, names = [cols["contact_force"].reshape(len(t), -1)[:, :1]], ["true contact force [N]"]
        if "reference_force" in cols:
            values.append(cols["reference_force"].reshape(len(t), -1)[:, :1])
            names.append("target force [N]")
        series["normal_force"] = (TIMELINE, names, np.concatenate(values, axis=1))
    series["state"] = (TIMELINE, [f"tcp {n} [m]" for n in _names(dataset, OBS_STATE, 3)], cols[OBS_STATE])
    series["action"] = (TIMELINE, _names(dataset, ACTION, cols[ACTION].shape[1]), cols[ACTION])
    if OBS_EXPLORATION in cols:  # the same trajectory on every frame: log the first one on its own timeline
        expl = cols[OBS_EXPLORATION][0]
        series["exploration/force"] = (EXPLORATION_TIMELINE, [f"{n} [N]" for n in ft_names[:3]], expl[:, :3])
        series["exploration/torque"] = (EXPLORATION_TIMELINE, [f"{n} [N m]" for n in ft_names[3:]], expl[:, 3:])
    return t, series


def _blueprint(paths: list[str]):
    import rerun.blueprint as rrb

    return rrb.Blueprint(rrb.Grid(*[rrb.TimeSeriesView(origin=p, name=p) for p in paths]))


def visualize_episode(dataset, episode: int, save: str | Path | None = None) -> Path | None:
    """Log episode ``episode`` to rerun: into the ``.rrd`` file ``save`` (written whole, then moved into
    place), or to a spawned viewer when ``save`` is None. Returns the file written, if any."""
    import rerun as rr

    t, series = episode_series(dataset, episode)
    rec = rr.RecordingStream(f"adaptive_wiping/{dataset.meta.repo_id}/episode_{episode}")
    for path, (timeline, names, values) in series.items():
        times = t if timeline == TIMELINE else np.arange(len(values)) / EXPLORATION_FPS
        rec.log(path, rr.SeriesLines(names=names), static=True)
        rec.send_columns(
            path,
            indexes=[rr.TimeColumn(timeline, duration=times)],
            columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=np.float64)),
        )
    rec.send_blueprint(_blueprint(list(series)))
    if save is None:
        rec.spawn()
        return None
    save = Path(save)
    save.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(suffix=".rrd.tmp", dir=save.parent)
    os.close(fd)
    try:
        rec.save(tmp)  # flushes what was logged into the file
        rec.disconnect()
        os.replace(tmp, save)
    finally:
        if os.path.exists(tmp):
            os.unlink(tmp)
    return save
