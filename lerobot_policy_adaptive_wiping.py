import lerobot_adaptive_wiping  # noqa: F401  (lerobot imports this distribution-named module to register the plugin)
