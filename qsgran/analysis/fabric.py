"""Fabric: the distribution of contact orientations (seed, "fabric" and "fabric in 2D").

3D, axisymmetric about a unit axis e: with cos(theta) = |n . e| in [0, 1], the
density P(cos theta) is expanded in Legendre polynomials,

    P = 1 + b2 P2(cos theta) + b4 P4(cos theta) + ...,
    b2 = (15/2) [<cos^2> - 1/3],
    b4 = (9/8) {35 [<cos^4> - 1/5] - 30 [<cos^2> - 1/3]}.

2D, symmetric about e: p(theta) = (1/2pi) (1 + sum a_k cos(k theta)) over the
even harmonics k = 2, 4, 6, 8 (p is pi-periodic), a_k = 2 <cos k theta>. This
labels a coefficient by its harmonic, so that <n n> along e is 1/2 + a_2/4 as in
the seed's matrix; the seed's inline "a_k = 2 <cos 2k theta>" labels the same
numbers by k = 1..4 (its a_1..a_4 are our a_2..a_8).
"""
from dataclasses import dataclass

import numpy as np
from numpy.polynomial import chebyshev

from ..checks import as_array
from ..errors import InputError

HARMONICS_2D = (2, 4, 6, 8)
AXES = {"x": 0, "y": 1, "z": 2}


def unit_axis(axis, d):
    """A unit vector from 'x'|'y'|'z' or a d-vector of non-zero length."""
    if isinstance(axis, str):
        if axis not in AXES or AXES[axis] >= d:
            raise InputError(f"axis: expected one of {list(AXES)[:d]} or a {d}-vector, got {axis!r}")
        e = np.zeros(d)
        e[AXES[axis]] = 1.0
        return e
    e = as_array(axis, "axis", shape=(d,))
    length = np.linalg.norm(e)
    if length == 0:
        raise InputError("axis: the axis vector has zero length; give a direction such as 'z' or (0, 0, 1)")
    return e / length


def _normals(contacts, mask):
    n = contacts.normal if mask is None else contacts.normal[np.asarray(mask, dtype=bool)]
    if len(n) == 0:
        raise InputError("contacts: no contact to compute a fabric from (empty contact set)")
    return n


@dataclass(frozen=True)
class Fabric:
    """Fabric tensor and orientation coefficients.

    Attributes
    ----------
    tensor : ndarray, shape (d, d)
        <n (x) n>, trace 1.
    axis : ndarray, shape (d,)
        Unit symmetry axis used for the coefficients.
    n : int
        Number of contacts.
    coefficients : dict
        3D: ``b2``, ``b4``; 2D: ``a2``, ``a4``, ``a6``, ``a8``.
    """

    tensor: np.ndarray
    axis: np.ndarray
    n: int
    coefficients: dict


def fabric(contacts, mask=None, axis="z"):
    """Fabric tensor and Legendre (3D) or Fourier (2D) coefficients about ``axis``.

    Parameters
    ----------
    contacts : Contacts
    mask : array_like of bool, optional
        Contacts to use (e.g. ``Connectivity.carrying``).
    axis : {'x', 'y', 'z'} or array_like
        Symmetry axis (default 'z'; in 2D use 'x' or 'y').

    Returns
    -------
    Fabric

    Examples
    --------
    A column of spheres along z (every normal on the axis: P = delta(cos - 1)):

    >>> from qsgran import Cell, Packing, find_contacts
    >>> p = Packing([[1, 1, 0.5], [1, 1, 1.5], [1, 1, 2.5]], [0.5] * 3, Cell.cube(3.0, 3))
    >>> f = fabric(find_contacts(p, gap=1e-9))
    >>> round(f.coefficients["b2"], 12), round(f.coefficients["b4"], 12)
    (5.0, 9.0)
    """
    n = _normals(contacts, mask)
    d = n.shape[1]
    e = unit_axis(axis, d)
    c = n @ e
    if d == 3:
        c2, c4 = np.mean(c ** 2), np.mean(c ** 4)
        coeffs = {"b2": 7.5 * (c2 - 1.0 / 3.0),
                  "b4": 9.0 / 8.0 * (35.0 * (c4 - 0.2) - 30.0 * (c2 - 1.0 / 3.0))}
    else:
        coeffs = {f"a{k}": 2.0 * float(np.mean(chebyshev.chebval(c, [0.0] * k + [1.0]))) for k in HARMONICS_2D}
    tensor = np.einsum("ci,cj->ij", n, n) / len(n)
    return Fabric(tensor=tensor, axis=e, n=len(n), coefficients={k: float(v) for k, v in coeffs.items()})


def orientation_histogram(contacts, mask=None, axis="z", bins=18):
    """Histogram of contact orientations about ``axis``, for polar plots.

    3D: density of cos(theta) = |n . e| on [0, 1] (the seed's P(cos theta),
    1 for an isotropic fabric). 2D: density of the angle theta of +/- n from e on
    [0, 2 pi) (1/2pi for an isotropic fabric).

    Returns
    -------
    centres, density : ndarray
        Bin centres (cos theta in 3D, theta in 2D) and density.
    """
    n = _normals(contacts, mask)
    d = n.shape[1]
    e = unit_axis(axis, d)
    if int(bins) < 1:
        raise InputError(f"bins: need at least one bin, got {bins}")
    if d == 3:
        values, span = np.abs(n @ e), (0.0, 1.0)
    else:
        perp = np.array([-e[1], e[0]])
        theta = np.arctan2(n @ perp, n @ e)
        values, span = np.mod(np.concatenate([theta, theta + np.pi]), 2.0 * np.pi), (0.0, 2.0 * np.pi)
    density, edges = np.histogram(values, bins=int(bins), range=span, density=True)
    return 0.5 * (edges[1:] + edges[:-1]), density
