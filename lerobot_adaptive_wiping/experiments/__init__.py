"""The paper's experiments in simulation: scenario files, the benchmark runner, metrics and the report.

``adaptive-wiping-bench run`` evaluates checkpoints over a scenario file; ``adaptive-wiping-bench report``
turns the episode records into REPORT.md, summary.json and figures (see ``cli.py``).
"""
