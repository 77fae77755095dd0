"""Fractal structure of loose (cohesive) packings in their periodic cell: mass-radius counts and the blob size.

Used by :mod:`qsgran.cohesion` on compressed aggregates (the seed's "fractal
structure below the blob size xi ~ 5-10 a"); :mod:`qsgran.aggregation` fits
unwrapped aggregates.
"""
import numpy as np
from scipy.spatial import cKDTree

from ..checks import as_array, positive
from ..errors import InputError
from ..packing import unit_ball_volume


def periodic_mass_radius(packing, r):
    """M(r): mean number of grain centres within r of a centre, periodic (orthorhombic cell, r < L/2).

    The mass-radius relation of a packing in its periodic cell (minimum image);
    cf. :func:`qsgran.aggregation.mass_radius` for an unwrapped aggregate.
    """
    H = packing.cell.H
    if np.any(np.abs(H - np.diag(np.diag(H))) > 0):
        raise InputError("packing: the periodic mass-radius count needs an orthorhombic (diagonal) cell")
    r = as_array(r, "r", shape=(None,))
    box = np.diag(H).copy()
    if r.max() >= box.min() / 2:
        raise InputError(f"r: radii must stay below half the smallest cell width {box.min() / 2:.6g}")
    tree = cKDTree(packing.cell.wrap(packing.x) % box, boxsize=box)
    return tree.count_neighbors(tree, r) / packing.n


def loose_structure(packing, r_min=1.5, r_max=5.0, n_r=12):
    """Mass-radius fractal dimension of a (compressed) packing and its blob size.

    Fits log M(r) = log A + d_F log r on [r_min, r_max] with the periodic counts of
    :func:`periodic_mass_radius`, and returns the crossover :func:`blob_size`
    of the fit (infinite when d_F >= d: no fractal range).

    Returns
    -------
    dimension_f, prefactor, xi : float
    """
    r = np.geomspace(positive(r_min, "r_min"), positive(r_max, "r_max"), int(n_r))
    slope, intercept = np.polyfit(np.log(r), np.log(periodic_mass_radius(packing, r)), 1)
    xi = blob_size(np.exp(intercept), slope, packing) if slope < packing.d else float("inf")
    return float(slope), float(np.exp(intercept)), xi


def blob_size(prefactor, dimension_f, packing):
    """Crossover length xi where the fractal mass A r^d_F meets the mean mass n V_d r^d.

    Below xi a loose packing is fractal, above it homogeneous (the seed's "blob
    size", xi ~ 5-10 a at P* = 0.01):

        xi = (A / (n V_d))^(1 / (d - d_F)),  n = N / V the number density,

    with V_d r^d the volume of a ball of radius r.
    """
    d = packing.d
    if not dimension_f < d:
        raise InputError(f"dimension_f: a crossover needs d_F < d = {d}, got {dimension_f}")
    density = packing.n / packing.cell.volume
    return float((prefactor / (density * unit_ball_volume(d) * 2.0 ** d)) ** (1.0 / (d - dimension_f)))
