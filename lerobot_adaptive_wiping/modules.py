"""The networks of the paper (Section III) and the pre-processing they share in training and deployment."""

from __future__ import annotations

import numpy as np
import torch
from scipy import signal
from torch import nn
from torch.nn import functional as F


class RangeNormalizer(nn.Module):
    """Per-channel min/max mapping to [low, high] (the paper: [0.0, 0.9]); statistics are buffers."""

    def __init__(self, channels: int, low: float = 0.0, high: float = 0.9):
        super().__init__()
        self.low, self.high = float(low), float(high)
        self.register_buffer("minimum", torch.zeros(channels))
        self.register_buffer("maximum", torch.ones(channels))

    def fit(self, minimum, maximum) -> None:
        lo = torch.as_tensor(np.asarray(minimum, dtype=np.float32)).reshape(-1)
        hi = torch.as_tensor(np.asarray(maximum, dtype=np.float32)).reshape(-1)
        if lo.shape != self.minimum.shape or hi.shape != self.maximum.shape:
            raise ValueError(f"normaliser expects {self.minimum.numel()} channels, got {lo.numel()} / {hi.numel()}")
        if not (torch.isfinite(lo).all() and torch.isfinite(hi).all()):
            raise ValueError("normalisation statistics must be finite")
        self.minimum.copy_(lo)
        self.maximum.copy_(torch.maximum(hi, lo + 1e-6))  # a constant channel maps to `low`

    def forward(self, x: torch.Tensor, clip: bool = False) -> torch.Tensor:
        y = self.low + (self.high - self.low) * (x - self.minimum) / (self.maximum - self.minimum)
        return y.clamp(self.low, self.high) if clip else y

    def inverse(self, y: torch.Tensor) -> torch.Tensor:
        return self.minimum + (y - self.low) * (self.maximum - self.minimum) / (self.high - self.low)


class SpongeVAE(nn.Module):
    """phi_sponge / theta_sponge: a VAE on the (400, 6) exploratory FT trajectory.

    Encoder: per-frame FC (6 -> 5) + ReLU, flatten, FC -> mean and log-variance of the latent.
    Decoder: FC (latent -> 400 x 5) + ReLU + dropout, reshape, per-frame FC (5 -> 6).
    """

    def __init__(
        self,
        length: int,
        channels: int,
        frame_hidden: int,
        latent: int,
        dropout: float,
        norm_range=(0.0, 0.9),
        filter_cutoff_hz: float | None = None,
        sample_hz: float = 100.0,
    ):
        super().__init__()
        self.length, self.channels, self.frame_hidden, self.latent = length, channels, frame_hidden, latent
        self.enc_frame = nn.Linear(channels, frame_hidden)
        self.enc_out = nn.Linear(length * frame_hidden, 2 * latent)
        self.dec_in = nn.Linear(latent, length * frame_hidden)
        self.dec_dropout = nn.Dropout(dropout)
        self.dec_frame = nn.Linear(frame_hidden, channels)
        self.normalizer = RangeNormalizer(channels, *norm_range)
        self.sos = None if filter_cutoff_hz is None else signal.butter(2, filter_cutoff_hz, fs=sample_hz, output="sos")

    def preprocess(self, exploration: torch.Tensor) -> torch.Tensor:
        """Zero-phase low-pass (the whole trajectory is known), then normalise: (B, 400, 6) -> same."""
        x = exploration
        if self.sos is not None:
            filtered = signal.sosfiltfilt(self.sos, x.detach().cpu().double().numpy(), axis=-2)
            x = torch.as_tensor(filtered.copy(), dtype=exploration.dtype, device=exploration.device)
        return self.normalizer(x)

    def encode(self, x_norm: torch.Tensor) -> tuple[torch.Tensor, torch.Tensor]:
        h = F.relu(self.enc_frame(x_norm)).flatten(1)
        mean, logvar = self.enc_out(h).chunk(2, dim=-1)
        return mean, logvar.clamp(-20.0, 10.0)

    def decode(self, z: torch.Tensor) -> torch.Tensor:
        h = self.dec_dropout(F.relu(self.dec_in(z))).view(-1, self.length, self.frame_hidden)
        return self.dec_frame(h)

    def forward(self, x_norm: torch.Tensor):
        mean, logvar = self.encode(x_norm)
        z = mean + torch.randn_like(mean) * torch.exp(0.5 * logvar) if self.training else mean
        return self.decode(z), mean, logvar

    def latent_mean(self, exploration: torch.Tensor) -> torch.Tensor:
        """What deployment uses: the mean of q(z | exploration)."""
        return self.encode(self.preprocess(exploration))[0]


