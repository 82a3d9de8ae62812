"""MuJoCo UR5e sponge-wiping environment (gymnasium), for the lerobot_adaptive_wiping plugin.

Registered ids (``gym.make("gym_adaptive_wiping/<Task>-v0", **params)``):

* ``Wipe-v0``: the demonstration table (``inclined``) with the ``normal`` sponge.
* ``WipeLow-v0``, ``WipeHigh-v0``, ``WipeSloped-v0``, ``WipeWall-v0``: the paper's test surfaces.
* ``WipeRandomSponge-v0``: the demonstration table with a domain-randomised sponge each episode.

Any of them accepts every field of :class:`WipingEnvParams` as keyword arguments.
"""

from gymnasium.envs.registration import register, registry

from .config import WipingEnvParams, default_config
from .sponges import NAMED_SPONGES, SpongeParams, SpongeRanges, get_sponge
from .surfaces import NAMED_SURFACES, SurfaceSpec, get_surface
from .wiping_env import WipingEnv

__all__ = [
    "NAMED_SPONGES",
    "NAMED_SURFACES",
    "REGISTERED_TASKS",
    "SpongeParams",
    "SpongeRanges",
    "SurfaceSpec",
    "WipingEnv",
    "WipingEnvParams",
    "default_config",
    "get_sponge",
    "get_surface",
]

REGISTERED_TASKS = {
    "Wipe-v0": {"surface": "inclined", "sponge": "normal"},
    "WipeLow-v0": {"surface": "low", "sponge": "normal"},
    "WipeHigh-v0": {"surface": "high", "sponge": "normal"},
    "WipeSloped-v0": {"surface": "sloped", "sponge": "normal"},
    "WipeWall-v0": {"surface": "wall", "sponge": "normal"},
    "WipeRandomSponge-v0": {"surface": "inclined", "sponge": "random"},
}

for _task, _kwargs in REGISTERED_TASKS.items():
    _id = f"gym_adaptive_wiping/{_task}"
    if _id not in registry:  # re-import in vector-env workers must not warn
        register(id=_id, entry_point="gym_adaptive_wiping.wiping_env:WipingEnv", kwargs=dict(_kwargs))
