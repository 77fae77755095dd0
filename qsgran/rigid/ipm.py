"""The maximum load factor by a primal-dual interior point method with nested-dissection solves.

In cone coordinates u = (mu F_N, F_T) / s (each block in the standard
second-order cone Q; frictionless: u = F_N / s >= 0) and B = A diag(1/mu, 1, ...),
the load factor problem of :func:`qsgran.rigid.load_factor` is

    min -lambda   s.t.  B u - lambda b_1 = b_0,   u in Q,

with dual  B^T y + z = 0,  b_1 . y = 1,  z in Q. Each iteration solves the Newton
system with Nesterov-Todd scaling W (W z = W^{-1} u = l, per cone), reduced to

    [B W^2 B^T   -b_1] [dy     ]
    [b_1^T        0  ] [dlambda] = rhs,

whose block M = B W^2 B^T has the sparsity of the stiffness matrix and is
factorised by :class:`qsgran.rigid.frontal.FrontalCholesky` (or SuperLU when
small), once per iteration for Mehrotra's predictor and corrector (Vandenberghe,
"The CVXOPT linear and quadratic cone program solvers", 2010, sections 1-4;
Nesterov & Todd, SIAM J. Optim. 8, 324, 1998). The infeasible start needs a
feasible, bounded problem: :func:`load_factor` returns None when it does not
converge and Clarabel (homogeneous embedding, certificates) takes over.
"""
import numpy as np
import scipy.sparse as sp

from ..errors import SolverError
from .newton import _linear_solver

MAX_ITER = 60
STALL = 10                   # give up when the worst residual has not halved in this many iterations


