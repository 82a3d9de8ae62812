"""LeRobot plugin: adaptive sponge wiping with force-torque feedback (Tsuji et al., "Adaptive Wiping").

Importing this package registers the ``adaptive_wiping`` env type with LeRobot and the
``gym_adaptive_wiping/*`` gymnasium ids. LeRobot imports it automatically through the distribution
``lerobot_policy_adaptive_wiping``.
"""

from .env_config import AdaptiveWipingEnvConfig

__all__ = ["AdaptiveWipingEnvConfig"]
__version__ = "0.1.0"
