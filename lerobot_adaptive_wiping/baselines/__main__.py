"""Build an admittance-control (AC) baseline checkpoint from a trained ``adaptive_wiping`` policy.

The AC baseline keeps the policy's planar motion (trajectory decoder, sponge encoder) and replaces its
height control by the paper's Eq. (8) (``--variant paper``) or our stable fixed-target variant
(``--variant stable``). The result is an ordinary checkpoint folder: ``lerobot-eval --policy.path=<output>``.

  python -m lerobot_adaptive_wiping.baselines admittance --policy <pretrained_model> --output <folder>
"""

from __future__ import annotations

import argparse
import os
import shutil
import sys
from pathlib import Path

VARIANTS = {"paper": "admittance", "stable": "admittance_stable"}
CARD = """# Admittance-control baseline ({variant})

The paper's AC baseline (Tsuji et al., *Adaptive Wiping*, Eq. 8) as an `adaptive_wiping` checkpoint:
`height_control = "{control}"`, target force = the exploration's force at {depth_mm:g} mm of press, gains
M = {m} kg, B = {b} N s/m, K = {k} N/m, T = 1 / {hz} Hz. Planar motion from `{source}`.
{note}
Evaluate with `lerobot-eval --policy.path=<this folder> --env.type=adaptive_wiping`.
"""


def build_admittance(policy_path: str | Path, output: str | Path, variant: str = "paper") -> Path:
    """Write the AC checkpoint atomically (a hidden partial folder, then a rename); returns ``output``."""
    from lerobot_adaptive_wiping.configuration_adaptive_wiping import AdaptiveWipingConfig
    from lerobot_adaptive_wiping.modeling_adaptive_wiping import AdaptiveWipingPolicy

    if variant not in VARIANTS:
        raise ValueError(f"variant must be one of {sorted(VARIANTS)}, got {variant!r}")
    source, output = Path(policy_path), Path(output)
    if not (source / "config.json").is_file():
        raise FileNotFoundError(f"{source} is not a checkpoint folder (no config.json)")
    if output.exists():
        raise FileExistsError(f"output {output} already exists")
    config = AdaptiveWipingConfig.from_pretrained(source)
    if config.mode != "policy" or config.height_control != "ft_loop":
        raise ValueError(
            f"{source}: expected a trained FT-loop policy (mode 'policy', height_control 'ft_loop'), "
            f"got mode {config.mode!r}, height_control {config.height_control!r}"
        )
    policy = AdaptiveWipingPolicy.from_pretrained(source, config=config)
    policy.config.height_control = VARIANTS[variant]
    tmp = output.parent / f".{output.name}.partial-{os.getpid()}"
    shutil.rmtree(tmp, ignore_errors=True)
    try:
        policy.save_pretrained(tmp)
        for f in source.iterdir():  # the processors (with their statistics) are the source's
            if f.name.startswith(("policy_preprocessor", "policy_postprocessor")):
                shutil.copy2(f, tmp / f.name)
        c = policy.config
        note = (
            "\nThis is **not** the paper's law: the damping is raised so that the loop is stable on these sponges.\n"
            if variant == "stable"
            else "\nAs written, the law is stable only for contact stiffness below ~52 N/m at T = 0.4 s "
            "(FEASIBILITY.md).\n"
        )
        (tmp / "README.md").write_text(
            CARD.format(
                variant=variant,
                control=c.height_control,
                depth_mm=c.admittance_target_depth * 1000,
                m=c.admittance_mass,
                b=c.admittance_stable_damping if variant == "stable" else c.admittance_damping,
                k=c.admittance_stiffness,
                hz=c.control_hz,
                source=source,
                note=note,
            )
        )
        output.parent.mkdir(parents=True, exist_ok=True)
        os.replace(tmp, output)
    except BaseException:
        shutil.rmtree(tmp, ignore_errors=True)
        raise
    return output


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m lerobot_adaptive_wiping.baselines", description=__doc__)
    sub = parser.add_subparsers(dest="command", required=True)
    p = sub.add_parser("admittance", help="AC baseline checkpoint from a trained policy")
    p.add_argument("--policy", required=True, help="a trained adaptive_wiping pretrained_model folder")
    p.add_argument("--output", required=True, help="new checkpoint folder (must not exist)")
    p.add_argument("--variant", default="paper", choices=sorted(VARIANTS))
    args = parser.parse_args(argv)
    try:
        out = build_admittance(args.policy, args.output, args.variant)
    except (ValueError, FileNotFoundError, FileExistsError) as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2
    print(out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
