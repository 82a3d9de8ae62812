"""Scenario files: which sponges, surfaces and env settings (faults included) a benchmark evaluates.

A scenario file is JSON or YAML::

    {"description": "...",
     "defaults": {"env": {"sensor": "deployment"}},          # optional, merged into every scenario
     "scenarios": [
        {"sponges": ["normal", "s1f1"], "surfaces": ["low", "high"]},   # a grid: every pair
        {"name": "noisy", "sponges": ["s2f1"], "surfaces": ["low", "high"],  # "noisy | s2f1/low", ...
         "env": {"sensor": {"noise_std": 1.0}}},
        {"name": "soft on a steep table", "sponge": {"stiffness": 250, "friction": 0.6, "width": 0.12},
         "surface": {"family": "table", "height_offset": -0.02, "tilt_deg": 8},
         "env": {"sensor": {"noise_std": 1.0}, "ft_latency_steps": 1}, "reference_force": 9.5}
     ]}

``sponge`` is a name of ``NAMED_SPONGES`` or a parameter object; ``surface`` a name of ``NAMED_SURFACES`` or
a parameter object; ``env`` any ``WipingEnvParams`` fields except the sponge/surface/control rate (faults:
``sensor`` parameters, ``ft_latency_steps``); ``reference_force`` (N) overrides the reference, which is
otherwise the demonstrator's mean force with that sponge on the demonstration table. Every error names the
file, the entry (``scenarios[3]``) and the field; JSON syntax errors also the line and column.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

from gym_adaptive_wiping import get_sponge, get_surface
from gym_adaptive_wiping.config import WipingEnvParams
from gym_adaptive_wiping.sensor import get_sensor

ENTRY_KEYS = {"name", "sponge", "sponges", "surface", "surfaces", "env", "reference_force", "tags"}
RESERVED_ENV = {"sponge", "surface", "control_hz", "metrics_path", "render_width", "render_height"}


class ScenarioError(ValueError):
    """A scenario file is invalid; the message names the file, the entry and the field."""


@dataclass(frozen=True)
class Scenario:
    name: str
    sponge: object  # a name or a parameter dict
    surface: object
    env: dict = field(default_factory=dict)
    reference_force: float | None = None
    tags: tuple = ()

    @property
    def sponge_name(self) -> str:
        return sponge_label(self.sponge)

    @property
    def surface_name(self) -> str:
        return surface_label(self.surface)

    def to_dict(self) -> dict:
        return {
            "name": self.name,
            "sponge": self.sponge,
            "surface": self.surface,
            "env": self.env,
            "reference_force": self.reference_force,
            "tags": list(self.tags),
        }


def sponge_label(spec) -> str:
    """The sponge's name, or its parameters for a custom one (k380-mu0.8-w0.1)."""
    s = get_sponge(spec)
    return s.name if s.name != "custom" else f"k{s.stiffness:g}-mu{s.friction:g}-w{s.width:g}"


def surface_label(spec) -> str:
    """The surface's name, or its parameters for a custom one (table-0.02m+3deg)."""
    s = get_surface(spec)
    return s.name if s.name != "custom" else f"{s.family}{s.height_offset:+g}m{s.tilt_deg:+g}deg"


def _read(path: Path) -> dict:
    text = path.read_text()
    if path.suffix.lower() in (".yaml", ".yml"):
        import yaml

        try:
            data = yaml.safe_load(text)
        except yaml.YAMLError as exc:
            raise ScenarioError(f"{path}: invalid YAML: {exc}") from exc
    else:
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ScenarioError(f"{path}: invalid JSON at line {exc.lineno}, column {exc.colno}: {exc.msg}") from exc
    if not isinstance(data, dict) or not isinstance(data.get("scenarios"), list) or not data["scenarios"]:
        raise ScenarioError(f"{path}: expected an object with a non-empty 'scenarios' list")
    unknown = set(data) - {"description", "defaults", "scenarios"}
    if unknown:
        raise ScenarioError(f"{path}: unknown top-level key(s) {sorted(unknown)}")
    return data


