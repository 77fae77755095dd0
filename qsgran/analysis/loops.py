"""Independent loops of a periodic contact network, and force indeterminacy with rolling resistance.

Loops. The contact network is a multigraph on the N grains (two grains may touch
through two periodic images). Its cyclomatic number, the number of independent
loops, is

    L = N_c - N + C        (C connected components, isolated grains included),

which counts a loop closed through the periodic boundary (around the torus) like
any other (R. Diestel, *Graph Theory*, Springer, ch. 1.9). Unwrapping a component
along a spanning tree (X_j = X_i + r_ij on tree edges, X = x + H k) leaves each
other contact with a lattice vector H w, w = k_i + m - k_j: the loop it closes
winds around the torus when w != 0. The winding rank of a component is the rank
of its w's (0 for an island, up to d).

Force indeterminacy with rolling resistance. When every contact transmits a
normal force, a tangential force and a rolling torque (d - 1 components in 3D),
the unknowns per contact are c_r = 3 (2D) or 5 (3D, no twisting torque) and the
degree of force indeterminacy is h = c_r N_c - rank G_r, with G_r the rigidity
matrix of :func:`rolling_rigidity_matrix` (h = dim ker G_r^T, the number of
independent self-stress states; Roux, PRE 61, 6802, 2000, for the
cohesionless counts). Gilabert, Roux & Castellanos (PRE 75, 011303, 2007; the
seed, "model cohesive powders") relate it to the loops.

Exact relation in 2D (derived here; checked against G_r in the tests). A 2D contact
with rolling resistance is a rigid joint (all three relative motions blocked), so
ker G_r holds the rigid motions of each component: a common rotation theta and
translations with u_j - u_i = theta e_z x r_ij along each contact. Summed around a
loop the branch vectors add up to H w, so the rotation survives only if every loop
closes in real space (winding rank 0). Hence rank G_r = 3N - sum_C (2 + [winding = 0])
and

    h = 3 N_c - rank G_r = 3 L - W,

W the number of components that wind around the torus: h = 3 L for an island, and a
ring of disks closed through the periodic boundary gives h = 2 (uniform normal
force and rolling torque), not 3. With the twisting torque as well (``twisting=True``,
3D rigid joints) the same argument gives h = 6 L - sum_C lost_C, lost = 0, 2, 3
rotations for winding rank 0, 1, >= 2 (:func:`rigid_joint_indeterminacy`).
"""
from collections import deque
from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp

from ..errors import InputError
from ..network.rigidity import tangent_frame

DENSE_LIMIT = 6000


@dataclass(frozen=True)
class LoopCount:
    """Result of :func:`loop_count`.

    Attributes
    ----------
    loops : int
        Cyclomatic number L = N_c - N + C.
    n_grains, n_contacts, components : int
    labels : ndarray of int64, shape (N,)
        Component of each grain.
    winding : ndarray of int64, shape (C,)
        Rank of the loop lattice vectors w of each component (0: closes in real space).
    shifts : ndarray of int64, shape (N, d)
        Unwrapping shifts k: X = x + H k places each component in one piece.
    """

    loops: int
    n_grains: int
    n_contacts: int
    components: int
    labels: np.ndarray
    winding: np.ndarray
    shifts: np.ndarray

    @property
    def wrapping(self):
        """W, the number of components with a loop around the torus."""
        return int(np.count_nonzero(self.winding))


@dataclass(frozen=True)
class Indeterminacy:
    """Result of :func:`force_indeterminacy`.

    Attributes
    ----------
    h : int
        Degree of force indeterminacy c_r N_c - rank G_r.
    k_total : int
        dim ker G_r (rigid motions included); h - k_total = c_r N_c - N_f.
    rank, n_rows, n_dof : int
    gap : float
        Smallest singular value counted as nonzero / largest (column-scaled G_r).
    zero_max : float
        Largest singular value counted as zero / largest (0 if none).
    """

    h: int
    k_total: int
    rank: int
    n_rows: int
    n_dof: int
    gap: float
    zero_max: float


