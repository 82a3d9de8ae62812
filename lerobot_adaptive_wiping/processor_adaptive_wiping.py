"""Processors of the ``adaptive_wiping`` policy.

LeRobot's default steps (rename, batch, device; the normaliser is IDENTITY for every feature: the paper's
[0, 0.9] normalisation lives in the model with its statistics, see the config) plus one step of ours:
``adaptive_wiping_ft_guard``, which rejects non-finite FT samples before they reach the network (the last
finite reading is held, and a counter is logged), so a NaN from a dropped sensor sample never propagates.
"""

from __future__ import annotations

import logging
from dataclasses import dataclass, field

import torch
from lerobot.processor import ObservationProcessorStep, ProcessorStepRegistry
from lerobot.processor.factory import make_default_policy_processor_steps, make_policy_processor_pipelines

from .configuration_adaptive_wiping import AdaptiveWipingConfig
from .data.features import OBS_FT, OBS_FT_HISTORY

logger = logging.getLogger(__name__)


@ProcessorStepRegistry.register("adaptive_wiping_ft_guard")
@dataclass
class FTGuardStep(ObservationProcessorStep):
    """Replace non-finite values of the FT observations with the last finite reading (zeros before any)."""

    keys: tuple[str, ...] = (OBS_FT, OBS_FT_HISTORY)
    rejected: int = field(default=0, init=False)
    _last: dict = field(default_factory=dict, init=False, repr=False)

    def observation(self, observation):
        out = dict(observation)
        for key in self.keys:
            value = out.get(key)
            if not isinstance(value, torch.Tensor):
                continue
            finite = torch.isfinite(value)
            if finite.all():
                if key == OBS_FT:
                    self._last[key] = value.detach().clone()
                continue
            held = self._last.get(key)
            if held is None or held.shape != value.shape:
                held = torch.zeros_like(value)
            out[key] = torch.where(finite, value, held)
            self.rejected += int((~finite).sum())
            logger.warning(
                "adaptive_wiping_ft_guard: %d non-finite value(s) in %s held (total %d)",
                int((~finite).sum()),
                key,
                self.rejected,
            )
            if key == OBS_FT:
                self._last[key] = out[key].detach().clone()
        return out

    def reset(self) -> None:
        self._last = {}

    def get_config(self) -> dict:
        return {"keys": list(self.keys)}

    def transform_features(self, features):
        return features


def make_adaptive_wiping_pre_post_processors(config: AdaptiveWipingConfig, dataset_stats: dict | None = None):
    s = make_default_policy_processor_steps(config, dataset_stats)
    return make_policy_processor_pipelines(
        input_steps=[s.rename_observations, s.add_batch_dim, FTGuardStep(), s.to_device, s.normalize],
        output_steps=[s.unnormalize, s.to_cpu],
    )