def load_factor(red, direction, tol=1e-10, gap_tol=1e-9, max_iter=MAX_ITER):
    """(x, lambda, y, iterations) on the scaled problem, or None without convergence.

    Stops when the scaled residuals are below ``tol`` and the duality gap u . z,
    which bounds the error of lambda, is below ``gap_tol`` (1 + |lambda|).

    x are the scaled forces on the used rows, y the multipliers of the kept
    equilibrium rows (the mechanism is -y up to normalisation).
    """
    problem = red.problem
    mu, cs = problem.mu, problem.cone_size
    A = red.equilibrium.tocsr()
    b0, b1 = red.rhs(problem.load), red.rhs(direction)
    n = A.shape[1]
    dinv = np.tile(np.r_[1.0 / mu, np.ones(cs - 1)], n // cs) if problem.frictional else np.ones(n)
    B = (A @ sp.diags(dinv)).tocsr()
    linear = _linear_solver(red, A)
    u, z = _unit(n, cs), _unit(n, cs)
    y, lam = np.zeros(A.shape[0]), 0.0
    norms = (1.0 + np.abs(b0).max(), 1.0 + np.abs(b1).max())
    history = []
    for it in range(max_iter):
        rp = b0 + lam * b1 - B @ u
        rd = B.T @ y + z
        rl = 1.0 - b1 @ y
        gap = u @ z
        history.append(max(np.abs(rp).max() / max(norms), np.abs(rd).max(), abs(rl), gap / (1.0 + abs(lam)) * tol
                           / gap_tol))
        if history[-1] <= tol:
            return dinv * u, lam, y, it
        if it >= STALL and min(history[-STALL:]) > 0.5 * min(history[:-STALL]):
            return None                      # no progress: infeasible or unbounded, Clarabel decides
        try:
            step = _iteration(B, b1, u, z, rp, rd, rl, cs, linear)
        except (SolverError, FloatingPointError):
            return None
        if step is None:
            return None
        du, dz, dy, dlam, alpha = step
        u, z, y, lam = u + alpha * du, z + alpha * dz, y + alpha * dy, lam + alpha * dlam
    return None


def _unit(n, cs):
    """The identity element e of the product cone (1, 0, ..., 0) per block."""
    e = np.zeros((n // cs, cs))
    e[:, 0] = 1.0
    return e.ravel()


def _iteration(B, b1, u, z, rp, rd, rl, cs, linear):
    """One Mehrotra predictor-corrector step: (du, dz, dy, dlambda, step length)."""
    W, Winv, l = nt_scaling(u, z, cs)
    W2 = np.einsum("cij,cjk->cik", W, W)
    nc = len(W)
    M = B @ sp.bsr_matrix((W2, np.arange(nc), np.arange(nc + 1)), shape=(nc * cs, nc * cs)) @ B.T
    M = M.tocsr()
    M = M + sp.diags(1e-14 * np.maximum(M.diagonal(), 1e-300), format="csr")        # relative per row
    solve = linear(M)
    v2 = solve(b1)
    mu_gap = (l @ l) / nc

    def direction(target):
        """Newton direction for the complementarity target l o (W dz + W^-1 du) = target.

        The equilibrium rows are refined (up to 3 extra solves): M is ill-conditioned
        near the optimum, and its error would otherwise accumulate in B u - lambda b_1.
        """
        Wrc = apply(W, jordan_divide(l, target, cs))            # W dz + W^-1 du = rc
        du, dz, dy, dlam = reduced(rp - B @ (Wrc + apply(W2, rd)), rl, rd)
        du = du + Wrc
        for _ in range(3):
            error = rp - (B @ du - b1 * dlam)
            if np.abs(error).max() <= 1e-3 * np.abs(rp).max(initial=0.0) + 1e-15 * norm_b:
                break
            corrections = reduced(error, 0.0, 0.0)
            du, dz, dy, dlam = (a + b for a, b in zip((du, dz, dy, dlam), corrections))
        return du, dz, dy, dlam

    def reduced(r1, r_lambda, r_dual):
        """Solve M dy - b_1 dlambda = r1, b_1 . dy = r_lambda; dz = -r_dual - B^T dy, du = -W^2 dz (+ W rc)."""
        v1 = solve(r1)
        dlam = (r_lambda - b1 @ v1) / (b1 @ v2)
        dy = v1 + dlam * v2
        dz = -r_dual - B.T @ dy
        return -apply(W2, dz), dz, dy, dlam

    norm_b = max(np.abs(b1).max(), np.abs(B).max())
    ll = jordan(l, l, cs)
    aff = direction(-ll)
    alpha = min(1.0, _max_step(u, z, aff[0], aff[1], cs))
    sigma = (((u + alpha * aff[0]) @ (z + alpha * aff[1])) / (u @ z)) ** 3
    corr = jordan(apply(Winv, aff[0]), apply(W, aff[1]), cs)
    e = _unit(len(u), cs)
    du, dz, dy, dlam = direction(sigma * mu_gap * e - ll - corr)
    alpha = min(1.0, 0.99 * _max_step(u, z, du, dz, cs))
    if not np.isfinite(alpha) or alpha <= 1e-12:
        return None
    return du, dz, dy, dlam, alpha


def nt_scaling(u, z, cs):
    """Nesterov-Todd scaling per cone: W, W^{-1} (cs x cs, symmetric) and l = W z = W^{-1} u.

    With J = diag(1, -1, ...), u_ = u / sqrt(u^T J u), z_ = z / sqrt(z^T J z),
    gamma = sqrt((1 + z_ . u_) / 2) and w = (u_ + J z_) / (2 gamma) (w^T J w = 1),
    the matrix 2 w w^T - J maps z_ to u_; its square root is 2 v v^T - J with
    v = (w + e) / sqrt(2 (w_0 + 1)). With eta = (u^T J u / z^T J z)^(1/4):
    W = eta (2 v v^T - J), W^{-1} = (2 J v v^T J - J) / eta.
    """
    U, Z = u.reshape(-1, cs), z.reshape(-1, cs)
    sign = np.r_[1.0, -np.ones(cs - 1)]
    uju, zjz = np.einsum("ci,ci,i->c", U, U, sign), np.einsum("ci,ci,i->c", Z, Z, sign)
    if np.any(uju <= 0) or np.any(zjz <= 0):
        raise FloatingPointError("an iterate left the interior of the cones")
    ub, zb = U / np.sqrt(uju)[:, None], Z / np.sqrt(zjz)[:, None]
    gamma = np.sqrt(0.5 * (1.0 + np.einsum("ci,ci->c", zb, ub)))
    w = (ub + zb * sign) / (2.0 * gamma)[:, None]
    v = w.copy()
    v[:, 0] += 1.0
    v /= np.sqrt(2.0 * (w[:, 0] + 1.0))[:, None]
    eta = (uju / zjz) ** 0.25
    J = np.diag(sign)
    W = eta[:, None, None] * (2.0 * v[:, :, None] * v[:, None, :] - J)
    Jv = v * sign
    Winv = (2.0 * Jv[:, :, None] * Jv[:, None, :] - J) / eta[:, None, None]
    return W, Winv, apply(W, z)


def apply(blocks, v):
    """Block-diagonal matrix (per cone) times a vector."""
    return np.einsum("cij,cj->ci", blocks, v.reshape(len(blocks), -1)).ravel()


def jordan(x, y, cs):
    """Jordan product of the second-order cone per block: (x . y, x_0 y_1 + y_0 x_1)."""
    X, Y = x.reshape(-1, cs), y.reshape(-1, cs)
    out = np.empty_like(X)
    out[:, 0] = np.einsum("ci,ci->c", X, Y)
    out[:, 1:] = X[:, :1] * Y[:, 1:] + Y[:, :1] * X[:, 1:]
    return out.ravel()


def jordan_divide(x, r, cs):
    """v with x o v = r per block: v_0 = (x_0 r_0 - x_1 . r_1) / (x_0^2 - |x_1|^2), v_1 = (r_1 - v_0 x_1) / x_0."""
    X, R = x.reshape(-1, cs), r.reshape(-1, cs)
    det = X[:, 0] ** 2 - np.einsum("ci,ci->c", X[:, 1:], X[:, 1:])
    v0 = (X[:, 0] * R[:, 0] - np.einsum("ci,ci->c", X[:, 1:], R[:, 1:])) / det
    out = np.empty_like(X)
    out[:, 0] = v0
    out[:, 1:] = (R[:, 1:] - v0[:, None] * X[:, 1:]) / X[:, :1]
    return out.ravel()


def _max_step(u, z, du, dz, cs):
    """Largest alpha keeping u + alpha du and z + alpha dz in the cones (first root of the J-norm)."""
    return min(_cone_step(u, du, cs), _cone_step(z, dz, cs))


def _cone_step(x, d, cs):
    if cs == 1:
        return float(np.where(d < 0, -x / np.where(d < 0, d, -1.0), np.inf).min(initial=np.inf))
    X, D = x.reshape(-1, cs), d.reshape(-1, cs)
    sign = np.r_[1.0, -np.ones(cs - 1)]
    a = np.einsum("ci,ci,i->c", D, D, sign)
    b = np.einsum("ci,ci,i->c", X, D, sign)
    c = np.einsum("ci,ci,i->c", X, X, sign)
    disc = b * b - a * c
    root = np.sqrt(np.maximum(disc, 0.0))
    denom = -b + root
    ok = (disc >= 0) & (denom > 0)
    steps = np.where(ok, c / np.where(ok, denom, 1.0), np.inf)
    return float(steps.min(initial=np.inf))
