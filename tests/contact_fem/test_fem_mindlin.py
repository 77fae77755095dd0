"""FE Cattaneo-Mindlin against Mindlin (1949), Mindlin & Deresiewicz (1953) as given by Johnson (1985) 7.2-7.3."""
import numpy as np
import pytest

from contact_fem import analytic
from contact_fem.cattaneo import mindlin_contact
from contact_fem.hertz import fit_pressure, solve_normal, surface_pressure
from contact_fem.mindlin import drive_force, hysteresis_loop, no_slip_stiffness, stick_radius_estimate
from contact_fem.model import body_model
from qsgran.errors import InputError

MU = 0.5


def setup(nu, n_b=10):
    model = body_model(nu, n_b)
    normal = solve_normal(model, 1.0)
    r, p = surface_pressure(model.r_nodes, normal.nodal_force)
    b, _ = fit_pressure(r, p, 1.0)
    return model, normal, b


@pytest.mark.slow
@pytest.mark.parametrize("nu", [0.0, 0.3, 0.45])
def test_no_slip_stiffness_ratio(nu):
    model, normal, _ = setup(nu)
    ratio = no_slip_stiffness(model, normal.nodal_force) / (0.75 * normal.force)
    # issue tolerance 2 %; K_T0 converges linearly in h_e (1/sqrt traction edge), +1.4 % at n_b = 10
    assert ratio == pytest.approx(analytic.mindlin_stiffness_ratio(nu), rel=0.02)


@pytest.mark.slow
@pytest.mark.parametrize("ratio", [0.25, 0.5, 0.75])
def test_stick_radius(ratio):
    model, normal, b = setup(0.3)
    delta, states = drive_force(model, normal.nodal_force, MU, [ratio * MU * normal.force])
    c, (r_stick, r_slip) = stick_radius_estimate(model, states[0], normal.nodal_force, MU, b)
    exact = analytic.stick_radius(ratio)
    assert r_stick <= exact * b <= r_slip          # the FE stick/slip boundary brackets the theory
    assert c / b == pytest.approx(exact, rel=0.03)   # issue tolerance 3 %
    assert states[0].coulomb_excess < 0.01


@pytest.mark.slow
def test_loading_curve_and_stiffness_decay():
    model, normal, _ = setup(0.3)
    ratios = np.linspace(0.05, 0.9, 18)
    limit = MU * normal.force
    delta, states = drive_force(model, normal.nodal_force, MU, ratios * limit)
    # in units of the closed-form K_T0: 2 % (bench target), measured < 1 %. (In units of
    # the FE K_T0 the curve sits 1.4 % lower: the no-slip stiffness carries the error of
    # the 1/sqrt(b - r) edge traction, which partial slip removes.)
    kt0 = analytic.mindlin_stiffness_ratio(0.3) * 0.75 * normal.force
    assert np.allclose(delta * kt0 / limit, analytic.mindlin_displacement(ratios), rtol=0.02)
    secant = np.diff(ratios) / np.diff(delta * kt0 / limit)
    exact = np.diff(ratios) / np.diff(analytic.mindlin_displacement(ratios))
    # decay of the tangential stiffness (secants of the curve), 3 %: nodes switch one at a time
    assert np.allclose(secant, exact, rtol=0.03)
    assert np.all(np.diff(secant) <= 1e-9) and secant[-1] < 0.6 * secant[0]   # non-increasing, decays
    assert max(s.coulomb_excess for s in states) < 0.01


@pytest.mark.slow
@pytest.mark.parametrize("amplitude", [0.5, 0.9])
def test_masing_unloading_and_dissipation(amplitude):
    model, normal, _ = setup(0.3)
    limit = MU * normal.force
    steps = 40
    force, delta, work = hysteresis_loop(model, normal.nodal_force, MU, amplitude, steps)
    kt0 = analytic.mindlin_stiffness_ratio(0.3) * 0.75 * analytic.hertz_force(1.0, 0.3, 1.0, 2.0)
    down = slice(steps - 1, 3 * steps)
    exact = analytic.masing_displacement(force[down] / limit, amplitude)
    # Masing unloading curve, 3 % of the amplitude delta* (issue tolerance)
    assert np.max(np.abs(delta[down] * kt0 / limit - exact)) < 0.03 * analytic.mindlin_displacement(amplitude)
    # reloading is the mirror image of unloading
    up = slice(3 * steps - 1, 5 * steps)
    assert np.allclose(delta[up], -delta[down], atol=1e-9 * abs(delta).max())
    # dissipation per cycle vs Mindlin-Deresiewicz, issue tolerance 5 %
    assert work * kt0 / limit ** 2 == pytest.approx(analytic.mindlin_dissipation(amplitude), rel=0.05)


def test_dissipation_closed_form_small_amplitude():
    x = np.array([1e-3, 1e-2])
    assert np.allclose(analytic.mindlin_dissipation(x), 1.5 * 4 / 27 * x ** 3, rtol=0.02)


@pytest.mark.slow
def test_result_keys_and_values():
    res = mindlin_contact(0.3, 0.4, 0.5)
    d = res.to_dict()
    assert list(d) == ["nu", "mu", "ratio", "kt0_over_kn", "stick_radius_over_b",
                       "tangential_stiffness_over_kt0", "dissipation"]
    assert d["stick_radius_over_b"] == pytest.approx(analytic.stick_radius(0.5), rel=0.03)
    assert d["tangential_stiffness_over_kt0"] == pytest.approx(analytic.tangent_stiffness_ratio(0.5), rel=0.03)
    assert d["dissipation"] == pytest.approx(analytic.mindlin_dissipation(0.5), rel=0.05)


@pytest.mark.parametrize("kwargs", [dict(mu=0.0), dict(mu=-1.0), dict(mu=np.inf), dict(ratio=1.0),
                                    dict(ratio=-0.1), dict(nu=0.5)])
def test_bad_input(kwargs):
    args = dict(nu=0.3, mu=0.5, ratio=0.5) | kwargs
    with pytest.raises(InputError):
        mindlin_contact(**args)
