"""Statistics of contact forces: distribution, reduced moments, friction mobilisation.

Statistics run over the force-carrying contacts (``Connectivity.carrying``) when
a mask is given, otherwise over every contact passed in. Notation of the seed
("other variables and characteristic features of granular systems in
equilibrium"; Agnolin & Roux, PRE 76, 061302, 2007):

    Z(alpha) = <F_N^alpha> / <F_N>^alpha,
    M1 = <|F_T| / F_N> over F_N > <F_N>,   M2 = <|F_T| / F_N> over F_N <= <F_N>.
"""
from dataclasses import dataclass

import numpy as np

from ..checks import positive
from ..errors import InputError

DEFAULT_ALPHAS = (2.0, 1.0 / 3.0, 5.0 / 3.0)


def reduced_moment(values, alpha):
    """Z(alpha) = <v^alpha> / <v>^alpha of positive values.

    Parameters
    ----------
    values : array_like, shape (M,)
        Non-negative values (F_N or |F_T|), not all zero.
    alpha : float
        Any finite exponent (alpha <= 0 needs every value > 0).

    Examples
    --------
    >>> reduced_moment([1.0, 3.0], 2.0)
    1.25
    """
    alpha = float(alpha)
    if not np.isfinite(alpha):
        raise InputError(f"alpha: the moment order must be a finite number, got {alpha}")
    v = np.asarray(values, dtype=np.float64)
    if v.size == 0:
        raise InputError("values: no contacts to average over (empty force set); check the force threshold")
    if np.any(v < 0) or not np.all(np.isfinite(v)):
        raise InputError("values: reduced moments need finite values >= 0")
    mean = v.mean()
    if mean == 0:
        raise InputError("values: every value is zero, <v> = 0 and Z(alpha) is undefined")
    if alpha <= 0 and np.any(v == 0):
        raise InputError(f"alpha: Z({alpha}) with alpha <= 0 needs every value > 0; drop the zero values")
    return float(np.mean((v / mean) ** alpha))


@dataclass(frozen=True)
class ForceStats:
    """Force statistics over a set of contacts.

    Attributes
    ----------
    n : int
        Number of contacts used.
    mean_fn : float
        <F_N>.
    Z : dict
        alpha -> Z(alpha) for the normal force.
    Z_t : dict
        alpha -> Z(alpha) for |F_T| (nan when every F_T is zero).
    M1, M2 : float
        Friction mobilisation above / below the mean normal force (nan if no
        contact falls in the class).
    sliding_fraction : float or None
        Fraction of contacts with |F_T| >= (1 - tol) mu F_N (None without mu
        or with mu = 0).
    """

    n: int
    mean_fn: float
    Z: dict
    Z_t: dict
    M1: float
    M2: float
    sliding_fraction: float | None


def _masked(forces, mask):
    fn, ft = forces.fn, np.linalg.norm(forces.ft, axis=1)
    if mask is not None:
        mask = np.asarray(mask, dtype=bool)
        if mask.shape != fn.shape:
            raise InputError(f"mask: expected {fn.shape[0]} booleans aligned with the forces, got shape {mask.shape}")
        fn, ft = fn[mask], ft[mask]
    if fn.size == 0 or fn.sum() == 0:
        raise InputError("forces: no force-carrying contact; the statistics need a loaded packing")
    return fn, ft


def mobilisation(fn, ft):
    """(M1, M2): mean |F_T|/F_N over F_N > <F_N> and over 0 < F_N <= <F_N>.

    Contacts with F_N = 0 carry no force and are left out of M2.
    """
    mean = fn.mean()
    high = fn > mean
    low = (fn <= mean) & (fn > 0)
    m1 = float(np.mean(ft[high] / fn[high])) if np.any(high) else float("nan")
    m2 = float(np.mean(ft[low] / fn[low])) if np.any(low) else float("nan")
    return m1, m2


def sliding_fraction(fn, ft, mu, tol=1e-3):
    """Fraction of contacts at the Coulomb limit, |F_T| >= (1 - tol) mu F_N (F_N > 0)."""
    mu = positive(mu, "mu", allow_inf=True)
    loaded = fn > 0
    return float(np.mean(ft[loaded] >= (1.0 - tol) * mu * fn[loaded]))


def force_statistics(forces, mask=None, alphas=DEFAULT_ALPHAS, mu=None, tol=1e-3):
    """Reduced moments, friction mobilisation and sliding fraction.

    Parameters
    ----------
    forces : Forces
    mask : array_like of bool, optional
        Contacts to use (e.g. ``Connectivity.carrying``).
    alphas : sequence of float
        Orders of Z(alpha); any finite values.
    mu : float, optional
        Friction coefficient for the sliding fraction (None or 0: not reported,
        since every frictionless contact is trivially at its limit).
    tol : float
        Relative distance to the Coulomb limit below which a contact slides
        (the DEM projects onto |F_T| = mu F_N^elastic; viscous parts move it slightly).

    Returns
    -------
    ForceStats
    """
    fn, ft = _masked(forces, mask)
    z_n = {float(a): reduced_moment(fn, a) for a in alphas}
    z_t = {float(a): (reduced_moment(ft, a) if ft.sum() > 0 else float("nan")) for a in alphas}
    m1, m2 = mobilisation(fn, ft)
    slide = None if mu is None or float(mu) == 0.0 else sliding_fraction(fn, ft, mu, tol)
    return ForceStats(n=int(fn.size), mean_fn=float(fn.mean()), Z=z_n, Z_t=z_t, M1=m1, M2=m2,
                      sliding_fraction=slide)


def force_distribution(forces, mask=None, bins=40, f_max=None):
    """Histogram estimate of the probability density P(F_N / <F_N>).

    Parameters
    ----------
    forces : Forces
    mask : array_like of bool, optional
    bins : int
        Number of equal bins on [0, f_max].
    f_max : float, optional
        Upper end in units of <F_N> (default: the largest reduced force).

    Returns
    -------
    centres, density : ndarray
        Bin centres and the normalised density (integral 1 over [0, f_max]
        when f_max covers every force).
    """
    fn, _ = _masked(forces, mask)
    f = fn / fn.mean()
    top = float(f.max()) if f_max is None else positive(f_max, "f_max")
    if int(bins) < 1:
        raise InputError(f"bins: need at least one bin, got {bins}")
    density, edges = np.histogram(f, bins=int(bins), range=(0.0, top))
    density = density / (f.size * np.diff(edges))
    return 0.5 * (edges[1:] + edges[:-1]), density
