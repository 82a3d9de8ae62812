"""One resolution rule for sponges, surfaces and sensors: a preset name, a parameter dict, or the dataclass."""

from __future__ import annotations

import json
from dataclasses import fields


def resolve(spec, cls, presets: dict, what: str, required: tuple[str, ...] = ()):
    """``spec`` as an instance of the frozen dataclass ``cls``; errors name ``what`` and the accepted values."""
    if isinstance(spec, cls):
        return spec
    if isinstance(spec, str):
        if spec not in presets:
            raise ValueError(f"unknown {what} {spec!r}; expected one of {sorted(presets)} or a parameter dict")
        return presets[spec]
    if isinstance(spec, dict):
        allowed = {f.name for f in fields(cls)}
        unknown = set(spec) - allowed
        if unknown:
            raise ValueError(f"unknown {what} parameter(s) {sorted(unknown)}; expected keys from {sorted(allowed)}")
        missing = set(required) - set(spec)
        if missing:
            raise ValueError(f"{what} parameters missing {sorted(missing)}; got {spec}")
        return cls(**spec)
    raise TypeError(f"{what} must be a name, a dict or {cls.__name__}, got {type(spec).__name__}")


def parse_spec(value, what: str):
    """A command-line spec: a preset name, or a JSON object of parameters; non-strings pass through.

    ``what`` names the option in the error (e.g. ``"env.sponge"`` or ``"--surface"``).
    """
    if not isinstance(value, str):
        return value
    text = value.strip()
    if text.startswith("{"):
        try:
            return json.loads(text)
        except json.JSONDecodeError as exc:
            raise ValueError(f"{what}: invalid JSON parameters {value!r}: {exc}") from exc
    return text
