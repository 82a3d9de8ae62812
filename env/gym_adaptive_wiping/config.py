"""Environment parameters: ``default_config()`` returns them, one comment per key."""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from .scene import TIMESTEP


@dataclass(frozen=True)
class WipingEnvParams:
    sponge: object = "normal"  # a name from NAMED_SPONGES, a parameter dict, or "random" (domain randomisation)
    surface: object = "inclined"  # a name from NAMED_SURFACES or a parameter dict (family, height_offset, tilt_deg)
    control_hz: float = 10.0  # policy rate; 500 / control_hz must be a whole number of physics steps
    episode_length_s: float = 10.0  # as the paper's demonstrations
    start_height: float = 0.04  # TCP start, metres above the nominal surface plane (1 cm above the high table)
    start_xy: tuple = (0.0, 0.0)  # TCP start in the task plane, metres
    workspace_xy: float = 0.15  # |x|, |y| bound of the planar target, metres
    z_limits: tuple = (-0.08, 0.08)  # the commanded task-frame z is clamped to this range, metres
    max_normal_speed: float = 0.05  # |dz| per step is bounded by max_normal_speed / control_hz, m/s
    reference_filter_hz: float = 2.0  # cutoff of the Bessel filter on motion references (no force spikes)
    sensor: object = "ideal"  # FT sensor model: "ideal" (pre-training), "deployment" (realistic) or a parameter dict
    ft_latency_steps: int = 0  # the FT observation is this many control steps old (sensor/bus latency)
    sponge_ranges: str = "scene"  # domain-randomisation ranges for sponge="random": "scene" or "paper"
    contact_threshold: float = 1.0  # normal force above which the sponge counts as pressing, N
    metrics_start_s: float = 2.0  # episode metrics ignore the approach before this time, s
    reward_tolerance: float = 0.25  # relative width of the force term of the reward
    success_band: float = 0.2  # success: mean force within +-band of the reference ...
    success_min_contact: float = 0.9  # ... and at least this share of samples in contact
    safety_force_limit: float = 150.0  # a normal force above this ends the episode (the robot's safety stop), N
    reference_force: float | None = None  # reference for reward/metrics, N; None: the exploration's 20 mm force
    metrics_path: str | None = None  # append one JSON line per finished episode here (lerobot-eval drops info)
    render_width: int = 320  # rgb_array size, pixels
    render_height: int = 240
    render_force_overlay: bool = True  # draw contact force and FT reading vs the reference along rendered frames
    task_frame_ft: bool = True  # FT observation in the task frame (True) or the robot base frame (False)

    def __post_init__(self) -> None:
        if not isinstance(self.control_hz, (int, float)) or not self.control_hz > 0:
            raise ValueError(f"control_hz must be a positive number, got {self.control_hz!r}")
        n = 1.0 / (self.control_hz * TIMESTEP)
        if abs(n - round(n)) > 1e-9 or round(n) % 5:
            raise ValueError(
                f"control_hz={self.control_hz} must divide the 500 Hz physics into a multiple of 5 steps "
                "(one 100 Hz FT sample); e.g. 2.5, 5, 10, 20, 25, 50, 100"
            )
        steps = self.episode_length_s * self.control_hz
        if not self.episode_length_s > 0 or abs(steps - round(steps)) > 1e-9:
            raise ValueError(
                f"episode_length_s={self.episode_length_s} must be positive and a whole number of control steps"
            )
        for name in (
            "start_height",
            "workspace_xy",
            "max_normal_speed",
            "reference_filter_hz",
            "contact_threshold",
            "reward_tolerance",
            "safety_force_limit",
        ):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        if len(self.start_xy) != 2 or max(abs(v) for v in self.start_xy) > self.workspace_xy:
            raise ValueError(
                f"start_xy must be 2 numbers within +-workspace_xy={self.workspace_xy}, got {self.start_xy}"
            )
        if len(self.z_limits) != 2 or not self.z_limits[0] < self.start_height <= self.z_limits[1]:
            raise ValueError(
                f"z_limits must be (low, high) around start_height={self.start_height}, got {self.z_limits}"
            )
        if not isinstance(self.ft_latency_steps, int) or not 0 <= self.ft_latency_steps <= 10:
            raise ValueError(f"ft_latency_steps must be an integer in [0, 10], got {self.ft_latency_steps!r}")
        if self.reference_force is not None and not self.reference_force > 0:
            raise ValueError(f"reference_force must be positive or None, got {self.reference_force}")
        if self.render_width < 16 or self.render_height < 16:
            raise ValueError(f"render size must be at least 16x16, got {self.render_width}x{self.render_height}")
        for name in ("render_force_overlay", "task_frame_ft"):
            if not isinstance(getattr(self, name), bool):
                raise ValueError(f"{name} must be True or False, got {getattr(self, name)!r}")

    @property
    def physics_steps_per_control(self) -> int:
        return int(round(1.0 / (self.control_hz * TIMESTEP)))

    @property
    def max_episode_steps(self) -> int:
        return int(round(self.episode_length_s * self.control_hz))

    @property
    def max_dz(self) -> float:
        return self.max_normal_speed / self.control_hz

    def updated(self, **changes) -> WipingEnvParams:
        known = {f.name for f in fields(self)}
        unknown = set(changes) - known
        if unknown:
            raise TypeError(f"unknown env parameter(s) {sorted(unknown)}; expected from {sorted(known)}")
        return replace(self, **changes)


def default_config() -> WipingEnvParams:
    """The default wiping environment parameters (see the comment on each field)."""
    return WipingEnvParams()