class TrajectoryDecoder(nn.Module):
    """theta_traj: dropout + one FC layer from the sponge latent to the normalised waypoints.

    ``channels`` = 2: the planar (x, y) motion (the paper's method); 3: (x, y, z), the open-loop baseline.
    """

    def __init__(self, latent: int, num_waypoints: int, dropout: float, channels: int = 2):
        super().__init__()
        self.num_waypoints, self.channels = num_waypoints, channels
        self.dropout = nn.Dropout(dropout)
        self.fc = nn.Linear(latent, channels * num_waypoints)

    def forward(self, z: torch.Tensor) -> torch.Tensor:
        return self.fc(self.dropout(z)).view(-1, self.num_waypoints, self.channels)


class CausalConvBlock(nn.Module):
    def __init__(self, c_in: int, c_out: int, kernel: int, dilation: int, dropout: float):
        super().__init__()
        self.pad = (kernel - 1) * dilation
        self.conv = nn.Conv1d(c_in, c_out, kernel, dilation=dilation)
        self.dropout = nn.Dropout(dropout)
        self.skip = nn.Conv1d(c_in, c_out, 1) if c_in != c_out else nn.Identity()

    def forward(self, x: torch.Tensor) -> torch.Tensor:  # (B, C, T)
        y = self.conv(F.pad(x, (self.pad, 0)))
        return F.relu(self.dropout(F.relu(y)) + self.skip(x))


class FTLoop(nn.Module):
    """phi_ft + theta_height: causal TCN over the FT window -> Z_ft, then an MLP on [Z_sponge, Z_ft] -> dz."""

    def __init__(
        self,
        in_channels: int,
        layers: int,
        channels: int,
        kernel: int,
        dropout: float,
        ft_latent: int,
        sponge_latent: int,
        hidden: int,
        height_dropout: float,
    ):
        super().__init__()
        blocks, c = [], in_channels
        for i in range(layers):
            blocks.append(CausalConvBlock(c, channels, kernel, 2**i, dropout))
            c = channels
        self.tcn = nn.Sequential(*blocks)
        self.to_latent = nn.Linear(channels, ft_latent)
        self.height = nn.Sequential(
            nn.Linear(sponge_latent + ft_latent, hidden), nn.ReLU(), nn.Dropout(height_dropout), nn.Linear(hidden, 1)
        )

    def forward(self, window: torch.Tensor, z_sponge: torch.Tensor) -> torch.Tensor:
        """window (B, T, C) normalised, oldest first -> normalised dz (B,)."""
        h = self.tcn(window.transpose(1, 2))[:, :, -1]
        z_ft = self.to_latent(h)
        return self.height(torch.cat([z_sponge, z_ft], dim=-1)).squeeze(-1)


class CausalFilter:
    """Causal Butterworth low-pass over an FT history window, started at rest on the window's first sample.

    Applied identically to the dataset's stored history in training and to the policy's own queue in
    deployment, so both see exactly the same filtered window.
    """

    def __init__(self, order: int, cutoff_hz: float | None, rate_hz: float):
        self.sos = None if cutoff_hz is None else signal.butter(order, cutoff_hz, fs=rate_hz, output="sos")
        self.zi = None if self.sos is None else signal.sosfilt_zi(self.sos)

    def __call__(self, history: torch.Tensor) -> torch.Tensor:  # (B, T, C)
        if self.sos is None:
            return history
        x = history.detach().cpu().double().numpy()
        zi = self.zi[:, None, :, None] * x[None, :, :1, :]  # (sections, B, 2, C): at rest on the first sample
        y, _ = signal.sosfilt(self.sos, x, axis=1, zi=zi)
        return torch.as_tensor(y, dtype=history.dtype, device=history.device)


def kl_divergence(mean: torch.Tensor, logvar: torch.Tensor) -> torch.Tensor:
    """Per-sample KL(q(z|x) || N(0, I)) summed over latent dimensions: (B,)."""
    return -0.5 * torch.sum(1 + logvar - mean.pow(2) - logvar.exp(), dim=-1)
