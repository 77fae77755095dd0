"""Minimum-norm admissible forces by a semismooth Newton method on the dual.

The minimum-norm problem min (1/2) |x|^2 over A x = b, x in K (x = f / s in the
scaled unknowns of :class:`qsgran.rigid.problem.Reduced`, K the product of the
Coulomb cones ||F_T|| <= mu F_N) has the smooth, unconstrained convex dual

    phi(y) = (1/2) |Pi_K(A^T y)|^2 - b . y,    grad phi = A Pi_K(A^T y) - b,

(Moreau's decomposition: min_{x in K} (1/2)|x|^2 - y . A x = -(1/2)|Pi_K(A^T y)|^2).
Its minimiser y gives the optimal forces x = Pi_K(A^T y), inside the cones by
construction and balanced to the accuracy of grad phi = 0, and y are the
multipliers (velocities) of the equilibrium rows. The projection is
piecewise smooth and strongly semismooth, so Newton's method with the
generalised Hessian A J A^T (J = dPi_K/dv, a d x d block per contact) converges
locally quadratically (Qi & Sun, Math. Program. 58, 353, 1993; for the
second-order cone, Hayashi, Yamashita & Fukushima, SIAM J. Optim. 15, 593,
2005). An Armijo line search on phi makes it global. Each iteration factorises
A J A^T, with the sparsity of the stiffness matrix, by
:class:`qsgran.rigid.frontal.FrontalCholesky`.

If the load is not admissible phi is unbounded below and the iteration does not
converge: :func:`min_norm` then returns None and the caller falls back on the
interior point method, which returns the mechanism.
"""
import numpy as np
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from ..errors import SolverError
from .frontal import FrontalCholesky

MAX_ITER = 40
STALL = 10                   # give up when the residual has not halved in this many iterations
FRONTAL_MIN_ROWS = 2000      # below this, SuperLU is as fast and needs no grain geometry


def project(v, mu, cs):
    """Pi_K(v) per contact and the d x d blocks of its Jacobian.

    For v = (n, t), r = |t|, the projection on ||t|| <= mu n is v inside the
    cone, 0 in its polar (mu r <= -n), and otherwise
    ((n + mu r) / (1 + mu^2)) (1, mu t / r), whose Jacobian is
    e e^T + (alpha mu / r) (0 + (I - u u^T)) with e = (1, mu u) / sqrt(1 + mu^2),
    u = t / r, alpha = (n + mu r) / (1 + mu^2) (Boyd & Vandenberghe, Convex
    Optimization, 2004, ex. 8.3). Frictionless (cs = 1): max(v, 0).

    Returns
    -------
    x : ndarray (n,)
    J : ndarray (n / cs, cs, cs)
    """
    V = v.reshape(-1, cs)
    if cs == 1:
        on = V[:, 0] >= 0
        return np.where(on, v, 0.0), on.astype(float)[:, None, None]
    n, t = V[:, 0], V[:, 1:]
    r = np.linalg.norm(t, axis=1)
    inside = r <= mu * n
    edge = ~inside & (mu * r > -n)
    X = np.where(inside[:, None], V, 0.0)
    J = np.zeros((len(V), cs, cs))
    J[inside] = np.eye(cs)
    alpha = (n[edge] + mu * r[edge]) / (1 + mu * mu)
    u = t[edge] / r[edge, None]
    e = np.concatenate([np.ones((len(u), 1)), mu * u], axis=1)
    X[edge] = alpha[:, None] * e
    tangent = np.eye(cs - 1) - u[:, :, None] * u[:, None, :]
    J[edge] = e[:, :, None] * e[:, None, :] / (1 + mu * mu)
    J[edge, 1:, 1:] += (alpha * mu / r[edge])[:, None, None] * tangent
    return X.ravel(), J


