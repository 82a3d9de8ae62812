"""The MuJoCo scene: UR5e + force-torque sensor + soft sponge, a table, a wall and an exploration pad.

Compiled once per process; sponges and surfaces change by editing model parameters in place (no
recompilation). Physics settings follow SIM.md section 7: 2 ms steps, implicitfast, elliptic friction
cones, impratio 100, servos 10x stiffer (kp) and 3x more damped (kv) than the Menagerie defaults.
"""

from __future__ import annotations

from dataclasses import dataclass

import mujoco
import numpy as np

from .robot_model import ur5e_xml
from .sponges import SpongeParams
from .surfaces import SurfaceSpec

TIMESTEP = 0.002
ARM_JOINTS = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
ARM_BODIES = ("shoulder_link", "upper_arm_link", "forearm_link", "wrist_1_link", "wrist_2_link", "wrist_3_link")
KP_SCALE, KV_SCALE = 10.0, 3.0

# Tool stack along the flange z axis (metres): FT sensor body, then the sponge with a rigid backing plate.
FT_TOOL_LENGTH = 0.025
FT_TOOL_MASS = 0.15
SPONGE_HALF = (0.045, 0.03, 0.02)  # 9 x 6 x 4 cm
SPONGE_MASS = 0.015
PLATE_HALF_THICKNESS = 0.004
PLATE_MASS = 0.005
BOTTOM_OUT_DEPTH = 0.030  # the plate meets the surface when the sponge is compressed this far
TOOL_MASS = FT_TOOL_MASS + SPONGE_MASS + PLATE_MASS

TABLE_HALF = (0.30, 0.25, 0.10)  # thick: a thin table flips the contact normal under deep presses
WALL_HALF = (0.30, 0.30, 0.10)
PAD_HALF = (0.12, 0.08, 0.05)
# Exploration station: a flat pad of known height, away from the wiping surfaces.
PAD_TOP = np.array([-0.42, 0.32, 0.10])
ENV_CONTYPE = 2  # the sponge touches only the environment; the arm collides with nothing
PARKED = np.array([0.0, 0.0, -5.0])  # where the unused surface geom goes


@dataclass(frozen=True)
class SceneIndex:
    """Ids looked up by name once, so the hot loop never searches."""

    qpos_adr: np.ndarray
    dof_adr: np.ndarray
    actuators: np.ndarray
    tcp_site: int
    ft_site: int
    force_adr: int
    torque_adr: int
    sponge_geom: int
    plate_geom: int
    table_geom: int
    wall_geom: int
    table_body: int
    wall_body: int
    pad_geom: int
    kv_over_kp: np.ndarray
    home_q: np.ndarray


def _build_spec(visual: bool) -> tuple[mujoco.MjSpec, str]:
    path, source = ur5e_xml(visual)
    spec = mujoco.MjSpec.from_file(str(path))
    spec.option.timestep = TIMESTEP
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.option.cone = mujoco.mjtCone.mjCONE_ELLIPTIC
    spec.option.impratio = 100.0
    spec.visual.global_.offwidth = 640
    spec.visual.global_.offheight = 480

    for geom in spec.geoms:  # the robot's own geoms never collide (documented; no self/table collision)
        geom.contype = 0
        geom.conaffinity = 0
    for name in ARM_BODIES:
        spec.body(name).gravcomp = 1.0  # the tool is not compensated, so the sensor sees its weight

    attach = spec.site("attachment_site")
    ft_tool = spec.body("wrist_3_link").add_body(name="ft_tool", pos=attach.pos, quat=attach.quat)
    ft_tool.add_geom(
        name="ft_sensor_body",
        type=mujoco.mjtGeom.mjGEOM_CYLINDER,
        size=[0.035, FT_TOOL_LENGTH / 2, 0],
        pos=[0, 0, FT_TOOL_LENGTH / 2],
        mass=FT_TOOL_MASS,
        contype=0,
        conaffinity=0,
        rgba=[0.25, 0.25, 0.28, 1],
    )
    ft_tool.add_site(name="ft_site", size=[0.005, 0, 0])
    sponge = ft_tool.add_body(name="sponge", pos=[0, 0, FT_TOOL_LENGTH])
    sponge.add_geom(
        name="sponge",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=list(SPONGE_HALF),
        pos=[0, 0, SPONGE_HALF[2]],
        mass=SPONGE_MASS,
        contype=ENV_CONTYPE,
        conaffinity=ENV_CONTYPE,
        condim=3,
        priority=1,
        rgba=[0.95, 0.80, 0.20, 1],
    )
    plate_z = 2 * SPONGE_HALF[2] - BOTTOM_OUT_DEPTH - PLATE_HALF_THICKNESS
    sponge.add_geom(
        name="sponge_plate",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=[SPONGE_HALF[0], SPONGE_HALF[1], PLATE_HALF_THICKNESS],
        pos=[0, 0, plate_z],
        mass=PLATE_MASS,
        contype=ENV_CONTYPE,
        conaffinity=ENV_CONTYPE,
        condim=3,
        priority=1,
        solref=[0.004, 1.0],
        friction=[1.0, 0.005, 0.0001],
        rgba=[0.3, 0.3, 0.3, 1],
    )
    sponge.add_site(name="tcp", pos=[0, 0, 2 * SPONGE_HALF[2]], size=[0.004, 0, 0])
    spec.add_sensor(
        name="ft_force", type=mujoco.mjtSensor.mjSENS_FORCE, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="ft_site"
    )
    spec.add_sensor(
        name="ft_torque", type=mujoco.mjtSensor.mjSENS_TORQUE, objtype=mujoco.mjtObj.mjOBJ_SITE, objname="ft_site"
    )

    world = spec.worldbody
    world.add_geom(
        name="floor",
        type=mujoco.mjtGeom.mjGEOM_PLANE,
        size=[2, 2, 0.1],
        contype=0,
        conaffinity=0,
        rgba=[0.55, 0.6, 0.65, 1],
    )
    # Surfaces live on mocap bodies whose frame is the surface frame (origin on the top face): moving a
    # world-body geom after compilation would leave MuJoCo's mid-phase tree stale (no contacts at all).
    for name, half, rgba in (
        ("table", TABLE_HALF, [0.55, 0.42, 0.30, 1]),
        ("wall", WALL_HALF, [0.75, 0.75, 0.78, 1]),
    ):
        body = world.add_body(name=name, mocap=True, pos=PARKED)
        body.add_geom(
            name=name,
            type=mujoco.mjtGeom.mjGEOM_BOX,
            size=list(half),
            pos=[0, 0, -half[2]],
            contype=ENV_CONTYPE,
            conaffinity=ENV_CONTYPE,
            rgba=rgba,
        )
    world.add_geom(
        name="exploration_pad",
        type=mujoco.mjtGeom.mjGEOM_BOX,
        size=list(PAD_HALF),
        pos=PAD_TOP - np.array([0, 0, PAD_HALF[2]]),
        contype=ENV_CONTYPE,
        conaffinity=ENV_CONTYPE,
        rgba=[0.35, 0.55, 0.40, 1],
    )
    world.add_light(
        name="key",
        pos=[0.5, -0.5, 1.5],
        dir=[-0.3, 0.5, -1.0],
        type=mujoco.mjtLightType.mjLIGHT_DIRECTIONAL,
        castshadow=0,
    )

    for act in spec.actuators:  # stiffer servos; the velocity feed-forward in the controller removes the kv lag
        kp = act.gainprm[0] * KP_SCALE
        kv = -act.biasprm[2] * KV_SCALE
        act.gainprm[0] = kp
        act.biasprm[1] = -kp
        act.biasprm[2] = -kv
    return spec, source


