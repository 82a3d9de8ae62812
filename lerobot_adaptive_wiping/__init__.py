"""LeRobot plugin: adaptive sponge wiping with force-torque feedback (Tsuji et al., "Adaptive Wiping").

Importing this package registers, with LeRobot, the ``adaptive_wiping`` policy type (config, policy and
processors) and the ``adaptive_wiping`` env type, and the ``gym_adaptive_wiping/*`` gymnasium ids. LeRobot
imports it automatically through the distribution ``lerobot_policy_adaptive_wiping``.
"""

from .configuration_adaptive_wiping import AdaptiveWipingConfig
from .env_config import AdaptiveWipingEnvConfig
from .processor_adaptive_wiping import FTGuardStep, make_adaptive_wiping_pre_post_processors  # registers the step

__all__ = [
    "AdaptiveWipingConfig",
    "AdaptiveWipingEnvConfig",
    "FTGuardStep",
    "make_adaptive_wiping_pre_post_processors",
]
__version__ = "0.1.0"