def _adjacency(n_grains, ij):
    """Adjacency lists: for each grain, (neighbour, contact index, +1 if the grain is i else -1)."""
    adjacency = [[] for _ in range(n_grains)]
    for c, (i, j) in enumerate(ij):
        adjacency[i].append((j, c, 1))
        adjacency[j].append((i, c, -1))
    return adjacency


def _spanning_shifts(n_grains, ij, image):
    """Component labels and unwrapping shifts k along breadth-first spanning trees."""
    d = image.shape[1]
    labels = np.full(n_grains, -1, dtype=np.int64)
    shifts = np.zeros((n_grains, d), dtype=np.int64)
    adjacency = _adjacency(n_grains, ij)
    count = 0
    for root in range(n_grains):
        if labels[root] >= 0:
            continue
        labels[root] = count
        queue = deque([root])
        while queue:
            g = queue.popleft()
            for other, c, sign in adjacency[g]:
                if labels[other] < 0:  # tree edge: X_other = X_g +- r_c, so k_other = k_g +- m_c
                    labels[other] = count
                    shifts[other] = shifts[g] + sign * image[c]
                    queue.append(other)
        count += 1
    return labels, shifts, count


def loop_count(n_grains, contacts):
    """Independent loops L = N_c - N + C of a periodic contact network and their winding.

    Parameters
    ----------
    n_grains : int
        Number of grains N (grains without contacts are components of their own).
    contacts : Contacts
        Contacts with their image shifts (two contacts of one pair through two
        images are two edges).

    Returns
    -------
    LoopCount
    """
    n_grains = int(n_grains)
    ij, image = np.asarray(contacts.ij, dtype=np.int64), np.asarray(contacts.image, dtype=np.int64)
    if len(ij) and (ij.min() < 0 or ij.max() >= n_grains):
        raise InputError(f"contacts: grain indices must lie in [0, {n_grains}); pass the packing's N")
    labels, shifts, count = _spanning_shifts(n_grains, ij, image)
    w = shifts[ij[:, 0]] + image - shifts[ij[:, 1]] if len(ij) else np.zeros((0, image.shape[1]), np.int64)
    winding = np.zeros(count, dtype=np.int64)
    for comp in np.unique(labels[ij[:, 0]][np.any(w != 0, axis=1)]):
        winding[comp] = np.linalg.matrix_rank(w[labels[ij[:, 0]] == comp].astype(np.float64))
    return LoopCount(len(ij) - n_grains + count, n_grains, len(ij), count, labels, winding, shifts)


def rigid_joint_indeterminacy(loops, d):
    """h of a network of rigid joints from its loops: 3 L - W (2D), 6 L - sum lost (3D).

    A rigid joint blocks every relative motion of the two grains (2D: with rolling
    resistance; 3D: with rolling and twisting resistance); see the module
    docstring for the derivation. In 3D a component loses 0, 2 or 3 rigid
    rotations for winding rank 0, 1 or >= 2.

    Parameters
    ----------
    loops : LoopCount
    d : {2, 3}
    """
    if d == 2:
        return 3 * loops.loops - loops.wrapping
    if d == 3:
        lost = np.select([loops.winding == 0, loops.winding == 1], [0, 2], 3)
        return 6 * loops.loops - int(lost.sum())
    raise InputError(f"d: the dimension must be 2 or 3, got {d}")


