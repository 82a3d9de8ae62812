"""Physics of the scene, measured: force vs depth, stiffness and friction ordering, frames, exploration."""

import numpy as np
import pytest
from gym_adaptive_wiping import NAMED_SPONGES, SurfaceSpec, get_surface
from gym_adaptive_wiping.controller import desired_rotation
from gym_adaptive_wiping.scene import TOOL_MASS
from gym_adaptive_wiping.simulation import press_force
from gym_adaptive_wiping.sponges import FRICTION_LEVELS, SpongeParams

FLAT = SurfaceSpec("table", 0.0, 0.0, "flat")
DEPTHS_MM = (5, 10, 15, 20, 25)


def _touch(sim, sponge, surface=FLAT):
    """Rest the sponge 2 mm above the surface (tared there), then bring it to touch."""
    sim.set_surface(surface)
    sim.set_sponge(sponge)
    down = desired_rotation(np.array([0.0, 0.0, 1.0]), np.array([1.0, 0.0, 0.0]))
    sim.place(surface.point_world + np.array([0.0, 0.0, 0.002]), down, sim.index.home_q)
    sim.move_linear([0, 0, -0.002], 0.2)


def _static_forces(sim, sponge):
    """Mean normal force after holding each commanded depth for 0.4 s."""
    _touch(sim, sponge)
    forces, depth = [], 0.0
    for d_mm in DEPTHS_MM:
        sim.move_linear([0, 0, -(d_mm / 1000 - depth)], 0.5)
        depth = d_mm / 1000
        hold = sim.move_linear([0, 0, 0], 0.4)
        forces.append(hold.normal_force[-10:].mean())
    return np.array(forces)


def test_force_grows_with_depth_and_is_ordered_by_stiffness(sim):
    forces = {name: _static_forces(sim, NAMED_SPONGES[name]) for name in ("s1f2", "s2f2", "s3f2", "normal")}
    for name, f in forces.items():
        assert np.all(np.diff(f) > 0.2), f"{name}: force must grow with depth, got {f.round(2)}"
        assert f[0] > 0.3, f"{name}: 5 mm must already press, got {f[0]:.2f} N"
    # at equal depth: normal < s1 < s2 < s3
    stacked = np.stack([forces[n] for n in ("normal", "s1f2", "s2f2", "s3f2")])
    assert np.all(np.diff(stacked, axis=0) > 0), f"not ordered by stiffness:\n{stacked.round(2)}"


@pytest.mark.parametrize("stiffness_level", [2])
def test_sliding_force_ratio_is_the_friction_coefficient(sim, stiffness_level):
    ratios = []
    for f in (1, 2, 3):
        sponge = NAMED_SPONGES[f"s{stiffness_level}f{f}"]
        _touch(sim, sponge)
        sim.move_linear([0, 0, -0.015], 1.0)
        sim.move_linear([0, 0, 0], 0.3)
        slide = sim.move_linear([0.05, 0, 0], 1.0)
        w = slide.wrench[30:]  # steady sliding
        ratio = np.abs(w[:, 0]).mean() / np.abs(w[:, 2]).mean()
        ratios.append(ratio)
        assert ratio == pytest.approx(FRICTION_LEVELS[f], rel=0.12), f"mu={FRICTION_LEVELS[f]}: |Fx|/|Fz|={ratio:.3f}"
    assert ratios[0] < ratios[1] < ratios[2]


def test_tool_weight_is_tared_and_pressing_reads_negative_in_base_frame(sim):
    _touch(sim, NAMED_SPONGES["normal"])
    weight = TOOL_MASS * 9.81
    # The flange holds the tool up: the raw world-frame reading in free space is +weight in z.
    assert sim.tare[2] == pytest.approx(weight, rel=0.01)
    assert np.abs(sim.tare[[0, 1, 3, 4, 5]]).max() < 0.02
    free = sim.move_linear([0, 0, 0.01], 0.3)  # lift off: tared free space reads ~0
    assert np.abs(free.wrench[-10:]).max() < 0.05
    sim.move_linear([0, 0, -0.01], 0.3)
    press = sim.move_linear([0, 0, -0.015], 0.8)
    fz = press.wrench[-5:, 2].mean()
    assert fz < -3.0, f"pressing must read negative Fz in the base frame, got {fz:.2f}"
    assert -fz == pytest.approx(press.normal_force[-5:].mean(), rel=0.05)


def test_exploration_separates_sponges_and_ignores_the_wiping_surface(sim):
    trajs = {}
    for name in ("normal", "s1f1", "s3f3"):
        sim.set_surface(get_surface("inclined"))
        trajs[name] = sim.explore(NAMED_SPONGES[name])
    assert all(t.shape == (400, 6) and t.dtype == np.float32 for t in trajs.values())
    rms = lambda a, b: float(np.sqrt(np.mean((a - b) ** 2)))
    assert rms(trajs["normal"], trajs["s1f1"]) > 1.0
    assert rms(trajs["normal"], trajs["s3f3"]) > 5.0
    assert rms(trajs["s1f1"], trajs["s3f3"]) > 5.0
    for surface in ("low", "high", "wall"):
        sim.set_surface(get_surface(surface))
        again = sim.explore(NAMED_SPONGES["normal"])
        assert np.abs(again - trajs["normal"]).max() < 1e-3, f"exploration depends on the {surface} surface"


def test_exploration_press_force_is_ordered_and_spans_the_reference_range(sim):
    f = {name: press_force(sim.explore(s)) for name, s in NAMED_SPONGES.items()}
    for fl in (1, 2, 3):
        assert f["normal"] < f[f"s1f{fl}"] < f[f"s2f{fl}"] < f[f"s3f{fl}"], f
    assert 8.0 < f["normal"] < 16.0
    assert 30.0 < max(f.values()) < 45.0


def test_lateral_exploration_reflects_friction(sim):
    lo = sim.explore(NAMED_SPONGES["s2f1"])
    hi = sim.explore(NAMED_SPONGES["s2f3"])
    ratio = lambda e: np.abs(e[230:290, 0]).mean() / np.abs(e[230:290, 2]).mean()
    assert ratio(lo) == pytest.approx(0.3, rel=0.15)
    assert ratio(hi) == pytest.approx(2.0, rel=0.15)


def test_very_soft_sponge_bottoms_out_on_the_backing_plate(sim):
    _touch(sim, SpongeParams(stiffness=5.0, friction=0.5))
    s = sim.move_linear([0, 0, -0.035], 2.0)
    assert s.bottom_out[-10:].all()
    assert s.normal_force[-10:].mean() > 50.0  # the rigid plate carries the press
