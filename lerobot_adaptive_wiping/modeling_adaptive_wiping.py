"""The ``adaptive_wiping`` policy: pre-trained sponge encoder, trajectory decoder and TCN FT feedback loop.

Deployment (``select_action``): at the first step after ``reset()`` the exploration trajectory in the
observation is encoded (latent mean), the planar trajectory is generated from it and then replayed; at every
step the next normal displacement dz comes from ``config.height_control``: the TCN FT loop over the policy's
own queue of FT readings (filtered, normalised, the last ``ft_window`` readings; the paper's method), the
replayed z waypoints (open-loop baseline) or the admittance law (AC baselines). A force guard and a |dz|
bound always apply, whichever controller runs.
"""

from __future__ import annotations

import json
import logging
import math
from pathlib import Path

import numpy as np
import torch
from lerobot.policies.pretrained import PreTrainedPolicy
from safetensors import SafetensorError
from torch.nn import functional as F

from .baselines.admittance import AdmittanceGains, AdmittanceLaw
from .configuration_adaptive_wiping import AdaptiveWipingConfig
from .data.features import ACTION, OBS_EXPLORATION, OBS_FT, OBS_FT_HISTORY, OBS_STATE
from .modules import CausalFilter, FTLoop, RangeNormalizer, SpongeVAE, TrajectoryDecoder, kl_divergence

logger = logging.getLogger(__name__)
VAE_PREFIX = "sponge_vae."


class EncoderLoadError(RuntimeError):
    """The pre-trained sponge encoder could not be loaded; the message names the path and the reason."""


class CheckpointError(RuntimeError):
    """A policy checkpoint is unusable; the message names the file and what is wrong with it."""


class ToolCheckError(RuntimeError):
    """``tool_check="refuse"``: the exploration shows a tool stiffer than anything seen in pre-training."""


def press_profile(exploration: np.ndarray) -> tuple[float, float]:
    """(force at the end of the exploratory press [N], its stiffest slope [N/m]) of one (400, 6) exploration.

    The press runs 1 cm/s for 2 s at 100 Hz (samples 0-199); the slope is taken over 2 mm spans, after a 5-sample
    median filter: one spiked sample would otherwise pass for a contact thousands of N/m stiffer, and the guard
    would crawl through every approach."""
    from scipy.ndimage import median_filter

    press = -np.asarray(exploration[:200, 2], dtype=np.float64)
    press = median_filter(np.where(np.isfinite(press), press, 0.0), size=5, mode="nearest")
    end = float(press[195:200].mean())
    span = 20  # samples: 2 mm at 1 cm/s
    slope = float(np.max(press[span:] - press[:-span]) / 0.002)
    return end, max(slope, 200.0)


def _resolve_checkpoint(path_or_repo: str) -> Path:
    path = Path(path_or_repo)
    if path.is_dir():
        return path
    try:
        from huggingface_hub import snapshot_download

        return Path(snapshot_download(path_or_repo, allow_patterns=["config.json", "model.safetensors"]))
    except Exception as exc:
        raise EncoderLoadError(
            f"sponge_encoder_path={path_or_repo!r} is neither a local checkpoint folder nor a reachable Hub "
            f"repo ({type(exc).__name__}: {exc})"
        ) from exc


