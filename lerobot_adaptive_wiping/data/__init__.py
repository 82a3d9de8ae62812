"""Dataset schemas, simulated generation and the ``adaptive-wiping-data`` command."""
