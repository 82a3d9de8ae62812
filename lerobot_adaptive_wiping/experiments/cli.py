"""``adaptive-wiping-bench``: the paper's experiments in simulation.

  run     evaluate methods (each LABEL=checkpoint[,checkpoint...], one checkpoint per training seed, globs
          allowed) over a scenario file (default: the paper's 40 scenarios) -> OUTPUT/episodes.jsonl, run.json
  report  REPORT.md, summary.json and figures from one or more runs
  plot    force, FT reading and TCP height of one scenario's traced episode, every method of a run (PNG)

Example:
  adaptive-wiping-bench run --method "Ours=outputs/ours/seed*/checkpoints/last/pretrained_model" \\
      --method "AC (stable)=outputs/ac_stable/seed1" --output outputs/bench
  adaptive-wiping-bench report --main outputs/bench --output results
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .scenarios import ScenarioError, load_scenarios

DEFAULT_SCENARIOS = Path(__file__).resolve().parents[2] / "configs" / "scenarios" / "paper_40.json"


def _positive_int(text: str) -> int:
    try:
        value = int(text)
    except ValueError:
        value = 0
    if value < 1:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {text!r}")
    return value


def cmd_run(args) -> int:
    from .runner import Method, run_benchmark

    scenarios = load_scenarios(args.scenarios)
    methods = [Method.parse(m) for m in args.method]
    labels = [m.label for m in methods]
    if len(set(labels)) != len(labels):
        raise ValueError(f"--method labels must be distinct, got {labels}")
    out = run_benchmark(
        methods, scenarios, args.output, args.episodes, args.num_workers, args.trace_episodes, str(args.scenarios)
    )
    print(f"{out}/episodes.jsonl")
    return 0


def cmd_report(args) -> int:
    from .report import build_report

    extra = {}
    for item in args.extra or []:
        if "=" not in item:
            raise ValueError(f"--extra expects TITLE=RUN_FOLDER, got {item!r}")
        title, run = item.split("=", 1)
        extra[title] = run
    print(
        build_report(args.main, args.output, args.unseen, args.ablations, extra, args.notes, args.timings, args.faults)
    )
    return 0


def cmd_plot(args) -> int:
    from .report import figure_episode
    from .runner import load_traces

    print(figure_episode(load_traces(args.run), args.scenario, args.output, args.method))
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="adaptive-wiping-bench",
        description=__doc__.splitlines()[0],
        epilog=__doc__,
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("run", help="evaluate checkpoints over a scenario file")
    p.add_argument("--method", action="append", required=True, help="LABEL=CHECKPOINT[,CHECKPOINT...] (globs ok)")
    p.add_argument("--scenarios", type=Path, default=DEFAULT_SCENARIOS, help="JSON or YAML scenario file")
    p.add_argument("--episodes", type=_positive_int, default=1, help="episodes per scenario and checkpoint")
    p.add_argument("--num-workers", type=_positive_int, default=2)
    p.add_argument("--trace-episodes", type=int, default=1, help="episodes of the first seed whose traces are kept")
    p.add_argument("--output", required=True, type=Path)
    p.set_defaults(func=cmd_run)
    p = sub.add_parser("report", help="REPORT.md + summary.json + figures")
    p.add_argument("--main", required=True, type=Path, help="run folder of the paper's scenarios")
    p.add_argument("--unseen", type=Path, help="run folder of unseen sponges/surfaces")
    p.add_argument("--ablations", type=Path, help="run folder of the Table IV ablations")
    p.add_argument("--extra", action="append", help="TITLE=RUN_FOLDER: another summary section")
    p.add_argument("--faults", type=Path, help="run folder of the fault matrix (configs/scenarios/faults.json)")
    p.add_argument("--notes", type=Path, help="a markdown file appended to the report (the diagnosis)")
    p.add_argument("--timings", type=Path, help="a text file of stage times, quoted in the report")
    p.add_argument("--output", required=True, type=Path)
    p.set_defaults(func=cmd_report)
    p = sub.add_parser("plot", help="one scenario's traced episode: force, FT reading, TCP height (PNG)")
    p.add_argument("--run", required=True, type=Path, help="a run folder of `run`")
    p.add_argument("--scenario", required=True, help="a scenario name, e.g. 's2f1/low'")
    p.add_argument("--method", action="append", help="only these method labels (default: all)")
    p.add_argument("--output", required=True, type=Path, help="PNG file to write")
    p.set_defaults(func=cmd_plot)
    return parser


def main(argv: list[str] | None = None) -> int:
    args = build_parser().parse_args(argv)
    try:
        return args.func(args)
    except (ScenarioError, ValueError, FileNotFoundError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
