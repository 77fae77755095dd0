"""Static condensation of an FE stiffness onto contact-surface dofs plus a far-field load.

The contact problems are linear except for the unilateral and friction conditions
on a few surface dofs. With the far boundary displacement prescribed as
``scale * g`` (a point-load solution of unknown amplitude) and other Dirichlet
dofs zero, the reactions on the surface dofs c are affine in (u_c, scale):

    r_c = S u_c + scale f,  S = K_cc - K_ci K_ii^-1 K_ic,
    f = K_cf g - K_ci K_ii^-1 K_if g,

so the active-set iterations run on a small dense system, with a single sparse
factorisation of K_ii (the speed-up suggested in shared/methods.md section 4.4).
"""
import numpy as np
from scipy.sparse.linalg import splu

from qsgran.errors import SolverError


class Condensed:
    """Schur complement of K onto ``surface`` dofs, with a far-field column.

    Parameters
    ----------
    stiffness : scipy.sparse matrix, shape (n, n)
    surface : ndarray of int
        Condensed dofs c.
    zero : ndarray of int
        Dofs held at zero.
    far : ndarray of int
        Dofs prescribed as ``scale * far_values``.
    far_values : ndarray
        Unit far-field displacement g on ``far``.
    """

    def __init__(self, stiffness, surface, zero, far, far_values):
        n = stiffness.shape[0]
        fixed = np.zeros(n, dtype=bool)
        fixed[np.concatenate([surface, zero, far])] = True
        self.n = n
        self.surface, self.far = np.asarray(surface), np.asarray(far)
        self.far_values = np.asarray(far_values, dtype=np.float64)
        self.interior = np.flatnonzero(~fixed)
        k = stiffness.tocsr()
        k_ii = k[self.interior][:, self.interior].tocsc()
        k_ic = k[self.interior][:, self.surface].toarray()
        k_if_g = k[self.interior][:, self.far] @ self.far_values
        try:
            factor = splu(k_ii, permc_spec="MMD_AT_PLUS_A", options={"SymmetricMode": True})
            self._solves = factor.solve(np.column_stack([k_ic, k_if_g]))
        except RuntimeError as exc:
            raise SolverError(f"stiffness: interior block is singular ({exc}); check the Dirichlet dofs") from None
        k_ci = k[self.surface][:, self.interior]
        self.schur = k[self.surface][:, self.surface].toarray() - k_ci @ self._solves[:, :-1]
        self.schur = 0.5 * (self.schur + self.schur.T)
        self.far_column = k[self.surface][:, self.far] @ self.far_values - k_ci @ self._solves[:, -1]

    def reactions(self, u_surface, scale):
        """Nodal forces r_c = S u_c + scale f on the surface dofs."""
        return self.schur @ u_surface + scale * self.far_column

    def expand(self, u_surface, scale):
        """Full dof vector for surface values u_c and far-field amplitude ``scale``."""
        u = np.zeros(self.n)
        u[self.surface] = u_surface
        u[self.far] = scale * self.far_values
        u[self.interior] = -self._solves[:, :-1] @ u_surface - scale * self._solves[:, -1]
        return u