def build_scene(visual: bool = False) -> tuple[mujoco.MjModel, SceneIndex, str]:
    """Compile the scene. Returns the model, its name index and the UR5e source used."""
    spec, source = _build_spec(visual)
    model = spec.compile()

    def gid(name: str) -> int:
        return mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)

    joints = [mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_JOINT, j) for j in ARM_JOINTS]
    actuators = np.array([int(np.flatnonzero(model.actuator_trnid[:, 0] == j)[0]) for j in joints])
    kp = model.actuator_gainprm[actuators, 0]
    kv = -model.actuator_biasprm[actuators, 2]
    key = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_KEY, "home")
    sensor = lambda n: int(model.sensor_adr[mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SENSOR, n)])
    index = SceneIndex(
        qpos_adr=np.array([model.jnt_qposadr[j] for j in joints]),
        dof_adr=np.array([model.jnt_dofadr[j] for j in joints]),
        actuators=actuators,
        tcp_site=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "tcp"),
        ft_site=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_SITE, "ft_site"),
        force_adr=sensor("ft_force"),
        torque_adr=sensor("ft_torque"),
        sponge_geom=gid("sponge"),
        plate_geom=gid("sponge_plate"),
        table_geom=gid("table"),
        wall_geom=gid("wall"),
        table_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "table"),
        wall_body=mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, "wall"),
        pad_geom=gid("exploration_pad"),
        kv_over_kp=kv / kp,
        home_q=model.key_qpos[key].copy(),
    )
    return model, index, source


def apply_sponge(model: mujoco.MjModel, index: SceneIndex, sponge: SpongeParams) -> None:
    """Write the sponge's contact parameters into the compiled model."""
    g = index.sponge_geom
    model.geom_solref[g] = sponge.solref
    model.geom_solimp[g] = sponge.solimp
    model.geom_friction[g] = (sponge.friction, 0.005, 0.0001)


def apply_surface(model: mujoco.MjModel, index: SceneIndex, surface: SurfaceSpec) -> None:
    """Move the surface body of the surface's family into place and park (and disable) the other one.

    Writes the model's mocap body pose, which ``mj_resetData`` copies into the data: call before a reset.
    """
    if surface.family == "table":
        active, parked = (index.table_body, index.table_geom), (index.wall_body, index.wall_geom)
    else:
        active, parked = (index.wall_body, index.wall_geom), (index.table_body, index.table_geom)
    quat = np.zeros(4)
    mujoco.mju_mat2Quat(quat, surface.rotation_world.flatten())
    model.body_pos[active[0]] = surface.point_world
    model.body_quat[active[0]] = quat
    model.geom_contype[active[1]] = model.geom_conaffinity[active[1]] = ENV_CONTYPE
    model.geom_rgba[active[1], 3] = 1.0
    model.body_pos[parked[0]] = PARKED
    model.body_quat[parked[0]] = (1.0, 0.0, 0.0, 0.0)
    model.geom_contype[parked[1]] = model.geom_conaffinity[parked[1]] = 0
    model.geom_rgba[parked[1], 3] = 0.0
