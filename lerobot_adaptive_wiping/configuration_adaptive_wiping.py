"""Configuration of the ``adaptive_wiping`` policy (Tsuji et al., "Adaptive Wiping", Section III)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from lerobot.configs import NormalizationMode
from lerobot.configs.policies import PreTrainedConfig
from lerobot.optim.optimizers import AdamConfig

from .data.features import FT_HISTORY, OBS_EXPLORATION, OBS_FT, OBS_FT_HISTORY, OBS_STATE

MODES = ("pretrain", "policy")
FT_INPUTS = ("all", "normal")
NORMALIZATION_SOURCES = ("demonstrations", "exploration")
KL_REDUCTIONS = ("sum", "mean", "per_element")
HEIGHT_CONTROLS = ("ft_loop", "open_loop", "admittance", "admittance_stable")
TOOL_CHECKS = ("cap", "refuse", "off")


@PreTrainedConfig.register_subclass("adaptive_wiping")
@dataclass
class AdaptiveWipingConfig(PreTrainedConfig):
    """The paper's method as one LeRobot policy type, trained in two ``lerobot-train`` runs.

    Defaults are the paper's; every size is configurable for the ablations.

    Training stages:
        mode: ``"pretrain"`` trains the sponge VAE on an exploration dataset (each sample is one whole
            400-frame episode: observation delta indices over the episode, ``drop_n_last_frames`` = 399);
            ``"policy"`` trains the trajectory decoder and the FT feedback loop on demonstrations, with
            the encoder loaded from ``sponge_encoder_path`` and frozen.
        sponge_encoder_path: in policy mode, the pre-training checkpoint (a local ``pretrained_model``
            folder or a Hub repo id) whose VAE is loaded and frozen. Needed only for a fresh policy: a
            saved policy carries the encoder weights in its own ``model.safetensors``.

    Sponge VAE (pre-training):
        exploration_length, exploration_channels: shape of the exploratory FT trajectory (400, 6).
        vae_frame_hidden: the per-frame fully connected layer's width (paper: 5).
        latent_dim: dimension of the sponge latent Z_sponge (paper: 5).
        vae_dropout: dropout in the decoder (paper: 0.1).
        vae_beta: weight of the KL term (paper: 0.06).
        vae_kl_reduction: how the KL term is reduced: ``"sum"`` over latent dimensions (then averaged over the
            batch), ``"mean"`` over latent dimensions, or ``"per_element"``: the summed KL divided by the
            number of reconstructed values (400 x 6), i.e. on the scale of the per-element MSE.
        vae_kl_warmup_steps: linear warm-up of beta from 0 over this many optimizer steps (0: none).
        exploration_filter_cutoff_hz: Butterworth low-pass applied offline (zero-phase) to the exploration
            before encoding, in training and deployment alike; None disables it.
        pretrain_lr: Adam learning rate of pre-training (paper: 1e-4).

    Trajectory decoder:
        num_waypoints: waypoints of the planar (x, y) motion (paper: 25, i.e. 10 s at 2.5 Hz).
        waypoint_period_s: time between waypoints (0.4 s). Waypoint k is the demonstrated (x, y) action at
            t = k * waypoint_period_s; at higher control rates the target is interpolated linearly.
        trajectory_dropout: dropout before the decoder's single fully connected layer (paper: 0.1).
        trajectory_loss_weight: weight of the trajectory MSE next to the height MSE.

    FT feedback loop:
        ft_window: number of past FT readings the TCN sees, the current one included (paper: 5).
        ft_history: length of the raw FT history kept (dataset feature and the policy's own queue); the
            causal filter runs over it, so readings before the window warm the filter up.
        tcn_layers, tcn_channels, tcn_kernel_size, tcn_dropout: the causal TCN (paper: 2 layers, 25
            channels, dropout 0.1; the kernel size is not given: 3, dilations 1, 2, 4, ...).
        ft_latent_dim: dimension of Z_ft (paper: 6).
        height_hidden, height_dropout: the height decoder's hidden layer (paper: 128, ReLU, dropout 0.1).
        ft_inputs: ``"all"`` six FT channels (paper) or ``"normal"``: the surface-normal force only.
        ft_filter_order, ft_filter_cutoff_hz: causal Butterworth low-pass on the FT stream at the control
            rate (the paper gives neither; None disables it). Same filter in training and deployment.
        control_hz: the control rate of the demonstrations and the env (needed by the filter and the
            waypoint interpolation); checked against the dataset's fps at training time.

    Height control (how dz is chosen; the planar motion always comes from the trajectory decoder):
        height_control: ``"ft_loop"`` the paper's method (TCN FT feedback loop); ``"open_loop"`` the paper's
            baseline (Aoyama et al. 2023): the trajectory decoder generates (x, y, z) waypoints from the sponge
            latent (z = the demonstrated TCP height) and the height is replayed with no FT feedback;
            ``"admittance"`` the paper's AC baseline, Eq. (8) as written with the gains below, the target force
            being the exploration's force at ``admittance_target_depth`` of press; the commanded height follows
            the law's displacement from the start height (unstable on stiff contacts, see
            ``baselines/admittance.py``); ``"admittance_stable"`` our stable fixed-target variant, not the
            paper's: the same law and target with the damping raised to ``admittance_stable_damping``, run on
            the displacement since contact, with a constant-speed approach (``admittance_approach_speed``)
            while the pressing force is below ``admittance_contact_force`` (the demonstrator's approach).
            ``ft_loop`` and ``open_loop`` are trained by ``lerobot-train``; the admittance controllers reuse a
            trained policy's planar motion (``python -m lerobot_adaptive_wiping.baselines``).
        admittance_mass, admittance_damping, admittance_stiffness: M (kg), B (N s/m), K (N/m) of Eq. (8)
            (paper: 0.5, 5, 15); the sampling period T is 1 / control_hz (paper: 0.4 s).
        admittance_stable_damping: B of the stable variant, N s/m (1300: about 0.3 mm of motion per N of
            force error per 0.4 s step, the demonstrator's gain).
        admittance_target_depth: the press depth of the target force, metres (paper: 1 cm).
        admittance_approach_speed, admittance_contact_force: the stable variant's approach speed (m/s) and
            the pressing force (N) that counts as contact.

    Normalisation (paper: all data to [0.0, 0.9] with min/max fitted on the training data):
        normalization_range: the target range.
        ft_normalization_source: ``"demonstrations"`` (paper) or ``"exploration"``: the FT ranges of the
            pre-training data (all sponges), which extrapolate far less to unseen sponges.
        clip_inputs, clip_output: clip normalised FT inputs / the normalised dz output to the range.
        The normalisation is done inside the model, with the statistics as buffers in ``model.safetensors``
        (LeRobot's MIN_MAX maps to [-1, 1]; and the encoder must keep the statistics of its pre-training
        data wherever it is used). LeRobot's own normalizer is therefore IDENTITY for every feature.

    Safety (always on, for every height controller):
        max_press_force: the force limit, N; None (default) derives it per episode: ``guard_margin`` x the
            larger of the demonstrations' maximum pressing force (fitted at training) and
            ``guard_press_factor`` x this sponge's force at the end of its exploratory press. Above the limit
            the policy retracts; below it, a downward step is capped so that the force it would add (at the
            stiffest slope of this sponge's exploratory press) stays within the limit: no command exceeds
            the limit by more than what one control step of motion adds.
        guard_margin: the margin on the derived limit (1.25).
        guard_press_factor: the expected peak-to-press ratio while wiping (2.0: the demonstrations' peaks
            reach 1.9x the exploratory press-end force, from friction dilation on strokes).
        tool_check: what to do when the exploratory press-end force exceeds ``tool_max_press_force`` (a tool
            stiffer than anything in pre-training, e.g. a brick): ``"cap"`` (default) logs a warning, limits
            the force to ``guard_margin`` x the demonstrations' maximum and holds the planar target where the
            episode started (``observation.state``) (pressing a rigid tool while sliding drives friction spikes far
            past any limit in one control step); ``"refuse"``
            raises ``ToolCheckError`` before the first motion; ``"off"`` skips the check.
        tool_max_press_force: the press-end force above which the tool check fails, N (60: the 1000-episode
            pre-training set tops out at 55.5 N).
        retract_speed: the retreat speed when over the force limit, m/s (away from the surface).
        max_normal_speed: |dz| is bounded by max_normal_speed / control_hz per step, m/s (the env's bound).
        workspace_xy: the planar targets are clipped to +-this (the env's workspace), metres.

    Other:
        lr: Adam learning rate of policy training (paper: 1e-3).
        fast_dataset_reader: serve LeRobotDataset reads of numeric datasets from an in-memory cache
            (identical values, 10-100x faster; see ``fast_reader.py``), installed when this config is built.
    """

    mode: str = "policy"
    sponge_encoder_path: str | None = None

    exploration_length: int = 400
    exploration_channels: int = 6
    vae_frame_hidden: int = 5
    latent_dim: int = 5
    vae_dropout: float = 0.1
    vae_beta: float = 0.06
    vae_kl_reduction: str = "per_element"
    vae_kl_warmup_steps: int = 0
    exploration_filter_cutoff_hz: float | None = 10.0
    pretrain_lr: float = 1e-4

    num_waypoints: int = 25
    waypoint_period_s: float = 0.4
    trajectory_dropout: float = 0.1
    trajectory_loss_weight: float = 1.0

    ft_window: int = 5
    ft_history: int = FT_HISTORY
    tcn_layers: int = 2
    tcn_channels: int = 25
    tcn_kernel_size: int = 3
    tcn_dropout: float = 0.1
    ft_latent_dim: int = 6
    height_hidden: int = 128
    height_dropout: float = 0.1
    ft_inputs: str = "all"
    ft_filter_order: int = 2
    ft_filter_cutoff_hz: float | None = 1.0
    control_hz: float = 10.0

    height_control: str = "ft_loop"
    admittance_mass: float = 0.5
    admittance_damping: float = 5.0
    admittance_stiffness: float = 15.0
    admittance_stable_damping: float = 1300.0
    admittance_target_depth: float = 0.01
    admittance_approach_speed: float = 0.03
    admittance_contact_force: float = 1.0

    normalization_range: tuple[float, float] = (0.0, 0.9)
    ft_normalization_source: str = "demonstrations"
    clip_inputs: bool = False
    clip_output: bool = False

    max_press_force: float | None = None
    guard_margin: float = 1.25
    guard_press_factor: float = 2.0
    tool_check: str = "cap"
    tool_max_press_force: float = 60.0
    retract_speed: float = 0.02
    max_normal_speed: float = 0.05
    workspace_xy: float = 0.15

    lr: float = 1e-3
    fast_dataset_reader: bool = True

    normalization_mapping: dict[str, NormalizationMode] = field(
        default_factory=lambda: {
            "STATE": NormalizationMode.IDENTITY,
            "ENV": NormalizationMode.IDENTITY,
            "ACTION": NormalizationMode.IDENTITY,
            "VISUAL": NormalizationMode.IDENTITY,
        }
    )
    push_to_hub: bool = False  # lerobot's default True would demand a repo_id for every run

    def __post_init__(self) -> None:
        super().__post_init__()
        if self.mode not in MODES:
            raise ValueError(f"mode must be one of {MODES}, got {self.mode!r}")
        for name in (
            "exploration_length",
            "exploration_channels",
            "vae_frame_hidden",
            "latent_dim",
            "num_waypoints",
            "ft_window",
            "ft_history",
            "tcn_layers",
            "tcn_channels",
            "tcn_kernel_size",
            "ft_latent_dim",
            "height_hidden",
            "ft_filter_order",
        ):
            value = getattr(self, name)
            if not isinstance(value, int) or isinstance(value, bool) or value < 1:
                raise ValueError(f"{name} must be a positive integer, got {value!r}")
        if self.ft_window > self.ft_history:
            raise ValueError(f"ft_window={self.ft_window} must not exceed ft_history={self.ft_history}")
        for name in ("vae_dropout", "trajectory_dropout", "tcn_dropout", "height_dropout"):
            value = getattr(self, name)
            if not 0.0 <= value < 1.0:
                raise ValueError(f"{name} must be in [0, 1), got {value!r}")
        for name in (
            "vae_beta",
            "trajectory_loss_weight",
            "admittance_mass",
            "admittance_damping",
            "admittance_stiffness",
            "admittance_stable_damping",
        ):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value < 0:
                raise ValueError(f"{name} must be a finite number >= 0, got {value!r}")
        for name in (
            "pretrain_lr",
            "lr",
            "waypoint_period_s",
            "control_hz",
            "guard_margin",
            "guard_press_factor",
            "tool_max_press_force",
            "retract_speed",
            "max_normal_speed",
            "workspace_xy",
            "admittance_approach_speed",
            "admittance_contact_force",
        ):
            value = getattr(self, name)
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"{name} must be a positive finite number, got {value!r}")
        if self.max_press_force is not None and not (
            isinstance(self.max_press_force, (int, float))
            and math.isfinite(self.max_press_force)
            and self.max_press_force > 0
        ):
            raise ValueError(f"max_press_force must be a positive number or None, got {self.max_press_force!r}")
        if self.tool_check not in TOOL_CHECKS:
            raise ValueError(f"tool_check must be one of {TOOL_CHECKS}, got {self.tool_check!r}")
        if self.height_control not in HEIGHT_CONTROLS:
            raise ValueError(f"height_control must be one of {HEIGHT_CONTROLS}, got {self.height_control!r}")
        if not 0 < self.admittance_target_depth <= 0.02:
            raise ValueError(
                "admittance_target_depth must be in (0, 0.02] m (the exploratory press), "
                f"got {self.admittance_target_depth}"
            )
        if self.vae_kl_reduction not in KL_REDUCTIONS:
            raise ValueError(f"vae_kl_reduction must be one of {KL_REDUCTIONS}, got {self.vae_kl_reduction!r}")
        if self.vae_kl_warmup_steps < 0:
            raise ValueError(f"vae_kl_warmup_steps must be >= 0, got {self.vae_kl_warmup_steps}")
        if self.ft_inputs not in FT_INPUTS:
            raise ValueError(f"ft_inputs must be one of {FT_INPUTS}, got {self.ft_inputs!r}")
        if self.ft_normalization_source not in NORMALIZATION_SOURCES:
            raise ValueError(
                f"ft_normalization_source must be one of {NORMALIZATION_SOURCES}, got {self.ft_normalization_source!r}"
            )
        lo, hi = self.normalization_range
        if not lo < hi:
            raise ValueError(f"normalization_range must be (low, high) with low < high, got {self.normalization_range}")
        for name, rate in (("ft_filter_cutoff_hz", self.control_hz), ("exploration_filter_cutoff_hz", 100.0)):
            cutoff = getattr(self, name)
            if cutoff is not None and not 0 < cutoff < rate / 2:
                raise ValueError(f"{name}={cutoff} must be in (0, {rate / 2}) Hz (Nyquist of {rate} Hz) or None")
        if self.fast_dataset_reader:
            from . import fast_reader

            fast_reader.install()

    # ---- what lerobot-train loads per sample -------------------------------------------------------------
    @property
    def max_dz(self) -> float:
        return self.max_normal_speed / self.control_hz

    @property
    def retract_dz(self) -> float:
        return self.retract_speed / self.control_hz

    @property
    def trajectory_channels(self) -> int:
        """(x, y) for the FT loop and the admittance controllers; (x, y, z) for the open-loop baseline."""
        return 3 if self.height_control == "open_loop" else 2

    @property
    def observation_delta_indices(self) -> list | None:
        # Pre-training: one sample = one whole exploration episode (frames 0..399 of the episode).
        return list(range(self.exploration_length)) if self.mode == "pretrain" else None

    @property
    def action_delta_indices(self) -> list | None:
        return None

    @property
    def reward_delta_indices(self) -> list | None:
        return None

    @property
    def drop_n_last_frames(self) -> int:
        # With a 400-frame forward window, only each episode's first frame starts a whole episode.
        return self.exploration_length - 1 if self.mode == "pretrain" else 0

    def get_optimizer_preset(self) -> AdamConfig:
        return AdamConfig(lr=self.pretrain_lr if self.mode == "pretrain" else self.lr, grad_clip_norm=10.0)

    def get_scheduler_preset(self):
        return None

    def validate_features(self) -> None:
        needed = [OBS_FT] if self.mode == "pretrain" else [OBS_FT, OBS_EXPLORATION]
        for key in needed:
            if key not in self.input_features:
                raise ValueError(
                    f"adaptive_wiping ({self.mode} mode) needs the input feature {key!r}; "
                    f"got {sorted(self.input_features)}"
                )
        if self.mode == "policy":
            shape = tuple(self.input_features[OBS_EXPLORATION].shape)
            if shape != (self.exploration_length, self.exploration_channels):
                raise ValueError(
                    f"{OBS_EXPLORATION} must have shape "
                    f"({self.exploration_length}, {self.exploration_channels}), got {shape}"
                )
            if "action" not in self.output_features or tuple(self.output_features["action"].shape) != (3,):
                raise ValueError(f"adaptive_wiping outputs action [x, y, dz] of shape (3,); got {self.output_features}")
            if self.height_control == "open_loop" and OBS_STATE not in self.input_features:
                raise ValueError(
                    f"height_control='open_loop' learns the TCP height: it needs the input feature {OBS_STATE!r}; "
                    f"got {sorted(self.input_features)}"
                )
            if OBS_FT_HISTORY in self.input_features:
                length = self.input_features[OBS_FT_HISTORY].shape[0]
                if length < self.ft_history:
                    raise ValueError(f"{OBS_FT_HISTORY} has {length} steps, fewer than ft_history={self.ft_history}")
