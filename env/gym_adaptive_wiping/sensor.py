"""Force-torque sensor models: an ideal sensor (pre-training variant) and a realistic one (deployment).

MuJoCo's sensors are noise-free. A real FT sensor has noise, a calibration (gain) error, an internal
low-pass filter, bias and drift that the tare does not remove, dropped readings and spikes. The sensor
model acts on the raw 100 Hz samples in the sensor's own (tool) frame, before the tare, so the tare
itself is taken from noisy readings like on a robot. Every random draw comes from a seeded generator.

Presets: ``ideal`` (the pre-training simulation) and ``deployment`` (the "real robot" the demonstrations
and evaluations run on; the sim-to-real gap the pre-trained sponge encoder must bridge).
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass, fields

import numpy as np
from scipy import signal

from .specs import resolve

SAMPLE_HZ = 100.0


@dataclass(frozen=True)
class FTSensorParams:
    """Sensor imperfections; all default to off.

    Attributes:
        noise_std: Gaussian noise on each force axis per 100 Hz sample, N.
        torque_noise_std: Gaussian noise on each torque axis per sample, N m.
        gain_error: std of a per-episode relative calibration error, drawn per axis.
        lowpass_hz: cutoff of the sensor's internal 2nd-order Butterworth low-pass at 100 Hz, or None.
        bias: constant offset on the tool-axis force that appears after the tare, N (positive reads pressing).
        drift: slow drift of the tool-axis force after the tare, N/s.
        dropout_prob: probability that a sample is lost.
        dropout_mode: a lost sample is delivered as the last good value ("hold") or as NaN ("nan").
        spike_prob: probability of a spike on a sample.
        spike_magnitude: spike size on the tool-axis force, N (random sign).
    """

    noise_std: float = 0.0
    torque_noise_std: float = 0.0
    gain_error: float = 0.0
    lowpass_hz: float | None = None
    bias: float = 0.0
    drift: float = 0.0
    dropout_prob: float = 0.0
    dropout_mode: str = "hold"
    spike_prob: float = 0.0
    spike_magnitude: float = 0.0

    def __post_init__(self) -> None:
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name in ("dropout_mode", "lowpass_hz"):
                continue
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"sensor.{f.name} must be a finite number, got {value!r}")
        for name in ("noise_std", "torque_noise_std", "gain_error", "spike_magnitude"):
            if getattr(self, name) < 0:
                raise ValueError(f"sensor.{name} must be >= 0, got {getattr(self, name)}")
        for name in ("dropout_prob", "spike_prob"):
            if not 0.0 <= getattr(self, name) <= 1.0:
                raise ValueError(f"sensor.{name} must be a probability in [0, 1], got {getattr(self, name)}")
        if self.dropout_mode not in ("hold", "nan"):
            raise ValueError(f"sensor.dropout_mode must be 'hold' or 'nan', got {self.dropout_mode!r}")
        if self.lowpass_hz is not None and not 0 < self.lowpass_hz < SAMPLE_HZ / 2:
            raise ValueError(f"sensor.lowpass_hz must be in (0, {SAMPLE_HZ / 2}) or None, got {self.lowpass_hz}")

    @property
    def is_ideal(self) -> bool:
        return self == FTSensorParams()

    def to_dict(self) -> dict:
        return asdict(self)


SENSOR_PRESETS: dict[str, FTSensorParams] = {
    "ideal": FTSensorParams(),
    # A typical 6-axis sensor on a UR-class arm: ~0.2 N noise, 2 % calibration spread, 25 Hz internal filter.
    "deployment": FTSensorParams(noise_std=0.2, torque_noise_std=0.004, gain_error=0.02, lowpass_hz=25.0),
}


def get_sensor(spec: str | dict | FTSensorParams) -> FTSensorParams:
    """A sensor model from a preset name, a parameter dict or FTSensorParams."""
    return resolve(spec, FTSensorParams, SENSOR_PRESETS, "sensor")


class FTSensor:
    """Stateful sensor: ``reset`` once per episode, then ``read`` blocks of raw samples in order."""

    def __init__(self, params: FTSensorParams):
        self.params = params
        self.sos = (
            signal.butter(2, params.lowpass_hz, fs=SAMPLE_HZ, output="sos") if params.lowpass_hz is not None else None
        )
        self.rng = np.random.default_rng(0)
        self.reset(np.random.default_rng(0))

    def reset(self, rng: np.random.Generator) -> None:
        self.rng = rng
        p = self.params
        self.gain = 1.0 + p.gain_error * rng.standard_normal(6) if p.gain_error > 0 else np.ones(6)
        self.zi = None
        self.last = None
        self.t = 0.0
        self.tared_at = None  # bias and drift start when the tare is taken

    def mark_tare(self) -> None:
        self.tared_at = self.t

    def read(self, raw_tool: np.ndarray) -> np.ndarray:
        """Apply the sensor to (n, 6) raw samples in the tool frame; returns what the sensor delivers."""
        p = self.params
        n = len(raw_tool)
        times = self.t + np.arange(1, n + 1) / SAMPLE_HZ
        self.t = float(times[-1])
        if p.is_ideal:
            return raw_tool
        out = raw_tool * self.gain
        if self.sos is not None:
            if self.zi is None:
                self.zi = signal.sosfilt_zi(self.sos)[:, :, None] * out[0][None, None, :]
            out, self.zi = signal.sosfilt(self.sos, out, axis=0, zi=self.zi)
        if p.noise_std > 0 or p.torque_noise_std > 0:
            scale = np.array([p.noise_std] * 3 + [p.torque_noise_std] * 3)
            out = out + self.rng.standard_normal((n, 6)) * scale
        if self.tared_at is not None and (p.bias or p.drift):
            # The tool z axis points into the surface: pressing pushes the flange force along -z (tool frame
            # reading of the flange on the tool is +z), so "reads as pressing" means +z here.
            out[:, 2] += p.bias + p.drift * np.clip(times - self.tared_at, 0.0, None)
        if p.spike_prob > 0:
            hit = self.rng.random(n) < p.spike_prob
            out[hit, 2] += p.spike_magnitude * self.rng.choice([-1.0, 1.0], size=int(hit.sum()))
        if p.dropout_prob > 0:
            lost = self.rng.random(n) < p.dropout_prob
            for i in np.flatnonzero(lost):  # in order, so a run of lost samples holds the last good one
                previous = out[i - 1] if i > 0 else self.last
                out[i] = np.nan if p.dropout_mode == "nan" or previous is None else previous
        self.last = out[-1].copy()
        return out
