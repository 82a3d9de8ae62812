"""Motion references and the Cartesian controller.

The reference path is low-pass filtered (a 2nd-order Bessel filter from scipy.signal: negligible overshoot,
so stroke reversals and dz steps never become force spikes) and tracked by damped-least-squares
differential IK on a kinematic copy of the commanded joints, one IK step per physics step, with velocity
feed-forward onto the position servos (``ctrl = q_des + kv/kp * qdot_des``).
"""

from __future__ import annotations

import mujoco
import numpy as np
from scipy import signal

from .scene import TIMESTEP, SceneIndex

IK_DAMPING = 0.01  # DLS lambda
IK_MAX_STEP = 0.05  # rad per physics step


class ReferenceFilter:
    """Causal low-pass filter on a 3-D position reference, applied block-wise (one call per segment)."""

    def __init__(self, cutoff_hz: float, fs: float = 1.0 / TIMESTEP):
        if not 0 < cutoff_hz < fs / 2:
            raise ValueError(f"reference_filter_hz must be in (0, {fs / 2}), got {cutoff_hz}")
        self.sos = signal.bessel(2, cutoff_hz, btype="low", fs=fs, output="sos", norm="mag")
        self._zi_unit = signal.sosfilt_zi(self.sos)
        self.zi = None

    def reset(self, position: np.ndarray) -> None:
        """Start at rest at ``position``."""
        self.zi = self._zi_unit[:, :, None] * np.asarray(position, dtype=float)[None, None, :]

    def filter(self, path: np.ndarray) -> np.ndarray:
        """Filter a (n, 3) raw path continuing from the current state."""
        out, self.zi = signal.sosfilt(self.sos, path, axis=0, zi=self.zi)
        return out


def desired_rotation(normal_world: np.ndarray, x_hint_world: np.ndarray) -> np.ndarray:
    """Tool rotation (columns = tool axes in world) with the tool z axis pressing along -normal."""
    z = -np.asarray(normal_world, dtype=float)
    z /= np.linalg.norm(z)
    x = x_hint_world - np.dot(x_hint_world, z) * z
    x /= np.linalg.norm(x)
    return np.column_stack([x, np.cross(z, x), z])


class DiffIKController:
    """DLS differential IK on commanded joints, velocity feed-forward onto the position servos.

    The hot path (one call per 2 ms physics step) writes into preallocated arrays and uses MuJoCo's C
    routines for the 6x6 solve: Python overhead, not arithmetic, bounds the env's real-time factor.
    """

    def __init__(self, model: mujoco.MjModel, index: SceneIndex):
        if model.nv != 6 or list(index.dof_adr) != list(range(6)) or list(index.qpos_adr) != list(range(6)):
            raise ValueError("the controller expects the 6 arm joints to be the model's only degrees of freedom")
        self.model = model
        self.index = index
        self.kin = mujoco.MjData(model)  # kinematic copy: IK never sees servo compliance
        self.q_des = index.home_q.copy()
        self.jac = np.zeros((6, 6))
        self._jacp, self._jacr = self.jac[:3], self.jac[3:]  # contiguous row views mj_jacSite writes into
        self.err = np.zeros(6)
        self.reg = (IK_DAMPING**2) * np.eye(6)
        self._sol = np.zeros(6)
        self._gram = np.zeros((6, 6))
        self._abs = np.zeros(6)
        self._site_xpos = self.kin.site_xpos[index.tcp_site]
        self._site_xmat = self.kin.site_xmat[index.tcp_site].reshape(3, 3)
        self._ctrl_index = index.actuators
        self._kv_over_kp_dt = index.kv_over_kp / TIMESTEP

    def _ik_step(self, target_pos: np.ndarray, target_rot: np.ndarray, max_step: float) -> np.ndarray:
        m, kin, err = self.model, self.kin, self.err
        kin.qpos[:] = self.q_des
        mujoco.mj_kinematics(m, kin)
        mujoco.mj_comPos(m, kin)
        mujoco.mj_jacSite(m, kin, self._jacp, self._jacr, self.index.tcp_site)
        np.subtract(target_pos, self._site_xpos, out=err[:3])
        # Orientation error 0.5 * sum_i r_i x d_i = 0.5 * vee(A - A^T) with A = D R^T (no np.cross: hot loop).
        a = target_rot @ self._site_xmat.T
        err[3] = 0.5 * (a[2, 1] - a[1, 2])
        err[4] = 0.5 * (a[0, 2] - a[2, 0])
        err[5] = 0.5 * (a[1, 0] - a[0, 1])
        jac, gram = self.jac, self._gram
        np.matmul(jac, jac.T, out=gram)
        gram += self.reg
        mujoco.mju_cholFactor(gram, 0.0)  # 6x6 SPD solve in C; np.linalg.solve's overhead dominates here
        mujoco.mju_cholSolve(self._sol, gram, err)
        dq = jac.T @ self._sol
        peak = np.abs(dq, out=self._abs).max()
        if peak > max_step:
            dq *= max_step / peak
        self.q_des += dq
        return dq

    def solve(self, target_pos: np.ndarray, target_rot: np.ndarray, seed_q: np.ndarray, iters: int = 500) -> np.ndarray:
        """Kinematic IK from ``seed_q`` to convergence (placement at reset); returns the joint solution."""
        self.q_des = np.array(seed_q, dtype=float)
        for _ in range(iters):
            dq = self._ik_step(target_pos, target_rot, max_step=0.2)
            if np.abs(dq).max() < 1e-10:
                break
        if np.linalg.norm(self.err[:3]) > 1e-4 or np.linalg.norm(self.err[3:]) > 1e-3:
            raise RuntimeError(
                f"IK did not reach the target {np.round(target_pos, 4).tolist()} "
                f"(position error {np.linalg.norm(self.err[:3]):.2e} m): outside the UR5e workspace?"
            )
        return self.q_des.copy()

    def command(self, data: mujoco.MjData, target_pos: np.ndarray, target_rot: np.ndarray) -> None:
        """One tracking step: IK towards the target, then servo targets with velocity feed-forward."""
        dq = self._ik_step(target_pos, target_rot, IK_MAX_STEP)
        data.ctrl[self._ctrl_index] = self.q_des + self._kv_over_kp_dt * dq