def load_encoder_state(path_or_repo: str, config: AdaptiveWipingConfig) -> dict[str, torch.Tensor]:
    """The VAE weights of a pre-training checkpoint, checked against ``config``'s VAE sizes."""
    from safetensors.torch import load_file

    root = _resolve_checkpoint(path_or_repo)
    saved = _read_checkpoint_config(root, EncoderLoadError, "sponge encoder checkpoint")
    weights = root / "model.safetensors"
    if not weights.is_file():
        raise EncoderLoadError(f"sponge encoder checkpoint {root}: missing {weights.name}")
    for key in ("exploration_length", "exploration_channels", "vae_frame_hidden", "latent_dim"):
        if saved.get(key) != getattr(config, key):
            raise EncoderLoadError(
                f"sponge encoder checkpoint {root}: {key}={saved.get(key)} but this policy has {getattr(config, key)}"
            )
    try:
        state = load_file(str(weights))
    except (SafetensorError, OSError, ValueError) as exc:
        raise EncoderLoadError(
            f"sponge encoder weights {weights} are unreadable (truncated or corrupt?): {exc}"
        ) from exc
    vae = {k[len(VAE_PREFIX) :]: v for k, v in state.items() if k.startswith(VAE_PREFIX)}
    if not vae:
        raise EncoderLoadError(f"sponge encoder weights {weights} hold no '{VAE_PREFIX}*' tensors")
    return vae


def _read_checkpoint_config(root: Path, error: type[Exception], what: str) -> dict:
    """The config.json of an adaptive_wiping checkpoint folder, or ``error`` naming the file and the fault
    (missing, not JSON, another policy type). Serves the policy loader and the sponge-encoder loader."""
    cfg = root / "config.json"
    if not cfg.is_file():
        raise error(f"{what} {root}: missing config.json")
    try:
        saved = json.loads(cfg.read_text())
    except json.JSONDecodeError as exc:
        raise error(f"{what} {cfg} is not valid JSON ({exc})") from exc
    if not isinstance(saved, dict) or saved.get("type") != "adaptive_wiping":
        got = saved.get("type") if isinstance(saved, dict) else saved
        raise error(f"{what} {cfg}: config type is {got!r}, expected 'adaptive_wiping'")
    return saved


MODEL_CARD_SECTION = """

## adaptive_wiping

This policy implements Tsuji, Coronado, Osorio, Venture: *Adaptive Wiping: Adaptive contact-rich manipulation
through few-shot imitation learning with Force-Torque feedback and pre-trained object representations*, as a
LeRobot plugin (`pip install lerobot_policy_adaptive_wiping`; LeRobot discovers it automatically).

* Training stage: `{mode}`; trained on `{dataset}`.
* Sponge encoder (frozen VAE, pre-trained on simulated exploratory FT trajectories): `{encoder}`. Its weights
  and normalisation statistics are part of this checkpoint's `model.safetensors`.
* Control rate {hz} Hz; FT window {window}; TCN {layers} layers x {channels} channels.
* Evaluate with `lerobot-eval --policy.path=<this repo> --env.type=adaptive_wiping`.
"""
REPORTED_RESULTS = Path(__file__).with_name("reported_results.json")  # written from results/ by scripts/report.sh


def reported_results_markdown() -> str:
    """The project's measured figures (its report's main table) as a model-card section; empty when absent."""
    if not REPORTED_RESULTS.is_file():
        return ""
    h = json.loads(REPORTED_RESULTS.read_text())
    lines = [
        "",
        f"### Measured in simulation (the project's report, commit `{h['commit']}`, {h['scenarios']} scenarios of "
        f"`{h['scenario_file']}`)",
        "",
        "These are the recipes' figures, not this checkpoint's; `adaptive-wiping-bench run` measures yours.",
        "",
        "| recipe | seeds | contact | mean / median force ratio | (seed, scenario) cells within +-20 % | "
        "safety stops |",
        "|---|---|---|---|---|---|",
    ]
    for r in h["rows"]:
        lines.append(
            f"| {r['method']} | {r['seeds']} | {r['contact_mean']:.0%} | {r['ratio_mean']:.0%} / "
            f"{r['ratio_median']:.0%} | {r['within_band']:.0%} | {r['safety_stops']} / {r['episodes']} |"
        )
    return "\n".join(lines) + "\n"


