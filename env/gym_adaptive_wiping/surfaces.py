"""Wiping surfaces and the surface-aligned task frame.

Every surface belongs to a *family* (``table`` or ``wall``) whose nominal plane defines the task frame:
origin at the centre of the nominal wiping area, z along the nominal outward normal, x and y in the plane.
Actions, positions and force-torque readings are expressed in that frame, so one policy wipes tables and
the wall alike (the paper swapped axes by hand; here it is a property of the env). A surface's
``height_offset`` (metres along the nominal normal) and ``tilt`` (degrees about the task x axis) move the
real surface away from the nominal plane: they are the disturbances the policy must adapt to, and they
are never observed directly.

Named surfaces (numbers chosen here; the paper gives none):

=========  ==============  ===========  ====================================================
name       height offset   tilt         role
=========  ==============  ===========  ====================================================
inclined   0.00 m          +5 deg       the demonstration table
low        -0.03 m         0 deg        test table 3 cm lower
high       +0.03 m         0 deg        test table 3 cm higher
sloped     0.00 m          -5 deg       test table, 10 deg steeper relative to the demo table
wall       0.00 m          0 deg        vertical wall facing the robot
=========  ==============  ===========  ====================================================
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .specs import resolve

FAMILIES = ("table", "wall")

# Nominal task-frame origins in the world (robot base) frame, metres. The table area lies in front of
# the robot; the wall is 0.75 m in front of it. Chosen for comfortable UR5e reach.
TABLE_ORIGIN = np.array([0.0, 0.50, 0.10])
WALL_ORIGIN = np.array([0.0, 0.72, 0.40])
# Rotations task -> world (columns are the task axes in world coordinates).
TABLE_ROTATION = np.eye(3)
WALL_ROTATION = np.array([[1.0, 0.0, 0.0], [0.0, 0.0, -1.0], [0.0, 1.0, 0.0]])  # x=x, y=up, z=-y (towards robot)


@dataclass(frozen=True)
class SurfaceSpec:
    """One wiping surface.

    Attributes:
        family: "table" (horizontal nominal plane, tool pointing down) or "wall" (vertical, facing the robot).
        height_offset: displacement of the real surface along the nominal normal, metres, |offset| <= 0.05.
        tilt_deg: rotation of the real surface about the task x axis, degrees, |tilt| <= 20.
        name: label for reports.
    """

    family: str = "table"
    height_offset: float = 0.0
    tilt_deg: float = 0.0
    name: str = "custom"

    def __post_init__(self) -> None:
        if self.family not in FAMILIES:
            raise ValueError(f"surface.family must be one of {FAMILIES}, got {self.family!r}")
        for field_name, value in (("height_offset", self.height_offset), ("tilt_deg", self.tilt_deg)):
            if not isinstance(value, (int, float)) or not math.isfinite(value):
                raise ValueError(f"surface.{field_name} must be a finite number, got {value!r}")
        if abs(self.height_offset) > 0.05:
            raise ValueError(f"surface.height_offset must be within +-0.05 m, got {self.height_offset}")
        if abs(self.tilt_deg) > 20:
            raise ValueError(f"surface.tilt_deg must be within +-20 degrees, got {self.tilt_deg}")

    @property
    def task_origin(self) -> np.ndarray:
        return (TABLE_ORIGIN if self.family == "table" else WALL_ORIGIN).copy()

    @property
    def task_rotation(self) -> np.ndarray:
        return (TABLE_ROTATION if self.family == "table" else WALL_ROTATION).copy()

    @property
    def normal_task(self) -> np.ndarray:
        """Outward unit normal of the real surface, in the task frame."""
        t = math.radians(self.tilt_deg)
        return np.array([0.0, -math.sin(t), math.cos(t)])

    @property
    def rotation_world(self) -> np.ndarray:
        """Rotation of the real surface (x, y in plane, z outward normal) in the world frame."""
        t = math.radians(self.tilt_deg)
        rx = np.array([[1.0, 0.0, 0.0], [0.0, math.cos(t), -math.sin(t)], [0.0, math.sin(t), math.cos(t)]])
        return self.task_rotation @ rx

    @property
    def point_world(self) -> np.ndarray:
        """A point of the real surface: the task origin moved by the height offset along the nominal normal."""
        return self.task_origin + self.task_rotation[:, 2] * self.height_offset

    def height_at(self, x: float, y: float) -> float:
        """Task-frame z of the real surface at task (x, y)."""
        return self.height_offset + math.tan(math.radians(self.tilt_deg)) * y


NAMED_SURFACES: dict[str, SurfaceSpec] = {
    "inclined": SurfaceSpec("table", 0.0, 5.0, "inclined"),
    "low": SurfaceSpec("table", -0.03, 0.0, "low"),
    "high": SurfaceSpec("table", 0.03, 0.0, "high"),
    "sloped": SurfaceSpec("table", 0.0, -5.0, "sloped"),
    "wall": SurfaceSpec("wall", 0.0, 0.0, "wall"),
}


def get_surface(spec: str | dict | SurfaceSpec) -> SurfaceSpec:
    """A surface from a name, a parameter dict or SurfaceSpec; a clear error for anything else."""
    return resolve(spec, SurfaceSpec, NAMED_SURFACES, "surface")
