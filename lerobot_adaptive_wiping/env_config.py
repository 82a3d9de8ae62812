"""The ``adaptive_wiping`` LeRobot env type: ``lerobot-eval --env.type=adaptive_wiping``."""

from __future__ import annotations

from dataclasses import dataclass, field

import gym_adaptive_wiping  # noqa: F401  (registers the gym ids, also in vector-env worker processes)
from gym_adaptive_wiping import REGISTERED_TASKS, get_sponge, get_surface
from gym_adaptive_wiping.sensor import get_sensor
from gym_adaptive_wiping.simulation import EXPLORATION_SAMPLES
from gym_adaptive_wiping.specs import parse_spec
from lerobot.configs import FeatureType, PolicyFeature
from lerobot.envs.configs import EnvConfig
from lerobot.utils.constants import ACTION, OBS_STATE

OBS_FORCE_TORQUE = "observation.force_torque"
OBS_EXPLORATION = "observation.exploration"


@EnvConfig.register_subclass("adaptive_wiping")
@dataclass
class AdaptiveWipingEnvConfig(EnvConfig):
    """UR5e sponge wiping in MuJoCo (see ``gym_adaptive_wiping.WipingEnv`` for the full documentation).

    Attributes:
        task: a registered id under ``gym_adaptive_wiping/`` (e.g. ``Wipe-v0``, ``WipeWall-v0``).
        fps: control rate in Hz (LeRobot's field is an integer); 500 / fps must be a multiple of 5.
        control_hz: a non-integer control rate that overrides ``fps``, e.g. the paper's 2.5 Hz
            (``--env.control_hz=2.5``); LeRobot parses ``--env.fps`` as an int, so 2.5 needs this field.
        sponge: a sponge name (``normal``, ``s1f1`` ... ``s3f3``), ``random``, or a JSON object of
            parameters (``{"stiffness": 500, "friction": 1.0, "width": 0.1}``); empty keeps the task's.
        surface: a surface name (``inclined``, ``low``, ``high``, ``sloped``, ``wall``) or a JSON object
            (``{"family": "table", "height_offset": -0.02, "tilt_deg": 3}``); empty keeps the task's.
        sensor: the FT sensor variant: ``deployment`` (default: evaluations run where the demonstrations
            were recorded), ``ideal`` (the pre-training simulation), or a JSON object of sensor parameters
            (faults: ``{"noise_std": 1.0, "bias": 5.0, "dropout_prob": 0.1}``).
        episode_length_s: episode duration in seconds.
        metrics_path: append one JSON line of episode metrics (contact, force mean/std/ratio) per
            evaluated episode to this file; lerobot-eval does not forward ``info``.
        render_mode: ``rgb_array`` so that lerobot-eval can write videos.
        render_width, render_height: video frame size.
        render_force_overlay: draw the contact force, the FT reading and the reference along the bottom of
            each video frame (``--env.render_force_overlay=false`` for the bare scene).
    """

    task: str | None = "Wipe-v0"
    fps: int = 10
    control_hz: float | None = None
    sponge: str = ""
    surface: str = ""
    sensor: str = "deployment"
    episode_length_s: float = 10.0
    metrics_path: str | None = None
    render_mode: str = "rgb_array"
    render_width: int = 320
    render_height: int = 240
    render_force_overlay: bool = True
    features: dict[str, PolicyFeature] = field(
        default_factory=lambda: {
            "agent_pos": PolicyFeature(type=FeatureType.STATE, shape=(3,)),
            "force_torque": PolicyFeature(type=FeatureType.STATE, shape=(6,)),
            "exploration": PolicyFeature(type=FeatureType.STATE, shape=(EXPLORATION_SAMPLES, 6)),
            ACTION: PolicyFeature(type=FeatureType.ACTION, shape=(3,)),
        }
    )
    features_map: dict[str, str] = field(
        default_factory=lambda: {
            "agent_pos": OBS_STATE,
            "force_torque": OBS_FORCE_TORQUE,
            "exploration": OBS_EXPLORATION,
            ACTION: ACTION,
        }
    )

    def __post_init__(self) -> None:
        if self.task not in REGISTERED_TASKS:
            raise ValueError(f"env.task={self.task!r} is not registered; expected one of {sorted(REGISTERED_TASKS)}")
        if self.sponge and self.sponge != "random":
            get_sponge(parse_spec(self.sponge, "env.sponge"))  # validate early, with the field in the message
        if self.surface:
            get_surface(parse_spec(self.surface, "env.surface"))
        get_sensor(parse_spec(self.sensor, "env.sensor"))

    @property
    def gym_kwargs(self) -> dict:
        kwargs = {
            "control_hz": float(self.control_hz if self.control_hz else self.fps),
            "episode_length_s": self.episode_length_s,
            "sensor": parse_spec(self.sensor, "env.sensor"),
            "metrics_path": self.metrics_path,
            "render_mode": self.render_mode or None,
            "render_width": self.render_width,
            "render_height": self.render_height,
            "render_force_overlay": self.render_force_overlay,
        }
        if self.sponge:
            kwargs["sponge"] = parse_spec(self.sponge, "env.sponge")
        if self.surface:
            kwargs["surface"] = parse_spec(self.surface, "env.surface")
        return kwargs