class AdaptiveWipingPolicy(PreTrainedPolicy):
    config_class = AdaptiveWipingConfig
    name = "adaptive_wiping"

    def generate_model_card(self, dataset_repo_id, model_type, license, tags, cfg=None, dataset_meta=None):
        """LeRobot's card, plus the paper, the datasets and the encoder this policy was built from."""
        card = super().generate_model_card(dataset_repo_id, model_type, license, tags, cfg, dataset_meta)
        c = self.config
        card.text += MODEL_CARD_SECTION.format(
            mode=c.mode,
            dataset=dataset_repo_id,
            encoder=c.sponge_encoder_path or "(trained here)",
            hz=c.control_hz,
            window=c.ft_window,
            layers=c.tcn_layers,
            channels=c.tcn_channels,
        )
        card.text += reported_results_markdown()
        return card

    @classmethod
    def from_pretrained(cls, pretrained_name_or_path, *args, config=None, **kwargs):
        """As LeRobot's, but the config always knows it is being restored, so ``__init__`` neither fetches
        the encoder again (the checkpoint has it) nor refits statistics (the checkpoint has them)."""
        local = Path(str(pretrained_name_or_path))
        if config is None and local.is_dir():
            _read_checkpoint_config(local, CheckpointError, "policy checkpoint")
        if config is None:
            config = AdaptiveWipingConfig.from_pretrained(
                pretrained_name_or_path,
                **{
                    k: kwargs[k]
                    for k in (
                        "force_download",
                        "resume_download",
                        "proxies",
                        "token",
                        "cache_dir",
                        "local_files_only",
                        "revision",
                    )
                    if k in kwargs
                },
            )
        if config.pretrained_path is None:
            config.pretrained_path = str(pretrained_name_or_path)
        try:
            return super().from_pretrained(pretrained_name_or_path, *args, config=config, **kwargs)
        except SafetensorError as exc:
            raise CheckpointError(
                f"{local / 'model.safetensors'} is unreadable (truncated or corrupt?): {exc}"
            ) from exc

    def __init__(self, config: AdaptiveWipingConfig, dataset_stats: dict | None = None, dataset_meta=None, **kwargs):
        super().__init__(config)
        config.validate_features()
        self.config = config
        c = config
        self.sponge_vae = SpongeVAE(
            c.exploration_length,
            c.exploration_channels,
            c.vae_frame_hidden,
            c.latent_dim,
            c.vae_dropout,
            c.normalization_range,
            c.exploration_filter_cutoff_hz,
        )
        self.trajectory = TrajectoryDecoder(c.latent_dim, c.num_waypoints, c.trajectory_dropout, c.trajectory_channels)
        self.ft_loop = FTLoop(
            6 if c.ft_inputs == "all" else 1,
            c.tcn_layers,
            c.tcn_channels,
            c.tcn_kernel_size,
            c.tcn_dropout,
            c.ft_latent_dim,
            c.latent_dim,
            c.height_hidden,
            c.height_dropout,
        )
        self.ft_norm = RangeNormalizer(6, *c.normalization_range)
        self.action_norm = RangeNormalizer(3, *c.normalization_range)
        self.height_norm = RangeNormalizer(1, *c.normalization_range)  # TCP z: the open-loop baseline's target
        self.register_buffer("demo_max_pressing", torch.zeros(()))  # N: the force guard's base (0: not fitted)
        self.ft_filter = CausalFilter(c.ft_filter_order, c.ft_filter_cutoff_hz, c.control_hz)
        self.register_buffer("train_steps", torch.zeros((), dtype=torch.long))  # KL warm-up; survives resume

        fresh = c.pretrained_path is None  # a saved policy restores everything from its own safetensors
        if fresh:
            if dataset_meta is not None and c.mode == "policy" and not math.isclose(dataset_meta.fps, c.control_hz):
                raise ValueError(
                    f"policy.control_hz={c.control_hz} but the dataset's fps is {dataset_meta.fps}: "
                    f"pass --policy.control_hz={dataset_meta.fps}"
                )
            if c.mode == "policy":
                if not c.sponge_encoder_path:
                    raise ValueError("policy mode needs policy.sponge_encoder_path: the pre-training checkpoint")
                self.sponge_vae.load_state_dict(load_encoder_state(c.sponge_encoder_path, c))
            self._fit_normalizers(dataset_stats)
        if c.mode == "policy":
            self.sponge_vae.requires_grad_(False)
        self.nan_readings = 0
        self._latent_cache: dict[int, torch.Tensor] = {}  # training only: episode index -> sponge latent
        self.reset()

    # ---- statistics --------------------------------------------------------------------------------------
    def _fit_normalizers(self, stats: dict | None) -> None:
        c = self.config
        if stats is None:
            logger.warning("adaptive_wiping: no dataset statistics; normalisers keep their defaults")
            return
        ft = stats.get(OBS_FT)
        if ft is None:
            raise ValueError(f"dataset statistics lack {OBS_FT!r}; got {sorted(stats)}")
        if c.mode == "pretrain":
            self.sponge_vae.normalizer.fit(ft["min"], ft["max"])
            return
        if c.ft_normalization_source == "exploration":
            self.ft_norm.fit(self.sponge_vae.normalizer.minimum, self.sponge_vae.normalizer.maximum)
        else:
            self.ft_norm.fit(ft["min"], ft["max"])
        if ACTION not in stats:
            raise ValueError(f"dataset statistics lack {ACTION!r}")
        self.action_norm.fit(stats[ACTION]["min"], stats[ACTION]["max"])
        self.demo_max_pressing.fill_(max(0.0, -float(np.asarray(ft["min"]).reshape(-1)[2])))
        if OBS_STATE in stats:
            self.height_norm.fit(np.asarray(stats[OBS_STATE]["min"])[2:3], np.asarray(stats[OBS_STATE]["max"])[2:3])
        elif c.height_control == "open_loop":
            raise ValueError(f"the open-loop baseline learns the TCP height: dataset statistics lack {OBS_STATE!r}")

    # ---- LeRobot API -------------------------------------------------------------------------------------
    def get_optim_params(self):
        return [p for p in self.parameters() if p.requires_grad]

    def reset(self) -> None:
        self._queue = None  # (B, ft_history, 6) raw FT readings
        self._latent = None
        self._waypoints = None  # (B, num_waypoints, 2) metres
        self._step = 0
        self._last_good_ft = None
        self._z_cmd = None  # the commanded TCP height, m (open loop: its target; all: the guard's pending motion)
        self._last_xy = None
        self._limit = None  # force guard: per-episode force limit (N) and press slope (N/m), (B,)
        self._slope = None
        self.guard_stats = {"force_limit": None, "retract_steps": 0, "capped_steps": 0, "tool_check_failed": False}
        self._admittance = None  # AC: the law's state, the target force (N) and the commanded offset (m)

    def _dz_normalised(self, history_raw: torch.Tensor, z: torch.Tensor) -> torch.Tensor:
        c = self.config
        h = self.ft_norm(history_raw, clip=c.clip_inputs)
        window = self.ft_filter(h)[:, -c.ft_window :]
        if c.ft_inputs == "normal":
            window = window[..., 2:3]
        dz = self.ft_loop(window, z)
        lo, hi = c.normalization_range
        return dz.clamp(lo, hi) if c.clip_output else dz

    def _unnormalise_dz(self, dz_norm: torch.Tensor) -> torch.Tensor:
        full = torch.zeros(dz_norm.shape[0], 3, dtype=dz_norm.dtype, device=dz_norm.device)
        full[:, 2] = dz_norm
        return self.action_norm.inverse(full)[:, 2]

    def forward(self, batch: dict, reduction: str = "mean"):
        if self.config.mode == "pretrain":
            return self._forward_pretrain(batch)
        return self._forward_policy(batch)

    def _forward_pretrain(self, batch: dict):
        c = self.config
        x = batch[OBS_FT]
        if x.dim() != 3 or x.shape[1:] != (c.exploration_length, c.exploration_channels):
            raise ValueError(
                f"pre-training expects {OBS_FT} windows of shape (B, {c.exploration_length}, "
                f"{c.exploration_channels}), got {tuple(x.shape)}: is this an exploration dataset?"
            )
        pad = batch.get(f"{OBS_FT}_is_pad")
        keep = ~pad.any(dim=1) if pad is not None else torch.ones(x.shape[0], dtype=torch.bool, device=x.device)
        x_norm = self.sponge_vae.preprocess(x[keep])
        recon, mean, logvar = self.sponge_vae(x_norm)
        mse = F.mse_loss(recon, x_norm)
        kl = kl_divergence(mean, logvar).mean()
        if c.vae_kl_reduction == "mean":
            kl = kl / c.latent_dim
        elif c.vae_kl_reduction == "per_element":
            kl = kl / (c.exploration_length * c.exploration_channels)
        warm = 1.0 if c.vae_kl_warmup_steps == 0 else min(1.0, float(self.train_steps) / c.vae_kl_warmup_steps)
        if self.training:
            self.train_steps += 1
        beta = c.vae_beta * warm
        loss = mse + beta * kl
        return loss, {"recon_mse": mse.detach().item(), "kl": kl.detach().item(), "beta": beta}

    def _forward_policy(self, batch: dict):
        c = self.config
        if c.height_control.startswith("admittance"):
            raise ValueError(
                f"height_control={c.height_control!r} has nothing to train: build it from a trained policy with "
                "`python -m lerobot_adaptive_wiping.baselines admittance --policy <checkpoint> --output <dir>`"
            )
        if c.height_control == "open_loop" and OBS_STATE not in batch:
            raise KeyError(f"the open-loop baseline learns the TCP height {OBS_STATE!r}; got {sorted(batch)}")
        for key in (OBS_EXPLORATION, OBS_FT_HISTORY, ACTION):
            if key not in batch:
                raise KeyError(
                    f"adaptive_wiping training needs {key!r} in the batch (a demonstration dataset "
                    f"made by adaptive-wiping-data); got {sorted(batch)}"
                )
        z = self._training_latents(batch)
        target = self.action_norm(batch[ACTION])
        if c.height_control == "open_loop":
            # No FT loop: the height is part of the generated trajectory (below).
            target = torch.cat([target[:, :2], self.height_norm(batch[OBS_STATE][:, 2:3])], dim=-1)
            loss = torch.zeros((), device=target.device)
            info = {}
        else:
            history = batch[OBS_FT_HISTORY][:, -c.ft_history :]
            dz_pred = self._dz_normalised(history, z)
            height_loss = F.mse_loss(dz_pred, target[:, 2])
            loss = height_loss
            info = {"height_loss": height_loss.detach().item()}
        # Trajectory decoder: a frame at t = k * waypoint_period_s supervises waypoint k.
        if "timestamp" in batch:
            k = batch["timestamp"].reshape(-1).double() / c.waypoint_period_s
            on_grid = ((k - k.round()).abs() < 1e-3) & (k.round() < c.num_waypoints)
            if on_grid.any():
                idx = k.round().long()[on_grid]
                waypoints = self.trajectory(z[on_grid])
                pred = waypoints[torch.arange(len(idx)), idx]
                traj_loss = F.mse_loss(pred, target[on_grid, : c.trajectory_channels])
                loss = loss + c.trajectory_loss_weight * traj_loss
                info["trajectory_loss"] = traj_loss.detach().item()
        return loss, info

    @torch.no_grad()
    def _training_latents(self, batch: dict) -> torch.Tensor:
        """Latent means of the batch's explorations. The encoder is frozen and deterministic (eval mode), and
        an episode's exploration is the same in all its frames, so latents are cached by episode index."""
        self.sponge_vae.eval()
        exploration = batch[OBS_EXPLORATION]
        episodes = batch.get("episode_index")
        if episodes is None:
            return self.sponge_vae.latent_mean(exploration)
        keys = [int(e) for e in episodes.reshape(-1).tolist()]
        missing = sorted({k for k in keys if k not in self._latent_cache})
        if missing:
            first = {k: keys.index(k) for k in missing}
            z = self.sponge_vae.latent_mean(exploration[[first[k] for k in missing]])
            self._latent_cache.update({k: z[i] for i, k in enumerate(missing)})
        return torch.stack([self._latent_cache[k] for k in keys]).to(exploration.device)

    @torch.no_grad()
    def predict_action_chunk(self, batch: dict) -> torch.Tensor:
        return self.select_action(batch)[:, None]

    def _sanitise(self, ft: torch.Tensor) -> torch.Tensor:
        """Non-finite FT readings never reach the network: hold the last good reading (zeros at first)."""
        bad = ~torch.isfinite(ft).all(dim=-1)
        if bad.any():
            self.nan_readings += int(bad.sum())
            held = self._last_good_ft if self._last_good_ft is not None else torch.zeros_like(ft)
            ft = torch.where(bad[:, None], held, ft)
            logger.warning(
                "adaptive_wiping: %d non-finite FT reading(s) held (total %d)", int(bad.sum()), self.nan_readings
            )
        self._last_good_ft = ft.clone()
        return ft

    @torch.no_grad()
    def select_action(self, batch: dict) -> torch.Tensor:
        c = self.config
        for key in (OBS_FT, OBS_EXPLORATION):
            if key not in batch:
                raise KeyError(f"adaptive_wiping.select_action needs observation {key!r}; got {sorted(batch)}")
        ft = batch[OBS_FT]
        if ft.dim() != 2 or ft.shape[-1] != 6:
            raise ValueError(f"{OBS_FT} must have shape (B, 6), got {tuple(ft.shape)}")
        ft = self._sanitise(ft.float())
        state = batch.get(OBS_STATE)
        height = state[:, 2].float() if state is not None else None  # observed TCP height, m (task frame)
        if self._queue is None:
            exploration = batch[OBS_EXPLORATION].float()
            if exploration.shape[1:] != (c.exploration_length, c.exploration_channels):
                raise ValueError(
                    f"{OBS_EXPLORATION} must have shape (B, {c.exploration_length}, "
                    f"{c.exploration_channels}), got {tuple(exploration.shape)}"
                )
            if not torch.isfinite(exploration).all():
                exploration = torch.nan_to_num(exploration, nan=0.0, posinf=0.0, neginf=0.0)
                logger.warning("adaptive_wiping: non-finite values in the exploration were zeroed")
            self._latent = self.sponge_vae.latent_mean(exploration)
            norm = self.trajectory(self._latent)  # (B, K, 2 or 3) normalised
            full = torch.zeros(*norm.shape[:2], 3, dtype=norm.dtype, device=norm.device)
            full[..., :2] = norm[..., :2]
            self._waypoints = self.action_norm.inverse(full)[..., :2]
            if c.height_control == "open_loop":
                self._z_waypoints = self.height_norm.inverse(norm[..., 2:3])[..., 0]  # (B, K) metres
                self._z_cmd = self._observed_height(batch)
            elif height is not None:
                self._z_cmd = height.clone()
            if c.height_control.startswith("admittance"):
                self._start_admittance(exploration)
            self._start_guard(exploration)
            self._start_xy = (
                state[:, :2].float().clone().clamp(-c.workspace_xy, c.workspace_xy)
                if state is not None
                else torch.zeros(ft.shape[0], 2, dtype=ft.dtype, device=ft.device)
            )
            self._queue = ft[:, None].repeat(1, c.ft_history, 1)
        else:
            self._queue = torch.cat([self._queue[:, 1:], ft[:, None]], dim=1)
        pressing = -ft[:, 2]
        dz = self._guard(pressing, self._height_step(pressing).clamp(-c.max_dz, c.max_dz), height)
        if self._z_cmd is not None:
            self._z_cmd = self._z_cmd + dz
        if self._admittance is not None:
            self._admittance["offset"] = self._admittance["offset"] + dz
        xy = self._planar_target(self._step).clamp(-c.workspace_xy, c.workspace_xy)
        if self._last_xy is not None:  # over the force limit the sponge also stops sliding (friction spikes)
            xy = torch.where((pressing > self._limit)[:, None], self._last_xy, xy)
        # capped-force mode (tool check failed): press gently where the episode started, never slide
        xy = torch.where(self._out_of_range[:, None], self._start_xy, xy)
        self._last_xy = xy
        self._step += 1
        return torch.cat([xy, dz[:, None]], dim=-1)

    def _start_guard(self, exploration: torch.Tensor) -> None:
        """The episode's force limit and press slope from the exploration, and the tool check."""
        c = self.config
        profiles = [press_profile(e) for e in exploration.cpu().numpy()]
        end = np.array([p[0] for p in profiles])
        base = float(self.demo_max_pressing)
        out_of_range = end > c.tool_max_press_force if c.tool_check != "off" else np.zeros(len(end), bool)
        if out_of_range.any():
            msg = (
                f"adaptive_wiping tool check: the exploratory press reached {end.max():.1f} N, above "
                f"tool_max_press_force={c.tool_max_press_force} N (stiffer than any pre-training sponge)"
            )
            if c.tool_check == "refuse":
                raise ToolCheckError(msg + "; refusing to wipe (tool_check='refuse')")
            logger.warning("%s; capped-force mode for this episode", msg)
            self.guard_stats["tool_check_failed"] = True
        if c.max_press_force is not None:
            limit = np.full(len(end), float(c.max_press_force))
        else:
            limit = c.guard_margin * np.maximum(base, c.guard_press_factor * end)
            capped = c.guard_margin * (base if base > 0 else c.tool_max_press_force)
            limit = np.where(out_of_range, capped, limit)
        self._limit = torch.as_tensor(limit, dtype=exploration.dtype, device=exploration.device)
        self._out_of_range = torch.as_tensor(out_of_range, device=exploration.device)
        self._slope = torch.tensor([p[1] for p in profiles], dtype=exploration.dtype, device=exploration.device)
        self.guard_stats["force_limit"] = float(self._limit.min())

    def _guard(self, pressing: torch.Tensor, dz: torch.Tensor, height: torch.Tensor | None = None) -> torch.Tensor:
        """Retract above the limit (and hold the planar target, see select_action); below it, cap a downward
        step by the force it would add at the sponge's stiffest press slope. With the observed TCP height, the
        commanded motion not yet executed (the robot low-pass filters its references) counts against that budget:
        against a stiff contact every millimetre of it becomes force after the reading."""
        c = self.config
        budget = ((self._limit - pressing).clamp(min=0.0) / self._slope).to(dz.dtype)  # metres of further press
        if height is not None and self._z_cmd is not None:
            pending = (height - self._z_cmd).clamp(min=0.0).to(dz.dtype)
            budget = budget - torch.where(torch.isfinite(pending), pending, torch.zeros_like(pending))  # < 0: lift
        capped = dz < -budget
        over = pressing > self._limit
        self.guard_stats["capped_steps"] += int((capped & ~over).sum())
        self.guard_stats["retract_steps"] += int(over.sum())
        dz = torch.maximum(dz, -budget)
        # the speed bound holds for every step, lifts and retreats included (the env rejects anything beyond it)
        return torch.where(over, torch.full_like(dz, c.retract_dz), dz).clamp(-c.max_dz, c.max_dz)

    @property
    def force_limit(self) -> torch.Tensor | None:
        """The current episode's force limit (N) per batch element (None before the first step)."""
        return self._limit

    def _height_step(self, pressing: torch.Tensor) -> torch.Tensor:
        """The next normal displacement dz (m, negative presses) of the configured height controller."""
        c = self.config
        if c.height_control == "ft_loop":
            return self._unnormalise_dz(self._dz_normalised(self._queue, self._latent))
        if c.height_control == "open_loop":
            return self._z_target(self._step + 1) - self._z_cmd
        state = self._admittance  # Eq. (8) on the force error (pressing minus target; positive moves away)
        law = state["law"]
        error = (pressing - state["target"]).double().cpu().numpy()
        if c.height_control == "admittance":  # as written: the height follows the law's displacement
            x = law.step(error)
            return torch.as_tensor(x, dtype=pressing.dtype, device=pressing.device) - state["offset"]
        # Stable variant: approach until contact; in contact, move by the law's increment (state frozen outside).
        approach = pressing.cpu().numpy() < c.admittance_contact_force
        x1, x2 = np.broadcast_to(law.x1, error.shape).copy(), np.broadcast_to(law.x2, error.shape).copy()
        x = law.step(error)
        law.x1, law.x2 = np.where(approach, x1, law.x1), np.where(approach, x2, law.x2)
        dz = np.where(approach, -c.admittance_approach_speed / c.control_hz, x - x1)
        return torch.as_tensor(dz, dtype=pressing.dtype, device=pressing.device)

    def _observed_height(self, batch: dict) -> torch.Tensor:
        if OBS_STATE not in batch:
            raise KeyError(f"the open-loop baseline needs observation {OBS_STATE!r} (the TCP position)")
        return batch[OBS_STATE][:, 2].float().clone()

    def _start_admittance(self, exploration: torch.Tensor) -> None:
        from gym_adaptive_wiping.simulation import force_at_depth

        c = self.config
        damping = c.admittance_stable_damping if c.height_control == "admittance_stable" else c.admittance_damping
        gains = AdmittanceGains(c.admittance_mass, damping, c.admittance_stiffness, 1.0 / c.control_hz)
        target = [force_at_depth(e, c.admittance_target_depth) for e in exploration.cpu().numpy()]
        self._admittance = {
            "law": AdmittanceLaw(gains),
            "target": torch.tensor(target, dtype=exploration.dtype, device=exploration.device),
            "offset": torch.zeros(len(target), dtype=exploration.dtype, device=exploration.device),
        }

    def _z_target(self, step: int) -> torch.Tensor:
        return self._interpolate(self._z_waypoints, step)

    @property
    def admittance_target(self) -> torch.Tensor | None:
        """The AC baselines' target force of the current episode (N), None for the other controllers."""
        return None if self._admittance is None else self._admittance["target"]

    def _planar_target(self, step: int) -> torch.Tensor:
        return self._interpolate(self._waypoints, step)

    def _interpolate(self, waypoints: torch.Tensor, step: int) -> torch.Tensor:
        """Waypoints (B, K, ...) at control step ``step``: linear between waypoints, held after the last."""
        c = self.config
        k = step / (c.control_hz * c.waypoint_period_s)
        k0 = min(int(math.floor(k)), c.num_waypoints - 1)
        k1 = min(k0 + 1, c.num_waypoints - 1)
        frac = min(max(k - k0, 0.0), 1.0)
        return (1 - frac) * waypoints[:, k0] + frac * waypoints[:, k1]

    # ---- analysis helpers -----------------------------------------------------------------------------
    @torch.no_grad()
    def sponge_latent(self, exploration: torch.Tensor | np.ndarray) -> torch.Tensor:
        x = torch.as_tensor(np.asarray(exploration, dtype=np.float32))
        if x.dim() == 2:
            x = x[None]
        return self.sponge_vae.latent_mean(x)
