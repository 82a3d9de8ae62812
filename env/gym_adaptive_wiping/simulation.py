"""The physics layer under the gym env: placement, tared force-torque sampling, the exploratory action.

Force-torque samples are taken at 100 Hz, each the mean of the 5 physics steps in its window (a box
filter, like a real sensor's anti-aliasing). ``wrench`` is the wrench the flange applies to the tool
(force in N, torque in N m about the sensor site), tared in free space, in the world (robot base) frame:
pressing on a table reads negative Fz, as in the paper.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from .controller import DiffIKController, ReferenceFilter, desired_rotation
from .scene import PAD_TOP, TIMESTEP, apply_sponge, apply_surface, build_scene
from .sensor import FTSensor, FTSensorParams
from .sponges import SpongeParams
from .surfaces import SurfaceSpec

SAMPLE_HZ = 100
STEPS_PER_SAMPLE = int(round(1.0 / (SAMPLE_HZ * TIMESTEP)))  # 5
# Exploratory action (the paper): press 0.01 m/s for 2 s, then 0.05 m/s left and right for 1 s each.
EXPLORATION_PRESS_SPEED = 0.01
EXPLORATION_PRESS_S = 2.0
EXPLORATION_SLIDE_SPEED = 0.05
EXPLORATION_SLIDE_S = 1.0
EXPLORATION_SAMPLES = 400
EXPLORATION_APPROACH = 0.002  # start this far above the pad, tare there, then descend to touch
SETTLE_S = 0.1
TARE_S = 0.1
# The wall seed puts the tool horizontal (pointing +y); tables start from the Menagerie home pose.
WALL_SEED_Q = np.array([-1.5708, -1.5708, 1.5708, 0.0, 1.5708, 0.0])
_BAD_STATE_WARNINGS = (
    mujoco.mjtWarning.mjWARN_BADQPOS,
    mujoco.mjtWarning.mjWARN_BADQVEL,
    mujoco.mjtWarning.mjWARN_BADQACC,
)  # MuJoCo resets the data silently on these; the counters are all that is left
PENETRATION_LIMIT = 0.045  # sponge-geom penetration beyond the plate + margin means the physics broke


class PhysicsError(RuntimeError):
    """The simulation became invalid (NaN state, instability, or tunnelling through the surface)."""


@dataclass
class Samples:
    """100 Hz samples of one motion segment."""

    wrench: np.ndarray  # (n, 6) what the sensor delivers, tared, world frame
    normal_force: np.ndarray  # (n,) true contact normal force on the sponge from the environment, N (>= 0)
    bottom_out: np.ndarray  # (n,) bool, the rigid backing plate touches
    tcp: np.ndarray  # (n, 3) TCP position, world frame
    reference: np.ndarray  # (n, 3) raw (unfiltered) commanded TCP position, world frame


class WipingSimulation:
    """One compiled scene with its controller; sponge and surface are set in place."""

    def __init__(self, reference_filter_hz: float = 2.0, visual: bool = False, sensor: FTSensorParams | None = None):
        self.model, self.index, self.model_source = build_scene(visual)
        self.data = mujoco.MjData(self.model)
        self.controller = DiffIKController(self.model, self.index)
        self.reference = ReferenceFilter(reference_filter_hz)
        self.sensor = FTSensor(sensor or FTSensorParams())
        self.true_press_force = float("nan")  # ground truth of the last exploration's 20 mm press, N
        self.tare = np.zeros(6)
        self.target_rot = np.eye(3)
        self.ref_pos = np.zeros(3)  # last raw reference, world
        env_geoms = (self.index.table_geom, self.index.wall_geom, self.index.pad_geom)
        self._env_geoms = frozenset(env_geoms)
        self._sponge_geoms = frozenset((self.index.sponge_geom, self.index.plate_geom))
        self._force6 = np.zeros(6)
        self._ft_sum = np.zeros(6)
        self.sponge: SpongeParams | None = None
        self.surface: SurfaceSpec | None = None

    # ---- configuration -------------------------------------------------------------------------
    def set_sponge(self, sponge: SpongeParams) -> None:
        apply_sponge(self.model, self.index, sponge)
        self.sponge = sponge

    def set_surface(self, surface: SurfaceSpec) -> None:
        apply_surface(self.model, self.index, surface)
        self.surface = surface

    # ---- state -----------------------------------------------------------------------------------
    @property
    def tcp_world(self) -> np.ndarray:
        return self.data.site_xpos[self.index.tcp_site].copy()

    def place(self, pos_world: np.ndarray, rot_world: np.ndarray, seed_q: np.ndarray) -> None:
        """Put the robot at rest with the TCP at ``pos_world`` (kinematic IK), then settle and tare."""
        q = self.controller.solve(pos_world, rot_world, seed_q)
        mujoco.mj_resetData(self.model, self.data)
        self.data.qpos[self.index.qpos_adr] = q
        self.data.ctrl[self.index.actuators] = q
        mujoco.mj_forward(self.model, self.data)
        self.target_rot = rot_world
        self.ref_pos = np.asarray(pos_world, dtype=float).copy()
        self.reference.reset(self.ref_pos)
        hold = np.repeat(self.ref_pos[None], int(round((SETTLE_S + TARE_S) / TIMESTEP)), axis=0)
        self.tare = np.zeros(6)
        settle = self.track(hold)
        self.tare = np.nanmean(settle.wrench[-int(round(TARE_S * SAMPLE_HZ)) :], axis=0)
        self.sensor.mark_tare()

    # ---- stepping --------------------------------------------------------------------------------
    def _contact_state(self) -> tuple[float, bool, float]:
        """Normal force of the environment on the sponge, plate contact, deepest sponge penetration."""
        d, m = self.data, self.model
        total, plate, depth = 0.0, False, 0.0
        for i in range(d.ncon):
            c = d.contact[i]
            g1, g2 = c.geom1, c.geom2
            if g1 in self._sponge_geoms and g2 in self._env_geoms or g2 in self._sponge_geoms and g1 in self._env_geoms:
                mujoco.mj_contactForce(m, d, i, self._force6)
                total += self._force6[0]
                if g1 == self.index.plate_geom or g2 == self.index.plate_geom:
                    plate = True
                else:
                    depth = max(depth, -c.dist)
        return total, plate, depth

    def track(self, raw_path: np.ndarray) -> Samples:
        """Follow a raw reference path (one world position per physics step) through the filter.

        The path length must be a multiple of 5 physics steps; one sample is returned per 5 steps.
        """
        n = len(raw_path)
        if n % STEPS_PER_SAMPLE:
            raise ValueError(f"path length {n} is not a multiple of {STEPS_PER_SAMPLE} physics steps")
        refs = self.reference.filter(raw_path)
        self.ref_pos = np.asarray(raw_path[-1], dtype=float).copy()
        m, d, idx, ctl = self.model, self.data, self.index, self.controller
        fa = idx.force_adr
        n_samples = n // STEPS_PER_SAMPLE
        raw = np.empty((n_samples, 6))  # sensor-frame means
        rots = np.empty((n_samples, 3, 3))
        normal = np.empty(n_samples)
        bottom = np.zeros(n_samples, dtype=bool)
        tcp = np.empty((n_samples, 3))
        ft_sum = self._ft_sum
        rot = self.target_rot
        for s in range(n_samples):
            ft_sum[:] = 0.0
            for k in range(s * STEPS_PER_SAMPLE, (s + 1) * STEPS_PER_SAMPLE):
                ctl.command(d, refs[k], rot)
                mujoco.mj_step(m, d)
                ft_sum += d.sensordata[fa : fa + 6]
            rots[s] = d.site_xmat[idx.ft_site].reshape(3, 3)
            raw[s] = ft_sum / STEPS_PER_SAMPLE
            normal[s], bottom[s], depth = self._contact_state()
            tcp[s] = d.site_xpos[idx.tcp_site]
            bad = sum(d.warning[w].number for w in _BAD_STATE_WARNINGS)
            if bad or depth > PENETRATION_LIMIT or not np.isfinite(d.qacc).all():
                raise PhysicsError(
                    f"physics became invalid at t={d.time:.3f}s (penetration {depth * 1000:.1f} mm, "
                    f"{bad} bad-state warnings: NaN/inf or diverged qpos/qvel/qacc)"
                )
        delivered = self.sensor.read(raw)
        wrench = np.empty((n_samples, 6))
        wrench[:, :3] = np.einsum("nij,nj->ni", rots, delivered[:, :3])
        wrench[:, 3:] = np.einsum("nij,nj->ni", rots, delivered[:, 3:])
        wrench -= self.tare
        reference = np.asarray(raw_path[STEPS_PER_SAMPLE - 1 :: STEPS_PER_SAMPLE], dtype=float)
        return Samples(wrench=wrench, normal_force=normal, bottom_out=bottom, tcp=tcp, reference=reference)

    def move_linear(self, delta_world: np.ndarray, duration_s: float) -> Samples:
        """Move the raw reference by ``delta_world`` at constant velocity over ``duration_s``."""
        n = int(round(duration_s / TIMESTEP))
        frac = (np.arange(1, n + 1) / n)[:, None]
        start = self.ref_pos.copy()
        return self.track(start + frac * np.asarray(delta_world, dtype=float)[None])

    # ---- the paper's exploratory action ------------------------------------------------------------
    def explore(self, sponge: SpongeParams, record: bool = False) -> np.ndarray | tuple[np.ndarray, Samples]:
        """Run the exploratory action with ``sponge`` on the pad; returns the (400, 6) float32 wrench.

        Also sets ``true_press_force``, the true contact force at the end of the press (what a
        demonstrator who knows the sponge targets). ``record=True`` also returns all 400 samples.
        """
        self.set_sponge(sponge)
        rot = desired_rotation(np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))
        self.place(PAD_TOP + np.array([0.0, 0.0, EXPLORATION_APPROACH]), rot, self.index.home_q)
        self.move_linear([0.0, 0.0, -EXPLORATION_APPROACH], EXPLORATION_APPROACH / EXPLORATION_PRESS_SPEED)
        press = self.move_linear([0.0, 0.0, -EXPLORATION_PRESS_SPEED * EXPLORATION_PRESS_S], EXPLORATION_PRESS_S)
        right = self.move_linear([EXPLORATION_SLIDE_SPEED * EXPLORATION_SLIDE_S, 0.0, 0.0], EXPLORATION_SLIDE_S)
        left = self.move_linear([-EXPLORATION_SLIDE_SPEED * EXPLORATION_SLIDE_S, 0.0, 0.0], EXPLORATION_SLIDE_S)
        traj = np.concatenate([press.wrench, right.wrench, left.wrench]).astype(np.float32)
        assert traj.shape == (EXPLORATION_SAMPLES, 6)
        self.true_press_force = float(press.normal_force[-10:].mean())
        if not record:
            return traj
        parts = (press, right, left)
        samples = Samples(*(np.concatenate([getattr(p, f) for p in parts]) for f in Samples.__dataclass_fields__))
        return traj, samples


def press_force(exploration: np.ndarray) -> float:
    """Pressing force at the end of the exploratory press (20 mm compression), N, positive."""
    end = int(EXPLORATION_PRESS_S * SAMPLE_HZ)
    return float(-exploration[end - 10 : end, 2].mean())


def force_at_depth(exploration: np.ndarray, depth_m: float) -> float:
    """Pressing force when the exploratory press had reached ``depth_m`` (nominal), N, positive."""
    i = int(round(depth_m / EXPLORATION_PRESS_SPEED * SAMPLE_HZ))
    if not 1 <= i <= EXPLORATION_PRESS_S * SAMPLE_HZ:
        raise ValueError(f"depth {depth_m} m is outside the exploratory press (0, 0.02]")
    return float(-exploration[i - 5 : i, 2].mean())
