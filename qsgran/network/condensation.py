"""Static condensation of a stiffness matrix on the cell strain, factorised once.

With q = (q_u, e) the grain dofs and the cell strain (Voigt, engineering shears,
compression positive) and K the stiffness matrix of
:mod:`qsgran.network.stiffness`, the grains relax at fixed strain when

    (K_uu + eps I) q_u = -K_ue e,    i.e.  q_u = -X e,   X = (K_uu + eps I)^{-1} K_ue,

and the cell rows then carry K q = S e with the Schur complement

    S = K_ee - K_eu X = V C      (shared/methods.md eq. (4); Maloney & Lemaitre,
                                  PRE 74, 016118, 2006).

eps = 1e-10 max diag K_uu regularises the global translations and floppy modes
(exact in the limit when K is positive semi-definite, K_ue being orthogonal to
the null vectors of K_uu). K_uu is factorised once
(:class:`~qsgran.network.factor.FrontalFactor`: Cholesky fronts when K is
symmetric, LU fronts otherwise, e.g. with tangential forces F_T != 0), X is
computed by one solve with the d(d+1)/2 columns of K_ue, and every later load
increment costs a product with X:

* strain increment de: q = (-X de, de);
* stress increment d sigma: S de = V d sigma, then as above (the block
  elimination of K q = (0, V d sigma)).
"""
from dataclasses import dataclass, field

import numpy as np
import scipy.sparse as sp

from ..errors import InputError, SolverError
from .counts import grain_dof_table
from .factor import FrontalFactor

REGULARISATION = 1e-10
SYMMETRY_TOL = 1e-12        # |K - K^T| <= this max|K|: Cholesky fronts


@dataclass(frozen=True)
class Condensation:
    """K_uu factorised, X = (K_uu + eps I)^{-1} K_ue and S = K_ee - K_eu X.

    Attributes
    ----------
    K : scipy.sparse.csr_matrix (N_f, N_f)
        The stiffness matrix condensed.
    dofs : DofMap
    volume : float
        Cell volume V (S / V = C).
    S : ndarray (nv, nv)
    X : ndarray (N_f - nv, nv)
    eps : float
        The regularisation of K_uu.
    factor : FrontalFactor or None
        The factorisation of K_uu + eps I (None without grain dofs), for other solves.
    """

    K: sp.csr_matrix = field(repr=False)
    dofs: object = field(repr=False)
    volume: float
    S: np.ndarray
    X: np.ndarray = field(repr=False)
    eps: float
    factor: FrontalFactor | None = field(repr=False)

    def strain_increment(self, strain):
        """q = (-X de, de): the grains relaxed under the strain increment de."""
        de = self._increment(strain, "strain")
        return np.r_[-self.X @ de, de]

    def stress_increment(self, stress, tol=1e-12):
        """q solving K q = (0, V d sigma): de = S^{-1} V d sigma, then :meth:`strain_increment`.

        Raises
        ------
        SolverError
            If S is singular (its smallest singular value <= tol times the largest):
            the network has a macroscopic mechanism, along which no stress
            increment is carried; impose a strain increment instead.
        """
        ds = self._increment(stress, "stress")
        s = np.linalg.svd(self.S, compute_uv=False)
        if len(s) == 0 or not s.min() > tol * max(s.max(), 1e-300):
            raise SolverError("stress: the condensed stiffness S = V C is singular (a macroscopic mechanism); "
                              "impose a strain increment instead")
        return self.strain_increment(np.linalg.solve(self.S, self.volume * ds))

    def _increment(self, value, name):
        nv = self.dofs.n_strain
        value = np.asarray(value, dtype=np.float64)
        if value.shape != (nv,) or not np.all(np.isfinite(value)):
            raise InputError(f"{name}: expected a finite Voigt vector of length {nv}, got shape {value.shape}")
        return value


def condensation(K, dofs, packing):
    """Factorise K_uu + eps I once and condense K on the cell strain.

    Parameters
    ----------
    K : sparse matrix (N_f, N_f)
        On the columns of ``dofs`` (grain dofs first, then the strain).
    dofs : DofMap
        With the cell strain columns.
    packing : Packing
        Positions of the kept grains, for the nested-dissection ordering.

    Returns
    -------
    Condensation

    Raises
    ------
    SolverError
        If K_uu + eps I is singular (or not positive definite when K is symmetric).
    """
    if not dofs.cell:
        raise InputError("dofs: the condensation needs the cell strain columns; build the network with cell=True")
    K = sp.csr_matrix(K)
    n_in, nv = dofs.strain.start, dofs.n_strain
    if K.shape != (dofs.n_dof, dofs.n_dof):
        raise InputError(f"K: expected shape ({dofs.n_dof}, {dofs.n_dof}), got {K.shape}")
    Kuu, Kue, Keu = K[:n_in][:, :n_in], K[:n_in][:, n_in:], K[n_in:][:, :n_in]
    Kee = K[n_in:][:, n_in:].toarray()
    diag = Kuu.diagonal()
    eps = REGULARISATION * (diag.max() if n_in and diag.max() > 0 else 1.0)
    if n_in == 0:
        return Condensation(K, dofs, packing.cell.volume, Kee, np.zeros((0, nv)), eps, None)
    A = (Kuu + eps * sp.eye(n_in)).tocsr()
    asym = abs(A - A.T).max() if A.nnz else 0.0
    symmetric = asym <= SYMMETRY_TOL * abs(A).max()
    if symmetric:
        A = 0.5 * (A + A.T)
    coords = packing.cell.wrapped_fractional(packing.x[dofs.grains])
    factor = FrontalFactor(A, grain_dof_table(dofs), coords, packing.cell.widths(),
                           mode="cholesky" if symmetric else "lu")
    X = factor.solve(Kue.toarray())
    return Condensation(K, dofs, packing.cell.volume, Kee - Keu @ X, X, eps, factor)
