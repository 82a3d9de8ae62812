"""The UR5e sponge-wiping gymnasium environment."""

from __future__ import annotations

import json
import logging
import math
import os
from collections import deque
from pathlib import Path

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from .config import WipingEnvParams, default_config
from .controller import desired_rotation
from .overlay import draw_force_strip
from .sensor import get_sensor
from .simulation import (
    EXPLORATION_SAMPLES,
    WALL_SEED_Q,
    PhysicsError,
    Samples,
    WipingSimulation,
)
from .sponges import SpongeParams, get_sponge, sponge_ranges
from .surfaces import SurfaceSpec, get_surface

logger = logging.getLogger(__name__)
NEW_ROLLOUT_OPTION = "lerobot_new_rollout"  # what lerobot-eval passes at a genuine episode start


class WipingEnv(gym.Env):
    """UR5e wiping a surface with a soft sponge at the right force.

    ## Description
    A MuJoCo UR5e (Menagerie model) carries a 6-axis force-torque sensor and a soft sponge (a box with soft
    contact and a rigid backing plate that bottoms out at 30 mm compression). At every reset the robot first
    performs the paper's exploratory action on a flat pad of known height (press 1 cm/s for 2 s, slide
    +-5 cm/s for 1 s each, FT recorded at 100 Hz: a (400, 6) trajectory that depends on the sponge only),
    then starts 4 cm above the nominal wiping surface with the FT tared in free space. The policy moves the
    sponge in the surface plane and presses along its normal; the real surface may be lower, higher,
    tilted or vertical (a wall), which the policy must find by touch.

    ## Action Space
    ``Box(3,)`` float32 in the task frame (origin at the nominal wiping area, z along the nominal outward
    normal): ``[x, y, dz]`` with the planar target ``x, y`` in metres (``|x|, |y| <= workspace_xy``) and the
    normal increment ``dz`` of the commanded position for this step (``|dz| <= max_normal_speed /
    control_hz``; negative presses). Targets are interpolated over the control period and low-pass filtered;
    the tool is held normal to the real surface. NaN, a wrong shape or a value out of range raises
    ``ValueError``.

    ## Observation Space
    ``Dict`` of float32 arrays (lerobot-eval passes them on as ``observation.<key>``; ``agent_pos`` becomes
    ``observation.state``):

    * ``agent_pos`` (3,): TCP position in the task frame, metres.
    * ``force_torque`` (6,): tared wrench of the flange on the tool (Fx, Fy, Fz in N; Tx, Ty, Tz in N m), mean
      of the last 10 ms, in the task frame (``task_frame_ft=True``) or the base frame: pressing reads
      negative Fz on any surface, as in the paper.
    * ``exploration`` (400, 6): this episode's exploratory FT trajectory, base frame.

    All FT readings pass through the ``sensor`` model (``ideal``, ``deployment`` with noise, calibration
    error and an internal filter, or faults: bias, drift, dropouts, spikes; ``ft_latency_steps`` delays
    the observation).

    ## Rewards
    Per step, in [0, 1]: the share of the step's 100 Hz samples in contact (normal force above
    ``contact_threshold``) times ``exp(-0.5 ((F - F_ref) / (reward_tolerance F_ref))^2)``, with F the mean
    contact normal force of the step and F_ref the reference force (``reference_force``, or the true contact
    force at the end of the exploratory press: the 20 mm compression force of this sponge, which the
    simulated demonstrator targets).

    ## Episode End
    Truncation after ``episode_length_s``. Termination when the physics becomes invalid (NaN state,
    instability, tunnelling; ``info["physics_error"]`` says why) or the normal force exceeds
    ``safety_force_limit`` (``info["safety_stop"]``). The final ``info`` holds ``is_success`` (mean force
    within ``success_band`` of the reference and contact on at least ``success_min_contact`` of the samples
    after ``metrics_start_s``), ``contact_ratio``, ``normal_force_mean``, ``normal_force_std``,
    ``normal_force_max`` (over the whole episode), ``force_ratio``, ``reference_force``, ``bottom_out_ratio``;
    with ``metrics_path`` set, the same goes to one JSON line per episode.

    ## Arguments
    Every field of :class:`WipingEnvParams` (see ``default_config()``), as keyword arguments or as
    ``params=``; ``render_mode`` is ``None`` or ``"rgb_array"``. Per-episode ``reset(options=...)`` accepts
    ``sponge`` and ``surface`` overrides.

    ## Rendering
    ``rgb_array`` frames follow the TCP from a camera that shows sponge and surface (shadows off: fast on
    CPU). With ``render_force_overlay`` (default) a strip along the bottom plots, over the episode's time
    axis, the true contact normal force (orange, 100 Hz), the FT reading the policy sees (-Fz in the task
    frame, blue, per control step), the reference (white) and the success band (green); full scale is twice
    the reference.
    """

    metadata = {"render_modes": ["rgb_array"], "render_fps": 10}

    def __init__(self, render_mode: str | None = None, params: WipingEnvParams | None = None, **kwargs):
        if render_mode not in (None, "rgb_array"):
            raise ValueError(f"render_mode must be None or 'rgb_array', got {render_mode!r}")
        self.params = (params or default_config()).updated(**kwargs) if kwargs else (params or default_config())
        p = self.params
        self.render_mode = render_mode
        self.metadata = {**self.metadata, "render_fps": max(1, int(round(p.control_hz)))}
        self._random_sponge = p.sponge == "random"
        self._sponge_ranges = sponge_ranges(p.sponge_ranges)
        self._default_sponge = None if self._random_sponge else get_sponge(p.sponge)
        self._default_surface = get_surface(p.surface)
        self.sensor_params = get_sensor(p.sensor)
        self.sim = WipingSimulation(
            reference_filter_hz=p.reference_filter_hz, visual=render_mode is not None, sensor=self.sensor_params
        )
        self._max_episode_steps = p.max_episode_steps  # lerobot-eval reads this through env.call
        self._n_sub = p.physics_steps_per_control
        w, dz = p.workspace_xy, p.max_dz
        self._action_low = np.array([-w, -w, -dz], dtype=np.float32)
        self._action_high = np.array([w, w, dz], dtype=np.float32)
        self.action_space = spaces.Box(self._action_low, self._action_high, dtype=np.float32)
        self.observation_space = spaces.Dict(
            {
                "agent_pos": spaces.Box(-np.inf, np.inf, (3,), np.float32),
                "force_torque": spaces.Box(-np.inf, np.inf, (6,), np.float32),
                "exploration": spaces.Box(-np.inf, np.inf, (EXPLORATION_SAMPLES, 6), np.float32),
            }
        )
        self._renderer = None
        self.sponge: SpongeParams | None = None
        self.surface: SurfaceSpec | None = None
        self.task = "wipe"  # lerobot-eval looks for task and task_description on every sub-env
        self.task_description = ""
        self._episode_active = False

    # ---- frames ------------------------------------------------------------------------------------
    def _to_world(self, p_task: np.ndarray) -> np.ndarray:
        return self._origin + self._rot @ p_task

    def _to_task(self, p_world: np.ndarray) -> np.ndarray:
        return self._rot.T @ (p_world - self._origin)

    def _wrench_task(self, wrench_world: np.ndarray) -> np.ndarray:
        out = np.empty(6)
        out[:3] = self._rot.T @ wrench_world[:3]
        out[3:] = self._rot.T @ wrench_world[3:]
        return out

    # ---- gym API -------------------------------------------------------------------------------------
    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        options = dict(options or {})
        counted = bool(options.pop(NEW_ROLLOUT_OPTION, False)) or seed is not None
        unknown = set(options) - {"sponge", "surface"}
        if unknown:
            raise ValueError(f"unknown reset option(s) {sorted(unknown)}; expected 'sponge', 'surface'")
        if "sponge" in options:
            self.sponge = (
                self._sponge_ranges.sample(self.np_random)
                if options["sponge"] == "random"
                else get_sponge(options["sponge"])
            )
        elif self._random_sponge:
            self.sponge = self._sponge_ranges.sample(self.np_random)
        else:
            self.sponge = self._default_sponge
        self.surface = get_surface(options["surface"]) if "surface" in options else self._default_surface
        p = self.params
        sim = self.sim
        sim.set_surface(self.surface)
        sim.sensor.reset(np.random.default_rng(int(self.np_random.integers(2**63))))
        self.exploration = sim.explore(self.sponge)
        self.reference = float(p.reference_force) if p.reference_force else sim.true_press_force

        self._origin = self.surface.task_origin
        self._rot = self.surface.task_rotation
        self.z_cmd = float(p.start_height)
        self.xy_cmd = np.array(p.start_xy, dtype=float)
        start = self._to_world(np.array([*self.xy_cmd, self.z_cmd]))
        normal_world = self._rot @ self.surface.normal_task
        tool_rot = desired_rotation(normal_world, self._rot[:, 0])
        seed_q = sim.index.home_q if self.surface.family == "table" else WALL_SEED_Q
        sim.place(start, tool_rot, seed_q)

        self._step = 0
        self._counted = counted
        self._episode_active = True
        self._log = {"normal": [], "time": [], "bottom": [], "sensor": [], "sensor_time": []}
        self._last_wrench_world = np.zeros(6)
        self._ft_history = deque([np.zeros(6)] * (p.ft_latency_steps + 1), maxlen=p.ft_latency_steps + 1)
        self.task = f"wipe-{self.surface.name}"
        self.task_description = f"wipe the {self.surface.name} surface with the {self.sponge.name} sponge"
        return self._observation(), {"reference_force": self.reference, "sponge": self.sponge.to_dict()}

    def _check_action(self, action) -> np.ndarray:
        a = np.asarray(action, dtype=np.float64)
        if a.shape != (3,):
            raise ValueError(f"action must have shape (3,) = [x, y, dz] in the task frame, got shape {a.shape}")
        if not np.isfinite(a).all():
            raise ValueError(f"action must be finite, got {a.tolist()}")
        tol = 1e-6
        bad = (a < self._action_low - tol) | (a > self._action_high + tol)
        if bad.any():
            names = ["x", "y", "dz"]
            i = int(np.flatnonzero(bad)[0])
            raise ValueError(
                f"action.{names[i]}={a[i]:.6g} is outside [{self._action_low[i]:.6g}, {self._action_high[i]:.6g}] "
                f"(workspace_xy={self.params.workspace_xy} m, max_normal_speed/control_hz={self.params.max_dz:.6g} m)"
            )
        return np.clip(a, self._action_low, self._action_high)

    def step(self, action):
        if not self._episode_active:
            raise RuntimeError("step() called before reset() or after the episode ended; call reset()")
        a = self._check_action(action)
        p = self.params
        lo, hi = p.z_limits
        self.z_cmd = float(np.clip(self.z_cmd + a[2], lo, hi))
        self.xy_cmd = a[:2]
        target = self._to_world(np.array([a[0], a[1], self.z_cmd]))
        sim = self.sim
        start = sim.ref_pos.copy()
        frac = (np.arange(1, self._n_sub + 1) / self._n_sub)[:, None]
        info: dict = {"physics_error": "", "safety_stop": False}
        try:
            samples = sim.track(start + frac * (target - start)[None])
        except PhysicsError as exc:
            logger.warning("episode ended: %s", exc)
            info["physics_error"] = str(exc)
            samples = None
        self._step += 1
        t_end = self._step / p.control_hz
        if samples is not None:
            self._record(samples, t_end)
        if self.render_mode is not None:  # only the force strip of rendered frames reads it
            self._log["sensor"].append(-float(self._wrench_task(self._ft_history[0])[2]))  # pressing, as observed
            self._log["sensor_time"].append(t_end)
        normal = samples.normal_force if samples is not None else np.zeros(1)
        in_contact = normal > p.contact_threshold
        mean_force = float(normal.mean())
        force_term = math.exp(-0.5 * ((mean_force - self.reference) / (p.reward_tolerance * self.reference)) ** 2)
        reward = float(in_contact.mean() * force_term) if samples is not None else 0.0
        if samples is not None and normal.max() > p.safety_force_limit:
            info["safety_stop"] = True
        terminated = bool(info["physics_error"]) or info["safety_stop"]
        truncated = self._step >= self._max_episode_steps and not terminated
        info.update(
            contact=bool(in_contact.mean() > 0.5),
            normal_force=mean_force,
            force_torque_base=self._last_wrench_world.astype(np.float32),
            bottom_out=bool(samples is not None and samples.bottom_out.any()),
            is_success=False,
        )
        if terminated or truncated:
            info.update(self._episode_metrics())
            self._episode_active = False
            self._write_metrics(info)
        return self._observation(), reward, terminated, truncated, info

    def _record(self, samples: Samples, t_end: float) -> None:
        n = len(samples.normal_force)
        times = t_end - (np.arange(n)[::-1]) / 100.0
        self._log["normal"].append(samples.normal_force)
        self._log["time"].append(times)
        self._log["bottom"].append(samples.bottom_out)
        self._last_wrench_world = samples.wrench[-1].copy()
        self._ft_history.append(self._last_wrench_world)

    def _episode_metrics(self) -> dict:
        p = self.params
        if not self._log["normal"]:
            normal = np.zeros(0)
            bottom = np.zeros(0, dtype=bool)
        else:
            t = np.concatenate(self._log["time"])
            keep = t > p.metrics_start_s - 1e-9
            normal = np.concatenate(self._log["normal"])[keep]
            bottom = np.concatenate(self._log["bottom"])[keep]
        # the peak is over the whole episode, approach included (also when a stop came before metrics_start_s)
        peak = float(np.concatenate(self._log["normal"]).max()) if self._log["normal"] else 0.0
        if len(normal) == 0:
            contact, mean, std, bottom_ratio = 0.0, 0.0, 0.0, 0.0
        else:
            contact = float((normal > p.contact_threshold).mean())
            mean, std = float(normal.mean()), float(normal.std())
            bottom_ratio = float(bottom.mean())
        ratio = mean / self.reference
        return {
            "is_success": bool(contact >= p.success_min_contact and abs(ratio - 1.0) <= p.success_band),
            "contact_ratio": contact,
            "normal_force_mean": mean,
            "normal_force_std": std,
            "normal_force_max": peak,
            "force_ratio": ratio,
            "reference_force": self.reference,
            "bottom_out_ratio": bottom_ratio,
            "episode_steps": self._step,
        }

    def _write_metrics(self, info: dict) -> None:
        path = self.params.metrics_path
        if not path or not self._counted:
            return
        record = {
            "sponge": self.sponge.to_dict(),
            "surface": {
                "family": self.surface.family,
                "height_offset": self.surface.height_offset,
                "tilt_deg": self.surface.tilt_deg,
                "name": self.surface.name,
            },
            "control_hz": self.params.control_hz,
            **{
                k: info[k]
                for k in (
                    "is_success",
                    "contact_ratio",
                    "normal_force_mean",
                    "normal_force_std",
                    "normal_force_max",
                    "force_ratio",
                    "reference_force",
                    "bottom_out_ratio",
                    "episode_steps",
                    "physics_error",
                    "safety_stop",
                )
            },
        }
        Path(path).parent.mkdir(parents=True, exist_ok=True)
        with open(path, "a") as f:  # one short line per write: appends from parallel envs stay whole lines
            f.write(json.dumps(record) + "\n")
            f.flush()
            os.fsync(f.fileno())

    def _observation(self) -> dict:
        w = self._ft_history[0]  # the reading ft_latency_steps control steps ago
        ft = self._wrench_task(w) if self.params.task_frame_ft else w
        return {
            "agent_pos": self._to_task(self.sim.tcp_world).astype(np.float32),
            "force_torque": ft.astype(np.float32),
            "exploration": self.exploration.copy(),
        }

    # ---- rendering -----------------------------------------------------------------------------------
    def render(self):
        if self.render_mode != "rgb_array":
            return None
        import mujoco

        if self._renderer is None:
            p = self.params
            self._renderer = mujoco.Renderer(self.sim.model, height=p.render_height, width=p.render_width)
            self._renderer.scene.flags[mujoco.mjtRndFlag.mjRND_SHADOW] = 0
            self._camera = mujoco.MjvCamera()
            self._scene_option = mujoco.MjvOption()
            if self.sim.model_source == "vendored-meshfree":
                self._scene_option.geomgroup[3] = 1  # show the collision capsules when no meshes exist
        cam = self._camera
        cam.lookat[:] = self.sim.tcp_world
        cam.distance = 0.9
        cam.azimuth = 135.0 if self.surface is None or self.surface.family == "table" else 165.0
        cam.elevation = -25.0
        self._renderer.update_scene(self.sim.data, camera=cam, scene_option=self._scene_option)
        frame = self._renderer.render().copy()
        if not self.params.render_force_overlay or self.sponge is None:
            return frame
        log = self._log
        return draw_force_strip(
            frame,
            contact_t=np.concatenate(log["time"]) if log["time"] else np.zeros(0),
            contact_force=np.concatenate(log["normal"]) if log["normal"] else np.zeros(0),
            sensor_t=np.asarray(log["sensor_time"]),
            sensor_force=np.asarray(log["sensor"]),
            reference=self.reference,
            duration=self.params.episode_length_s,
            band=self.params.success_band,
        )

    def close(self):
        if self._renderer is not None:
            self._renderer.close()
            self._renderer = None
        super().close()
