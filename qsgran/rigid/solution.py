"""Result of a rigid-limit solve, and the checks every returned solution passes.

A solution is returned only if it is statically admissible to a relative 1e-9:

    max_k |(G^T f - F_ext)_k| / max(max_k |F_ext,k|, max_k sum_c |G_ck f_c|) <= tol,
    max_c max(-F_N,c, |F_T,c| - mu F_N,c) / <F_N> <= tol,

the first measured against the size of the terms that cancel in each
equilibrium row, the second against the mean normal force. Otherwise
:class:`qsgran.errors.SolverError` is raised: never a NaN or an inadmissible
force set.
"""
from dataclasses import dataclass, field

import numpy as np

from ..errors import SolverError
from ..network import contact_forces

TOL = 1e-9


@dataclass(frozen=True)
class RigidSolution:
    """Contact forces of a rigid network and how they were obtained.

    Attributes
    ----------
    status : str
        "optimal" (only optimal solutions are returned).
    objective_name : str
        "feasibility", "min-norm", "energy", "min", "max" or "load-factor".
    objective : float
        Optimal value in physical units: 0 (feasibility), sum f^2 / 2 (min-norm),
        f^T k^-1 f / 2 (energy), the functional (min / max), lambda* (load-factor).
    f : ndarray, shape (c N_c,)
        Forces on the rows of G: per contact F_N, then F_T along the tangent frame.
    rows_per_contact : int
    max_equilibrium_residual, max_cone_violation : float
        Relative measures defined in the module docstring.
    solve_s : float
        Wall time of the solver call (set-up excluded), seconds.
    iterations : int
    method : str
        "direct" (Clarabel API) or "cvxpy".
    load_factor : float or None
        lambda* for a load-factor solve.
    mechanism : ndarray or None
        Collapse mechanism q (velocities on the columns of G) of a load-factor
        solve, normalised to F_1 . q = 1 (see :func:`qsgran.rigid.load_factor`).
    """

    status: str
    objective_name: str
    objective: float
    f: np.ndarray
    rows_per_contact: int
    max_equilibrium_residual: float
    max_cone_violation: float
    solve_s: float
    iterations: int
    method: str
    load_factor: float | None = None
    mechanism: np.ndarray | None = None
    dofs: object = field(default=None, compare=False, repr=False)

    @property
    def fn(self):
        """Normal forces F_N, shape (N_c,)."""
        return self.f[:: self.rows_per_contact]

    @property
    def ft(self):
        """Tangential components in the tangent frame, shape (N_c, c - 1)."""
        return self.f.reshape(-1, self.rows_per_contact)[:, 1:]

    def forces(self, contacts):
        """:class:`qsgran.Forces` on the full contact list (zeros on removed contacts).

        Needs a solution of a problem built by :func:`qsgran.rigid.admissible_set`.
        """
        if self.dofs is None:
            raise SolverError("forces: this solution has no DofMap (the problem was built from a bare matrix); "
                              "use .f, or build the problem with qsgran.rigid.admissible_set")
        return contact_forces(self.f, contacts, self.dofs)

    def summary(self):
        """Scalar results as a dict (the JSON keys of ``qsgran rigid``)."""
        out = {"status": self.status, "objective": self.objective, "n_contacts": len(self.fn),
               "max_equilibrium_residual": self.max_equilibrium_residual,
               "max_cone_violation": self.max_cone_violation, "solve_s": self.solve_s}
        if self.load_factor is not None:
            out["load_factor"] = self.load_factor
        return out


def residuals(problem, f, load, reference=0.0):
    """Relative equilibrium residual and cone violation of forces f (module docstring).

    Parameters
    ----------
    problem : AdmissibleSet
    f : ndarray, shape (c N_c,)
    load : ndarray, shape (N_f,)
    reference : float
        A further load magnitude in the denominator (the size of F_0 and F_1 for a
        load factor, whose optimal load F_0 + lambda* F_1 may vanish).

    Returns
    -------
    (float, float)
    """
    G = problem.rigidity
    terms = np.abs(G).T @ np.abs(f)
    scale = max(np.abs(load).max(initial=0.0), terms.max(initial=0.0), reference)
    res = np.abs(G.T @ f - load).max(initial=0.0) / scale if scale > 0 else 0.0
    c = problem.rows_per_contact
    fn = f[::c]
    violation = -fn
    if problem.frictional:
        violation = np.maximum(violation, np.linalg.norm(f.reshape(-1, c)[:, 1:], axis=1) - problem.mu * fn)
    mean = np.abs(fn).mean() if len(fn) else 0.0
    cone = max(violation.max(initial=0.0), 0.0) / mean if mean > 0 else 0.0
    return float(res), float(cone)


def project_to_cones(problem, f):
    """Forces with every contact inside its cone (removes round-off violations).

    The nearest point in the coordinates (mu F_N, F_T), where the cone is the
    standard second-order cone.

    Projection of (t, x) = (mu F_N, F_T) on ||x|| <= t:
    unchanged inside, 0 inside the polar cone, else ((t + ||x||)/2)(1, x/||x||)
    (Boyd & Vandenberghe, Convex Optimization, 2004, ex. 8.3). Interior-point
    iterates violate the cones by round-off only, so the change is of that size;
    :func:`checked` then verifies equilibrium and cones on the result.
    """
    c = problem.rows_per_contact
    out = np.array(f, dtype=np.float64).reshape(-1, c)
    if not problem.frictional:
        out[:, 0] = np.maximum(out[:, 0], 0.0)
        return out.ravel()
    mu = problem.mu
    t, x = mu * out[:, 0], out[:, 1:]
    norm = np.linalg.norm(x, axis=1)
    outside = norm > t
    polar = outside & (norm <= -t)
    edge = outside & ~polar
    scale = 0.5 * (t[edge] + norm[edge])
    out[edge, 0] = scale / mu
    out[edge, 1:] = x[edge] * (scale / norm[edge])[:, None]
    out[polar] = 0.0
    return out.ravel()


def checked(problem, f, load, tol=TOL, reference=0.0):
    """Residuals of f, raising SolverError if either exceeds ``tol``."""
    if not np.all(np.isfinite(f)):
        raise SolverError("solver returned non-finite forces")
    res, cone = residuals(problem, f, load, reference)
    if res > tol or cone > tol:
        raise SolverError(f"solver returned forces outside the admissible set: equilibrium residual {res:.2e}, "
                          f"cone violation {cone:.2e} (relative, limit {tol:g}); tighten the solver tolerances")
    return res, cone
