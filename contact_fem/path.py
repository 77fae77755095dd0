"""Combined normal and tangential loading paths of an identical pair (Elata & Berryman 1996).

Units: E = 1 and sphere radius R = 1 (the indenter of :mod:`.model`, one body of
the pair), pair deflection h and pair tangential displacement delta, so the body
depth is h/2 and the contact-plane translation t = delta/2. The mesh is sized for
contact radii b = sqrt(h/2) <= 1, i.e. h <= 2.

At every step the normal problem is solved first (Goodman uncoupling), nodes that
enter the contact stick where they are, nodes that leave it become free, and the
tangential step is displacement-controlled. With mu = inf nothing slips and the
force of a proportional path is (2/3) K_T(h) delta, against K_T(h) delta for
normal-then-tangential loading (Mindlin & Deresiewicz 1953; Elata & Berryman,
Mech. Mater. 24, 229, 1996).
"""
from dataclasses import dataclass

import numpy as np

from qsgran.errors import InputError

from .analytic import mindlin_stiffness_ratio
from .hertz import solve_normal
from .mindlin import initial_state, solve_tangential, update_contact


@dataclass(frozen=True)
class PathResponse:
    """Forces along a path (h_k, delta_k) and the work done on the contact."""

    h: np.ndarray
    delta: np.ndarray
    fn: np.ndarray
    ft: np.ndarray
    work: float


def path_work(h, delta, fn, ft):
    """Work sum of F . du with midpoint forces (the rule of qsgran.laws.drive_path)."""
    return float(np.sum(0.5 * (fn[1:] + fn[:-1]) * np.diff(h) + 0.5 * (ft[1:] + ft[:-1]) * np.diff(delta)))


def fe_path(model, h, delta, mu):
    """Drive the FE pair along (h_k, delta_k), starting unloaded.

    Parameters
    ----------
    model : BodyModel
    h, delta : array_like, shape (K,)
        Pair deflection (>= 0 in contact, <= 2) and tangential displacement.
    mu : float
        Friction coefficient (``inf``: no slip).

    Returns
    -------
    PathResponse
    """
    h, delta = np.asarray(h, dtype=np.float64), np.asarray(delta, dtype=np.float64)
    if h.shape != delta.shape or h.ndim != 1:
        raise InputError(f"h, delta: expected two 1-D paths of equal length, got {h.shape} and {delta.shape}")
    state, fn, ft = None, [], []
    for hk, dk in zip(h, delta):
        normal = solve_normal(model, hk / 2.0)
        load = normal.nodal_force
        state = initial_state(model, load) if state is None else update_contact(model, state, load)
        state = solve_tangential(model, state, load, mu, "displacement", dk / 2.0)
        fn.append(normal.force)
        ft.append(state.force)
    fn, ft = np.array(fn), np.array(ft)
    return PathResponse(h, delta, fn, ft, path_work(h, delta, fn, ft))


def segments(points, steps):
    """Piecewise-linear path through ``points`` [(h, delta), ...], ``steps`` increments per segment."""
    points = np.asarray(points, dtype=np.float64)
    parts = [points[:1]]
    for a, b in zip(points[:-1], points[1:]):
        s = np.linspace(0.0, 1.0, steps + 1)[1:, None]
        parts.append(a + s * (b - a))
    path = np.vstack(parts)
    return path[:, 0], path[:, 1]


def normal_then_tangential(h1, delta1, steps=20):
    """h: 0 -> h1 at delta = 0, then delta: 0 -> delta1 at h1."""
    return segments([(0.0, 0.0), (h1, 0.0), (h1, delta1)], steps)


def proportional(h1, delta1, steps=40):
    """h and delta increased together from 0 to (h1, delta1)."""
    return segments([(0.0, 0.0), (h1, delta1)], steps)


def rectangle(h1, h2, delta1, steps=10, clockwise=True):
    """Load to h1, then the closed cycle (h1,0)-(h1,d1)-(h2,d1)-(h2,0)-(h1,0) or its reverse."""
    corners = [(h1, 0.0), (h1, delta1), (h2, delta1), (h2, 0.0), (h1, 0.0)]
    if not clockwise:
        corners = corners[::-1]
    return segments([(0.0, 0.0)] + corners, steps)


def no_slip_force(nu, h, delta, path):
    """Closed-form tangential force at the end of a mu = inf path, in the units of this module.

    K_T(h) = 2(1-nu)/(2-nu) K_N(h), K_N = (E~/2) sqrt(a h) with E~ = 1/(1 - nu^2), a = 2:
    ``"normal_then_tangential"`` gives K_T(h) delta, ``"proportional"`` (2/3) K_T(h) delta.
    """
    kt = mindlin_stiffness_ratio(nu) * 0.5 / (1.0 - nu ** 2) * np.sqrt(2.0 * h)
    factor = {"normal_then_tangential": 1.0, "proportional": 2.0 / 3.0}[path]
    return factor * kt * delta