def _check_env(where: str, env) -> dict:
    if not isinstance(env, dict):
        raise ScenarioError(f"{where}.env: expected an object of env parameters, got {env!r}")
    reserved = set(env) & RESERVED_ENV
    if reserved:
        raise ScenarioError(
            f"{where}.env: {sorted(reserved)} cannot be set here (use sponge/surface; the rate is the policy's)"
        )
    try:
        WipingEnvParams().updated(**env)
        if "sensor" in env:
            get_sensor(env["sensor"])
    except (TypeError, ValueError, KeyError) as exc:
        raise ScenarioError(f"{where}.env: {exc}") from exc
    return dict(env)


def load_scenarios(path: str | Path) -> list[Scenario]:
    """Parse and validate a scenario file; grids are expanded (sponges outer, surfaces inner)."""
    path = Path(path)
    if not path.is_file():
        raise ScenarioError(f"scenario file {path} does not exist")
    data = _read(path)
    defaults = data.get("defaults") or {}
    if not isinstance(defaults, dict) or set(defaults) - {"env"}:
        raise ScenarioError(f"{path}: 'defaults' may only hold 'env', got {defaults!r}")
    default_env = _check_env(f"{path}: defaults", defaults.get("env", {}))
    out: list[Scenario] = []
    for i, entry in enumerate(data["scenarios"]):
        where = f"{path}: scenarios[{i}]"
        if not isinstance(entry, dict):
            raise ScenarioError(f"{where}: expected an object, got {entry!r}")
        unknown = set(entry) - ENTRY_KEYS
        if unknown:
            raise ScenarioError(f"{where}: unknown field(s) {sorted(unknown)}; expected from {sorted(ENTRY_KEYS)}")
        sponges = _one_or_many(where, entry, "sponge", "sponges", get_sponge)
        surfaces = _one_or_many(where, entry, "surface", "surfaces", get_surface)
        env = {**default_env, **_check_env(where, entry.get("env", {}))}
        ref = entry.get("reference_force")
        if ref is not None and (not isinstance(ref, (int, float)) or isinstance(ref, bool) or not ref > 0):
            raise ScenarioError(f"{where}.reference_force: expected a positive number (N), got {ref!r}")
        tags = entry.get("tags", [])
        if not isinstance(tags, list) or not all(isinstance(t, str) for t in tags):
            raise ScenarioError(f"{where}.tags: expected a list of strings, got {tags!r}")
        grid = len(sponges) * len(surfaces) > 1
        for sponge in sponges:
            for surface in surfaces:
                name = f"{sponge_label(sponge)}/{surface_label(surface)}"
                if "name" in entry:  # a grid's name prefixes each of its scenarios
                    name = f"{entry['name']} | {name}" if grid else str(entry["name"])
                out.append(Scenario(name, sponge, surface, env, None if ref is None else float(ref), tuple(tags)))
    names = [s.name for s in out]
    duplicates = sorted({n for n in names if names.count(n) > 1})
    if duplicates:
        raise ScenarioError(f"{path}: duplicate scenario name(s) {duplicates}; give each a distinct 'name'")
    return out


def _one_or_many(where: str, entry: dict, one: str, many: str, resolve) -> list:
    """The entry's ``one`` value or ``many`` list, each checked by ``resolve`` (errors name the field)."""
    if (one in entry) == (many in entry):
        raise ScenarioError(f"{where}: give exactly one of {one!r} or {many!r}")
    if one in entry:
        values, names = [entry[one]], [one]
    else:
        values = entry[many]
        if not isinstance(values, list) or not values:
            raise ScenarioError(f"{where}.{many}: expected a non-empty list, got {values!r}")
        names = [f"{many}[{j}]" for j in range(len(values))]
    for value, name in zip(values, names, strict=True):
        try:
            resolve(value)
        except (TypeError, ValueError, KeyError) as exc:
            raise ScenarioError(f"{where}.{name}: {exc}") from exc
    return values