def rolling_rigidity_matrix(packing, contacts, twisting=False):
    """Rigidity matrix G_r of contacts transmitting F_N, F_T and a rolling torque.

    Columns per grain: translation u_i (d), then scaled rotation w_i = R_i theta_i
    (1 in 2D, 3 in 3D), grain-major blocks [u_0, w_0, u_1, w_1, ...]. Rows per
    contact c = (i, j), with lever arms l = R - h/2 to the middle of the overlap
    (l_i + l_j = |r|, so that rigid motions are exact zero modes, as in the DEM):

    * n . Delta and t_k . Delta, Delta = u_i - u_j + (l_i theta_i + l_j theta_j) x n
      the approach of i to j at the contact (network rigidity matrix convention);
    * rolling: s t_k . (theta_i - theta_j) (2D: s (theta_i - theta_j)), s = |r|/2;
    * twisting (3D, optional): s n . (theta_i - theta_j).

    By virtual work G_r^T f is the external load (force, torque / R per grain)
    balancing the contact forces and torques f.

    Returns
    -------
    scipy.sparse.csr_matrix, shape (c_r N_c, N (d + d(d-1)/2))
    """
    d = packing.d
    block = d + d * (d - 1) // 2
    n = contacts.normal
    i, j = contacts.ij[:, 0], contacts.ij[:, 1]
    ri, rj = packing.radii[i][:, None], packing.radii[j][:, None]
    li, lj = ri - 0.5 * contacts.overlap[:, None], rj - 0.5 * contacts.overlap[:, None]
    s = 0.5 * np.linalg.norm(contacts.branch, axis=1)[:, None]
    axes = np.concatenate([n[:, None, :], tangent_frame(n)], axis=1)          # rows n, t_1 (, t_2)
    rows = []
    for k in range(d):  # e . Delta: u_i - u_j, and theta . (n x e) l per grain, with theta = w / R
        e, lever = axes[:, k, :], _cross_rows(n, axes[:, k, :])
        rows.append(np.concatenate([e, lever * li / ri, -e, lever * lj / rj], axis=1))
    rolling = [axes[:, k, :] for k in range(1, d)] + ([n] if twisting else []) if d == 3 else [np.ones((len(n), 1))]
    zero = np.zeros((len(n), d))
    for e in rolling:   # s e . (theta_i - theta_j)
        rows.append(np.concatenate([zero, e * s / ri, zero, -e * s / rj], axis=1))
    values = np.stack(rows, axis=1)                                             # (Nc, c_r, 2 block)
    cols = np.concatenate([i[:, None] * block + np.arange(block), j[:, None] * block + np.arange(block)], axis=1)
    c_r = values.shape[1]
    row_index = np.arange(len(n))[:, None, None] * c_r + np.arange(c_r)[None, :, None]
    return sp.coo_matrix((values.ravel(), (np.broadcast_to(row_index, values.shape).ravel(),
                                           np.broadcast_to(cols[:, None, :], values.shape).ravel())),
                         shape=(c_r * len(n), packing.n * block)).tocsr()


def _cross_rows(n, e):
    """Coefficients of theta in e . (theta x n) = theta . (n x e): (Nc, 3) in 3D, (Nc, 1) in 2D."""
    if n.shape[1] == 2:
        return (n[:, 0] * e[:, 1] - n[:, 1] * e[:, 0])[:, None]
    return np.cross(n, e)


def force_indeterminacy(packing, contacts, twisting=False, tol=1e-9):
    """Degree of force indeterminacy h = c_r N_c - rank G_r with rolling resistance.

    The rank is decided on the singular values of G_r with unit-norm columns: s
    counts as zero when s <= tol s_max (dense SVD, N_f up to 6000).

    Parameters
    ----------
    packing : Packing
    contacts : Contacts
    twisting : bool
        Also transmit a twisting torque (3D rigid joints).
    tol : float
        Relative singular-value threshold, 0 < tol < 1.

    Returns
    -------
    Indeterminacy
    """
    tol = float(tol)
    if not (0.0 < tol < 1.0):
        raise InputError(f"tol: the relative rank tolerance must lie in (0, 1), got {tol}")
    G = rolling_rigidity_matrix(packing, contacts, twisting)
    m, n_dof = G.shape
    if n_dof > DENSE_LIMIT:
        raise InputError(f"packing: {n_dof} degrees of freedom exceed the dense rank limit {DENSE_LIMIT}; "
                         f"use fewer grains (N <= {DENSE_LIMIT // (3 if packing.d == 2 else 6)})")
    dense = G.toarray()
    norms = np.linalg.norm(dense, axis=0)
    dense /= np.where(norms > 0, norms, 1.0)[None, :]
    sv = np.linalg.svd(dense, compute_uv=False) if m else np.zeros(0)
    s_max = sv.max() if len(sv) else 1.0
    rank = int(np.sum(sv > tol * s_max))
    gap = float(sv[rank - 1] / s_max) if rank else 0.0
    zero_max = float(sv[rank] / s_max) if rank < len(sv) else 0.0
    return Indeterminacy(m - rank, n_dof - rank, rank, m, n_dof, gap, zero_max)
