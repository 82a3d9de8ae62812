"""Soft-contact sponge models: the paper's 10 named sponges, custom ones, and domain randomisation.

A sponge is a rigid box whose contact with the environment is soft (MuJoCo's solref/solimp), as in the
paper. ``stiffness`` is MuJoCo's negative-form solref stiffness (a reference acceleration per metre, 1/s^2;
the paper calls it N/m, which it is not), ``damping`` the negative-form solref damping, ``width`` the solimp
width in metres and ``friction`` the sliding friction coefficient. The force a sponge produces at a given
compression depends on the robot's inertia too (SIM.md section 2.1), so the named sponges are calibrated
by measured force (``benchmarks/calibrate_sponges.py`` prints the table), not by parameter value.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from .specs import resolve

# solimp (dmin, dmax, width, midpoint, power): dmin/dmax as robosuite's wiping tool, width per sponge.
SOLIMP_DMIN = 0.2
SOLIMP_DMAX = 0.9
SOLIMP_MID = 0.5
SOLIMP_POWER = 2.0
# Damping defaults to 0.5 * sqrt(k): low damping keeps friction dilation small (SIM.md section 2.5).
DEFAULT_DAMPING_RATIO = 0.5


@dataclass(frozen=True)
class SpongeParams:
    """Physical parameters of one sponge.

    Attributes:
        stiffness: solref stiffness k in 1/s^2 (negative form), > 0.
        friction: sliding friction coefficient mu, >= 0.
        width: solimp width in metres (the depth over which impedance ramps from dmin to dmax), > 0.
        damping: solref damping b (negative form), >= 0; None means 0.5 * sqrt(stiffness).
        name: a label for reports; "custom" when built from parameters.
    """

    stiffness: float
    friction: float
    width: float = 0.1
    damping: float | None = None
    name: str = "custom"

    def __post_init__(self) -> None:
        for field_name, value in (("stiffness", self.stiffness), ("friction", self.friction), ("width", self.width)):
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"sponge.{field_name} must be a finite number, got {value!r}")
        if self.stiffness <= 0:
            raise ValueError(f"sponge.stiffness must be > 0 (solref stiffness in 1/s^2), got {self.stiffness}")
        if self.friction < 0:
            raise ValueError(f"sponge.friction must be >= 0, got {self.friction}")
        if not 0 < self.width <= 1.0:
            raise ValueError(f"sponge.width must be in (0, 1] metres (solimp width), got {self.width}")
        if self.damping is not None and (not math.isfinite(self.damping) or self.damping < 0):
            raise ValueError(f"sponge.damping must be >= 0 or None, got {self.damping}")

    @property
    def solref(self) -> tuple[float, float]:
        """Negative-form solref (-k, -b)."""
        b = DEFAULT_DAMPING_RATIO * math.sqrt(self.stiffness) if self.damping is None else self.damping
        return (-float(self.stiffness), -float(b))

    @property
    def solimp(self) -> tuple[float, float, float, float, float]:
        return (SOLIMP_DMIN, SOLIMP_DMAX, float(self.width), SOLIMP_MID, SOLIMP_POWER)

    def as_vector(self) -> np.ndarray:
        """(stiffness, friction, width, damping) as float32, the per-episode dataset feature."""
        return np.array([self.stiffness, self.friction, self.width, -self.solref[1]], dtype=np.float32)

    def to_dict(self) -> dict:
        return asdict(self)


# Stiffness levels s1 < s2 < s3 and friction levels f1 < f2 < f3 of the paper's custom sponges. Chosen so
# that the demonstration press (20 mm, the end of the exploratory press) spans about 10-40 N like the
# paper's reference table; the measured forces are printed by benchmarks/calibrate_sponges.py.
# Stiffer levels also narrow the solimp width (impedance ramps up sooner), as real denser foams do.
STIFFNESS_LEVELS = {1: (600.0, 0.10), 2: (800.0, 0.09), 3: (1000.0, 0.08)}  # (stiffness, width)
FRICTION_LEVELS = {1: 0.3, 2: 1.0, 3: 2.0}

NAMED_SPONGES: dict[str, SpongeParams] = {
    "normal": SpongeParams(stiffness=380.0, friction=0.8, width=0.1, name="normal"),
    **{
        f"s{s}f{f}": SpongeParams(stiffness=k, friction=mu, width=w, name=f"s{s}f{f}")
        for s, (k, w) in STIFFNESS_LEVELS.items()
        for f, mu in FRICTION_LEVELS.items()
    },
}


def get_sponge(spec: str | dict | SpongeParams) -> SpongeParams:
    """A sponge from a name, a parameter dict or SpongeParams; a clear error for anything else."""
    return resolve(spec, SpongeParams, NAMED_SPONGES, "sponge", required=("stiffness", "friction"))


@dataclass(frozen=True)
class SpongeRanges:
    """Domain-randomisation ranges. Stiffness is sampled log-uniformly, friction and width uniformly.

    ``paper()`` are the paper's ranges. ``scene()`` is our measured narrowing for this scene (default):
    below k ~ 50 the sponge gives under 2 N at the full 20 mm exploratory press and bottoms out on the
    backing plate (no stiffness information left in the trajectory), and friction above 2.5 on hard
    sponges exceeds what the UR5e wrist servos (28 N m) can hold while sliding.
    """

    stiffness: tuple[float, float]
    friction: tuple[float, float]
    width: tuple[float, float]

    @classmethod
    def paper(cls) -> SpongeRanges:
        return cls(stiffness=(0.5, 1000.0), friction=(0.0, 3.5), width=(0.02, 0.3))

    @classmethod
    def scene(cls) -> SpongeRanges:
        return cls(stiffness=(50.0, 1000.0), friction=(0.0, 2.5), width=(0.05, 0.3))

    def sample(self, rng: np.random.Generator) -> SpongeParams:
        lo, hi = self.stiffness
        k = float(math.exp(rng.uniform(math.log(lo), math.log(hi))))
        return SpongeParams(
            stiffness=k,
            friction=float(rng.uniform(*self.friction)),
            width=float(rng.uniform(*self.width)),
            name="random",
        )


def sponge_ranges(name: str) -> SpongeRanges:
    if name == "paper":
        return SpongeRanges.paper()
    if name == "scene":
        return SpongeRanges.scene()
    raise ValueError(f"unknown sponge_ranges {name!r}; expected 'scene' or 'paper'")


# Training sponges of the multi-sponge demonstrations: the presets' neighbourhood of the exploration range.
NOVEL_RANGES = SpongeRanges(stiffness=(200.0, 1000.0), friction=(0.2, 2.2), width=(0.07, 0.12))
NOVEL_MIN_DISTANCE = 0.15  # in (log k / log(1000/200), mu / 2, w / 0.05) units


def novel_sponges(n: int, seed: int = 0, min_distance: float = NOVEL_MIN_DISTANCE) -> list[SpongeParams]:
    """``n`` sponges drawn (seeded) from ``NOVEL_RANGES`` and rejected when within ``min_distance`` of a named
    preset: demonstration sponges that are none of the evaluation sponges. The first ``m`` of ``n`` are the
    same for every ``n >= m`` (8 / 16 / 24 demonstrations nest)."""
    if not isinstance(n, int) or n < 1:
        raise ValueError(f"number of novel sponges must be a positive integer, got {n!r}")
    r = NOVEL_RANGES

    def coords(sp: SpongeParams) -> np.ndarray:
        return np.array(
            [math.log(sp.stiffness) / math.log(r.stiffness[1] / r.stiffness[0]), sp.friction / 2.0, sp.width / 0.05]
        )

    presets = np.stack([coords(sp) for sp in NAMED_SPONGES.values()])
    rng = np.random.default_rng([seed, 7919])
    out: list[SpongeParams] = []
    while len(out) < n:
        sp = r.sample(rng)
        if np.linalg.norm(presets - coords(sp), axis=1).min() >= min_distance:
            i = len(out)
            out.append(
                SpongeParams(
                    stiffness=round(sp.stiffness, 1),
                    friction=round(sp.friction, 3),
                    width=round(sp.width, 4),
                    name=f"novel{i}",
                )
            )
    return out
