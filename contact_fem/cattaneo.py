"""Cattaneo-Mindlin quantities of an identical pair at one load ratio, by finite elements.

Combines the normal solution (:mod:`.hertz`) and the stick/slip solver
(:mod:`.mindlin`) on the same model. Pair quantities in model units (E = 1,
indenter radius 1, depth 1, so the Hertz contact radius is 1): the pair
deflection is h = 2 depth and its tangential displacement delta = 2 t, so
K_N = dF_N/dh = 0.75 F_N (F_N ~ depth^(3/2)) and K_T = dQ/d delta.
"""
from dataclasses import dataclass

import numpy as np

from qsgran.checks import positive
from qsgran.errors import InputError

from .analytic import mindlin_stiffness_ratio
from .hertz import fit_pressure, solve_normal, surface_pressure
from .mindlin import drive_force, hysteresis_loop, no_slip_stiffness, stick_radius_estimate
from .model import body_model, check_nu


def check_ratio(ratio):
    """F_T/(mu F_N) must lie in [0, 1): at 1 the pair slides."""
    if not (0.0 <= float(ratio) < 1.0):
        raise InputError(f"ratio: F_T/(mu F_N) must lie in [0, 1), got {ratio}")
    return float(ratio)


def check_mu(mu):
    """Friction coefficient: finite and > 0."""
    mu = positive(mu, "mu")
    if not np.isfinite(mu):
        raise InputError("mu: the Cattaneo-Mindlin problem needs a finite friction coefficient")
    return mu


@dataclass(frozen=True)
class MindlinResult:
    """FE Cattaneo-Mindlin results at F_T = ratio mu F_N (dimensionless).

    ``dissipation`` is the energy dissipated per cycle +-F_T in units of
    (mu F_N)^2/K_T0, K_T0 = 2(1 - nu)/(2 - nu) K_N the closed-form no-slip stiffness
    (Mindlin-Deresiewicz: 1.5 [4.8 (1 - (1-x)^(5/3)) - 4 x (1 + (1-x)^(2/3))]).
    ``tangential_stiffness_over_kt0`` is the secant slope of the FE loading curve over
    ratio +- 0.05 (narrower near 0 and 1) divided by the FE K_T0. The loop is
    ``loop_force`` = F_T/(mu F_N) against ``loop_delta`` = delta K_T0/(mu F_N); ``r``,
    ``traction`` and ``pressure`` are the surface profiles q(r)/(mu p0) and p(r)/p0 at
    the load ratio, r in units of b.
    """

    nu: float
    mu: float
    ratio: float
    kt0_over_kn: float
    stick_radius_over_b: float
    tangential_stiffness_over_kt0: float
    dissipation: float
    loop_force: np.ndarray
    loop_delta: np.ndarray
    r: np.ndarray
    traction: np.ndarray
    pressure: np.ndarray

    def to_dict(self):
        """The JSON keys of ``contact-fem mindlin``."""
        keys = ("nu", "mu", "ratio", "kt0_over_kn", "stick_radius_over_b", "tangential_stiffness_over_kt0",
                "dissipation")
        return {k: float(getattr(self, k)) for k in keys}


def secant_window(ratio, half=0.05):
    """Ratios (lo, hi) around ``ratio`` for the secant stiffness, inside [0, 1)."""
    half = min(half, (1.0 - ratio) / 2.0)
    return max(ratio - half, 0.0), ratio + half


def mindlin_contact(nu, mu, ratio, n_b=10, steps=40):
    """Solve the Cattaneo-Mindlin problem of two identical spheres at F_T = ratio mu F_N.

    Parameters
    ----------
    nu : float
        Poisson's ratio in (-1, 0.5).
    mu : float
        Friction coefficient > 0 (the normalised results do not depend on it).
    ratio : float
        F_T/(mu F_N) in [0, 1).
    n_b : int
        P2 elements across the contact radius.
    steps : int
        Force increments per branch of the hysteresis loop.

    Returns
    -------
    MindlinResult
    """
    nu, mu, ratio = check_nu(nu), check_mu(mu), check_ratio(ratio)
    model = body_model(nu, int(n_b))
    normal = solve_normal(model, 1.0)
    load = normal.nodal_force
    r, p = surface_pressure(model.r_nodes, load)
    b, _ = fit_pressure(r, p, float(model.r_nodes[normal.active].max()))
    kn = 0.75 * normal.force
    kt0 = no_slip_stiffness(model, load)
    limit = mu * normal.force
    lo, hi = secant_window(ratio)
    delta, states = drive_force(model, load, mu, np.array([lo, ratio, hi]) * limit)
    c, _ = stick_radius_estimate(model, states[1], load, mu, b)
    force, loop_delta, work = hysteresis_loop(model, load, mu, ratio, steps)
    kt0_closed = mindlin_stiffness_ratio(nu) * kn
    _, q = surface_pressure(model.r_nodes, surface_traction(model, states[1], load, mu))
    p0 = p[0]
    return MindlinResult(nu, mu, ratio, kt0 / kn, c / b, (hi - lo) * limit / (delta[2] - delta[0]) / kt0,
                         work * kt0_closed / limit ** 2, force / limit, loop_delta * kt0_closed / limit,
                         r / b, q / (mu * p0), p / p0)


def surface_traction(model, state, normal_force, mu):
    """Tangential nodal x-forces: the reactions of stuck nodes, +-mu N_i on slipping ones."""
    n = len(model.r_nodes)
    reaction = model.tangential.reactions(state.u, state.force)[:n]
    slipping = state.contact & ~state.stick
    return np.where(slipping, state.sign * mu * np.where(slipping, normal_force, 0.0), reaction)
