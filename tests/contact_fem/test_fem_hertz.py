"""FE Hertz contact against the closed forms of Johnson (1985), sections 3.4 and 4.2."""
# FE tests build a model (assembly, factorisation, condensation: 1-5 s, cached per process): marked slow.
import numpy as np
import pytest

from contact_fem import analytic
from contact_fem.hertz import (axis_max_shear, grid_max_shear, hertz_contact, pressure_l2_error, solve_normal,
                               stresses_at, surface_pressure)
from contact_fem.model import body_model
from qsgran.errors import InputError

E, RADIUS, H = 7e10, 1e-3, 1e-6


def p0_model(nu, depth=1.0):
    """Hertz p0 = 2 E* b/(pi R) of the model problem (E = 1, R = 1, b = sqrt(depth))."""
    return 2.0 * np.sqrt(depth) / (np.pi * (1.0 - nu ** 2))


@pytest.mark.slow
@pytest.mark.parametrize("nu", [0.0, 0.3, 0.45])
def test_force_and_contact_radius(nu):
    res = hertz_contact(nu, E, RADIUS, H, n_b=10)
    # issue tolerance 1 %; measured about 1e-5 on F and 0.5 % on b at n_b = 10
    assert res.force == pytest.approx(analytic.hertz_force(E, nu, RADIUS, H), rel=0.01)
    assert res.contact_radius == pytest.approx(analytic.hertz_contact_radius(RADIUS, H), rel=0.01)
    assert res.p_max == pytest.approx(analytic.hertz_p0(E, nu, RADIUS, H), rel=0.01)


@pytest.mark.slow
def test_force_scales_as_h_three_halves():
    small, large = hertz_contact(0.3, E, RADIUS, H), hertz_contact(0.3, E, RADIUS, 4 * H)
    assert large.force / small.force == pytest.approx(8.0, rel=1e-9)   # exact by similarity of the model
    assert large.contact_radius / small.contact_radius == pytest.approx(2.0, rel=1e-9)


@pytest.mark.slow
def test_pressure_profile_l2():
    model = body_model(0.3, 20)
    r, p = surface_pressure(model.r_nodes, solve_normal(model, 1.0).nodal_force)
    # issue tolerance 2 %: the edge singularity of dp/dr limits it to O(h_e), 1.7 % at n_b = 20
    assert pressure_l2_error(r, p, 1.0, p0_model(0.3)) < 0.02


@pytest.mark.slow
def test_pressure_converges_under_refinement():
    errors = []
    for n_b in (5, 10):
        model = body_model(0.3, n_b)
        r, p = surface_pressure(model.r_nodes, solve_normal(model, 1.0).nodal_force)
        errors.append(pressure_l2_error(r, p, 1.0, p0_model(0.3)))
    # first order in h_e (edge singularity): halving h_e must cut the error by at least 1.6
    assert errors[0] / errors[1] > 1.6


@pytest.mark.slow
def test_max_shear_and_depth():
    res = hertz_contact(0.3, E, RADIUS, H, n_b=10)
    tau, depth = analytic.hertz_tau_max(0.3)
    b = analytic.hertz_contact_radius(RADIUS, H)
    assert tau == pytest.approx(0.31, abs=0.005) and depth == pytest.approx(0.48, abs=0.005)
    assert res.tau_max / res.p_max == pytest.approx(tau, rel=0.03)          # issue tolerance
    assert res.tau_max_depth / b == pytest.approx(depth, rel=0.03)


@pytest.mark.slow
def test_maximum_shear_lies_on_axis():
    model = body_model(0.3, 10)
    state = solve_normal(model, 1.0)
    tau_grid, r, z = grid_max_shear(model, state)
    tau_axis, _ = axis_max_shear(model, state)
    # the grid (spacing 0.025) picks up the element-to-element stress noise of about
    # 0.5 %: the largest value must sit next to the axis and match the axis maximum
    assert r <= 0.1 and z == pytest.approx(0.48, abs=0.05)
    assert tau_grid == pytest.approx(tau_axis, rel=0.01)


@pytest.mark.slow
def test_axis_stresses():
    model = body_model(0.3, 10)
    state = solve_normal(model, 1.0)
    z = np.array([0.2, 0.5, 1.0, 1.4])
    rr, tt, zz, _ = stresses_at(model, state, np.vstack([np.zeros_like(z), z]))
    sr, sz = analytic.hertz_axis_stresses(z, 1.0, p0_model(0.3), 0.3)
    p0 = p0_model(0.3)
    # 2 % of p0: P2 stresses are piecewise linear with jumps of about 1 % between elements
    assert np.max(np.abs(zz - sz)) < 0.02 * p0 and np.max(np.abs(rr - sr)) < 0.02 * p0
    assert np.allclose(rr, tt, atol=0.02 * p0)             # sigma_r = sigma_theta on the axis


@pytest.mark.slow
def test_inactive_when_not_pressed():
    state = solve_normal(body_model(0.3, 5), -0.1)
    assert state.force == 0.0 and not state.active.any()


@pytest.mark.parametrize("kwargs", [dict(nu=0.5), dict(nu=-1.0), dict(nu=0.3, deflection=-1e-6),
                                    dict(nu=0.3, young=0.0), dict(nu=0.3, radius=-1.0)])
def test_bad_input(kwargs):
    with pytest.raises(InputError):
        hertz_contact(**kwargs)
