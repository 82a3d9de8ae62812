"""The paper's admittance law (Eq. 8): steady state, sign convention and its stability limit."""

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from lerobot_adaptive_wiping.baselines import AdmittanceGains, AdmittanceLaw, stability_limit


def test_constant_error_settles_at_f_over_k():
    law = AdmittanceLaw()
    for _ in range(400):
        x = law.step(3.0)
    assert x == pytest.approx(3.0 / 15.0, rel=1e-6)


def test_sign_convention_pressing_too_hard_retracts():
    assert AdmittanceLaw().step(+2.0) > 0  # pressing more than the target: move away from the surface
    assert AdmittanceLaw().step(-2.0) < 0


def test_paper_gains_are_stable_only_below_about_52_n_per_m():
    assert stability_limit() == pytest.approx(52.5, abs=0.1)


def _closed_loop(k_contact, steps=200, target=10.0, depth=0.05):
    """Press a spring of stiffness k_contact; the force is measured one period after the command."""
    law, x, xs = AdmittanceLaw(), 0.0, []
    for _ in range(steps):
        force = max(0.0, k_contact * (depth - x))
        x = law.step(force - target)
        xs.append(x)
    return np.array(xs)


def test_below_the_limit_the_loop_settles_above_it_it_diverges():
    stable = _closed_loop(40.0)
    assert abs(stable[-1] - stable[-2]) < 1e-6
    unstable = _closed_loop(60.0)
    assert np.abs(np.diff(unstable[-20:])).max() > 0.01  # growing oscillation (bounded only by losing contact)


@given(
    st.floats(-50, 50, allow_nan=False), st.floats(0.05, 5), st.floats(0.5, 50), st.floats(1, 100), st.floats(0.01, 0.5)
)
def test_f_over_k_is_the_fixed_point_for_any_gains(force, mass, damping, stiffness, period):
    law = AdmittanceLaw(AdmittanceGains(mass, damping, stiffness, period))
    law.x1 = law.x2 = force / stiffness  # at rest at F / K, a constant error keeps it there
    assert law.step(force) == pytest.approx(force / stiffness, rel=1e-9, abs=1e-12)


def test_bad_gains_and_inputs_are_rejected():
    with pytest.raises(ValueError, match="admittance stiffness must be a finite number >= 0, got -1"):
        AdmittanceGains(stiffness=-1)
    with pytest.raises(ValueError, match="force_error must be finite"):
        AdmittanceLaw().step(float("nan"))