def min_norm(red, tol=1e-11, max_iter=MAX_ITER):
    """Scaled minimum-norm forces x and multipliers y, or None if Newton fails.

    Parameters
    ----------
    red : Reduced
    tol : float
        Stop when max |A x - b| <= tol max(max |b|, max (|A| |x|)).

    Returns
    -------
    (x, y, iterations) or None
    """
    problem = red.problem
    A = red.equilibrium.tocsr()
    b = red.rhs(problem.load)
    mu, cs = problem.mu, problem.cone_size
    absA = abs(A)
    linear = _linear_solver(red, A)
    y = np.zeros(A.shape[0])
    x, J = project(A.T @ y, mu, cs)
    J[:] = np.eye(cs)                        # at the apex, the inner Jacobian I: first step = least squares
    phi = 0.5 * x @ x - b @ y
    history = []
    for it in range(max_iter):
        g = A @ x - b
        history.append(np.abs(g).max() / max(np.abs(b).max(), (absA @ np.abs(x)).max()))
        if history[-1] <= tol:
            return x, y, it
        if it >= STALL and min(history[-STALL:]) > 0.5 * min(history[:-STALL]):
            return None                      # no progress: most likely an inadmissible load (phi unbounded)
        H = _hessian(A, J, cs)
        try:
            step = -linear(H)(g)
        except SolverError:
            return None
        found = _line_search(A, b, y, step, g @ step, phi, mu, cs)
        if found is None:
            return None
        y, x, J, phi = found
    return None


def _hessian(A, J, cs):
    """A J A^T + delta I, delta a 1e-10 relative regularisation (mechanisms, open contacts)."""
    nc = J.shape[0]
    blocks = sp.bsr_matrix((J, np.arange(nc), np.arange(nc + 1)), shape=(nc * cs, nc * cs)).tocsr()
    H = (A @ blocks @ A.T).tocsr()
    delta = 1e-10 * max(H.diagonal().max(), 1e-300)
    return H + delta * sp.eye(H.shape[0], format="csr")


def _line_search(A, b, y, step, slope, phi, mu, cs, sigma=1e-4):
    """Armijo backtracking on phi (with a round-off allowance); None if no decrease is found."""
    t = 1.0
    allowance = 1e-13 * (abs(phi) + 1.0)
    for _ in range(40):
        y_new = y + t * step
        x, J = project(A.T @ y_new, mu, cs)
        phi_new = 0.5 * x @ x - b @ y_new
        if phi_new <= phi + sigma * t * slope + allowance:
            return y_new, x, J, phi_new
        t *= 0.5
    return None


def _linear_solver(red, A):
    """A factory H -> (g -> H^{-1} g): nested-dissection fronts for large packings, else SuperLU."""
    problem = red.problem
    geometry = problem.geometry
    if geometry is None or A.shape[0] < FRONTAL_MIN_ROWS:
        def superlu(H):
            try:
                return spla.splu(H.tocsc(), permc_spec="MMD_AT_PLUS_A").solve
            except RuntimeError as exc:
                raise SolverError(f"Newton system: {exc}") from None
        return superlu
    groups, root, coords = _grain_groups(red)
    pattern = (abs(A) @ abs(A).T).tocsr()
    frontal = FrontalCholesky(pattern, groups, root, coords, geometry[1])
    return lambda H: frontal.factor(H).solve


def _grain_groups(red):
    """Reduced-row indices of each kept grain's dofs, the strain rows, and the grain coordinates."""
    problem = red.problem
    dofs = problem.dofs
    n_kept = len(dofs.grains)
    owner = np.full(problem.rigidity.shape[1], -1)
    owner[: n_kept * dofs.d] = np.repeat(np.arange(n_kept), dofs.d)
    if dofs.n_rot:
        owner[dofs.rotations] = np.repeat(np.arange(n_kept), dofs.n_rot)
    own = owner[red.cols]
    order = np.argsort(own, kind="stable")
    counts = np.bincount(own[own >= 0], minlength=n_kept)
    split = np.split(order[np.count_nonzero(own < 0):], np.cumsum(counts)[:-1])
    present = counts > 0
    groups = [g for g, keep in zip(split, present) if keep]
    return groups, np.flatnonzero(own < 0), problem.geometry[0][present]
