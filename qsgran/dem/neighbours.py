"""Two-level Verlet neighbour lists with skins in the periodic deformable cell.

A candidate pair (i < j) is listed when its surfaces are closer than the skin
delta_s, |r_ij| < R_i + R_j + delta_s, with r_ij the nearest periodic image. The
candidates are searched with a periodic k-d tree in fractional coordinates, whose
radius is scaled by |H^-1|_2 (the largest fractional length of a Cartesian vector
of unit length), then filtered in real space (shared/methods.md section 5.4).
The pairs evaluated at every step are the candidates closer than a smaller
pair skin delta_p (:func:`near_pairs`): in a dense packing most candidates within
0.15 a are not in contact, and this inner list, rebuilt from the candidates
without a tree search, is a quarter shorter at delta_p = 0.02 a. Each list is
rebuilt when the grains may have moved enough to bring an unlisted pair within
its range (:func:`moved_beyond`). The spring history (elastic F_T, K_T, previous
branch vector) is carried across rebuilds by the pair key k = i N + j, matched
with ``np.searchsorted``; new pairs start with no tangential force.
"""
import numpy as np
from scipy.spatial import cKDTree

from ..cell import Cell
from ..errors import InputError

PAIR_SKIN = 0.02  # delta_p in mean diameters


def build_pairs(s, H, radii, skin, d):
    """Listed pairs of fractional positions s (N, 3) in the padded cell H (3, 3).

    Returns
    -------
    pi, pj : ndarray of int64, shape (M,)
        Sorted by key i N + j, with i < j.
    image : ndarray of float64, shape (M, 3)
        Integer image shifts of j (as floats, padded).
    branch : ndarray, shape (M, 3)
        r = H (s_j - s_i + m).
    """
    cell = Cell(H[:d, :d])
    cutoff = 2.0 * radii.max() + skin
    if np.any(cell.widths() <= 2.0 * cutoff):
        raise InputError(f"n: the periodic cell (widths {np.round(cell.widths(), 3).tolist()}) is narrower than "
                         f"twice the neighbour range {cutoff:.3g}; use more grains")
    frac = s[:, :d] - np.floor(s[:, :d])
    frac[frac >= 1.0] = 0.0
    tree = cKDTree(frac, boxsize=1.0)
    found = tree.query_pairs(cutoff * np.linalg.norm(cell.inverse, 2), output_type="ndarray")
    found = np.sort(found, axis=1)
    dx = (frac[found[:, 1]] - frac[found[:, 0]]) @ cell.H.T
    branch, image = cell.minimum_image(dx)
    keep = np.linalg.norm(branch, axis=1) < radii[found[:, 0]] + radii[found[:, 1]] + skin
    found, image, branch = found[keep], image[keep], branch[keep]
    order = np.argsort(found[:, 0] * len(radii) + found[:, 1], kind="stable")
    pad = np.zeros((len(order), 3))
    pad_branch = np.zeros((len(order), 3))
    pad[:, :d] = image[order]
    pad_branch[:, :d] = branch[order]
    return found[order, 0].copy(), found[order, 1].copy(), pad, pad_branch


def near_pairs(candidates, s, H, radii, pair_skin):
    """The candidates whose surfaces are closer than ``pair_skin``.

    Parameters
    ----------
    candidates : (pi, pj, image)
        Candidate pairs sorted by key, with their image shifts (M, 3) as floats.
    s : (N, 3) fractional positions; H : (3, 3) padded cell matrix

    Returns
    -------
    pi, pj, image, branch
        As :func:`build_pairs`, with r = H (s_j - s_i + m).
    """
    pi, pj, image = candidates
    branch = (s[pj] - s[pi] + image) @ H.T
    keep = np.sqrt(np.sum(branch ** 2, axis=1)) < radii[pi] + radii[pj] + pair_skin
    return pi[keep], pj[keep], image[keep], branch[keep]


def moved_beyond(s, s_ref, H, H_ref, rmax, skin, margin):
    """True if the grains moved enough since a list was built (s_ref, H_ref) that a pair farther apart
    than ``skin`` then may now be closer than ``skin - margin``:
    2 max|H (s - s_ref)| + |H H_ref^-1 - 1|_F (2 R_max + skin) > margin."""
    worst = np.sqrt(np.max(np.sum(((s - s_ref) @ H.T) ** 2, axis=1), initial=0.0))
    strain = np.linalg.norm(H @ np.linalg.inv(H_ref) - np.eye(3))
    return 2.0 * worst + strain * (2.0 * rmax + skin) > margin


def carry_history(old_keys, new_keys, old_arrays, fresh_arrays):
    """Copy the per-pair history of pairs present in both lists.

    Parameters
    ----------
    old_keys, new_keys : ndarray of int64
        Sorted pair keys i N + j of the old and new lists.
    old_arrays : sequence of ndarray
        History arrays aligned with ``old_keys``.
    fresh_arrays : sequence of ndarray
        Arrays aligned with ``new_keys`` holding the values for new pairs; the
        entries of pairs already listed are overwritten from ``old_arrays``.
    """
    if len(old_keys) == 0 or len(new_keys) == 0:
        return fresh_arrays
    where = np.searchsorted(old_keys, new_keys)
    where = np.minimum(where, len(old_keys) - 1)
    found = old_keys[where] == new_keys
    for old, fresh in zip(old_arrays, fresh_arrays):
        fresh[found] = old[where[found]]
    return fresh_arrays


def image_codes(image):
    """Distinct image vectors of the pairs and, per pair, the row of its image.

    Parameters
    ----------
    image : (M, 3) float64 integer-valued image shifts

    Returns
    -------
    table : (K, 3) float64
        Distinct rows (K <= 27 for a minimum-image list).
    code : (M,) int64
    """
    if len(image) == 0:
        return np.zeros((1, 3)), np.zeros(0, dtype=np.int64)
    table, code = np.unique(image, axis=0, return_inverse=True)
    return np.ascontiguousarray(table, dtype=np.float64), code.reshape(-1).astype(np.int64)


def pair_constants(pi, pj, radii, mass, frozen):
    """Reduced diameter a* = 4 R_i R_j/(R_i + R_j) and mass m* of each pair.

    m* = m_i m_j/(m_i + m_j), or the mass of the mobile grain when the other one
    is frozen (infinite mass); the viscous force of a pair of frozen grains does
    not act on anything.
    """
    ri, rj = radii[pi], radii[pj]
    mi, mj = mass[pi], mass[pj]
    mstar = np.where(frozen[pi], mj, np.where(frozen[pj], mi, mi * mj / (mi + mj)))
    return 4.0 * ri * rj / (ri + rj), mstar


def wall_list(x, radii, frozen, height, axis, skin):
    """Mobile grains whose surface is closer than the skin to the wall x[axis] = height (sorted)."""
    gap = x[:, axis] - radii - height
    return np.flatnonzero((gap < skin) & ~frozen).astype(np.int64)
