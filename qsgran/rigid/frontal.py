"""Sparse Cholesky factorisation of grain-coupled matrices, nested dissection and dense fronts.

The Newton systems of :mod:`qsgran.rigid.newton`, H = A J A^T + delta I with
A = G^T, couple a grain only to the grains it touches, like the stiffness
matrix. They are factorised H = R^T R by the multifrontal method (Duff & Reid,
ACM TOMS 9, 302, 1983) on the nested-dissection tree of
:func:`qsgran.network.elimination.dissection_plan` (George, SIAM J. Numer.
Anal. 10, 345, 1973). Each front, with V its own dofs and B the later dofs it
touches, is reduced by dense BLAS operations,

    R_V^T R_V = M_VV,    W = R_V^{-T} M_VB,    M_BB <- M_BB - W^T W,

and (R_V, W) are kept for the solves. On the N = 4000 frictional network this
beats SuperLU and Clarabel's own sparse LDL^T, whose minimum-degree orderings
fill the factor more (bench/rigid.py).
"""
import numpy as np
import scipy.linalg as la
import scipy.sparse as sp
from scipy.linalg.blas import dsyrk

from ..errors import SolverError
from ..network.elimination import _extend_add_upper, dissection_plan


class FrontalCholesky:
    """Symbolic analysis for one sparsity: the dissection tree and each front's dofs.

    Parameters
    ----------
    pattern : sparse matrix (n, n)
        A symmetric matrix whose sparsity contains that of every matrix factorised.
    groups : list of ndarray of int
        The dofs of each grain; every dof not in ``root`` belongs to exactly one.
    root : ndarray of int
        Dofs eliminated last (the cell strain: they touch every contact).
    coords, widths : ndarray
        Fractional grain positions in [0, 1) and cell widths (for the bisections).
    """

    def __init__(self, pattern, groups, root, coords, widths, leaf_size=32):
        table = np.array([np.resize(g, max(map(len, groups))) for g in groups])   # padded: owners only
        graph, order, rank, last = dissection_plan(sp.csr_matrix(pattern), table, coords, widths, leaf_size)
        self.root = np.asarray(root, dtype=np.int64)
        self.fronts, self.children = [], []
        boundary, index = {}, {}
        for node in order:
            near = [graph[node.grains].indices] + [boundary.pop(id(c)) for c in node.children]
            near = np.unique(np.concatenate(near))
            bgrains = near[rank[near] > last[id(node)]]
            bgrains = bgrains[np.argsort(rank[bgrains])]
            vdofs = np.concatenate([groups[g] for g in node.grains] + [np.zeros(0, dtype=np.int64)])
            bdofs = np.concatenate([groups[g] for g in bgrains] + [self.root])
            boundary[id(node)] = bgrains
            index[id(node)] = len(self.fronts)
            self.fronts.append((vdofs.astype(np.int64), bdofs.astype(np.int64)))
            self.children.append([index[id(c)] for c in node.children])
        self.n = pattern.shape[0]
        self._factors = None

    def factor(self, H):
        """Numeric factorisation of H (symmetric positive definite, upper triangles read).

        Raises
        ------
        SolverError
            If a pivot block is not positive definite.
        """
        H = sp.csr_matrix(H)
        where = np.full(self.n, -1, dtype=np.int64)
        updates, factors = {}, []
        for k, (vdofs, bdofs) in enumerate(self.fronts):
            nv = len(vdofs)
            fdofs = np.concatenate([vdofs, bdofs])
            where[fdofs] = np.arange(len(fdofs))
            rows = H[vdofs][:, fdofs].toarray()
            MVV, MVB = np.ascontiguousarray(rows[:, :nv]), np.asfortranarray(rows[:, nv:])
            MBB = np.zeros((len(bdofs), len(bdofs)), order="F")
            for child in self.children[k]:
                cdofs, U = updates.pop(child)
                _extend_add_upper(MVV, MVB, MBB, nv, where[cdofs], U)
            where[fdofs] = -1
            R, W, U = _front(MVV, MVB, MBB)
            factors.append((R, W))
            updates[k] = (bdofs, U)
        _, U = updates.pop(len(self.fronts) - 1)
        S = H[self.root][:, self.root].toarray() + np.triu(U) + np.triu(U, 1).T
        self._factors = (factors, _cholesky(S))
        return self

    def solve(self, b):
        """x = H^{-1} b with the last factorisation (forward then backward substitution)."""
        if self._factors is None:
            raise SolverError("FrontalCholesky.solve: call factor(H) first")
        factors, R_root = self._factors
        y = np.array(b, dtype=np.float64)
        for (vdofs, bdofs), (R, W) in zip(self.fronts, factors):
            if len(vdofs):
                yv = la.solve_triangular(R, y[vdofs], trans="T", check_finite=False)
                y[vdofs] = yv
                y[bdofs] -= W.T @ yv
        root = self.root
        if len(root):
            y[root] = la.solve_triangular(R_root, la.solve_triangular(R_root, y[root], trans="T",
                                                                      check_finite=False), check_finite=False)
        for (vdofs, bdofs), (R, W) in zip(reversed(self.fronts), reversed(factors)):
            if len(vdofs):
                y[vdofs] = la.solve_triangular(R, y[vdofs] - W @ y[bdofs], check_finite=False)
        return y


def _cholesky(M):
    """Upper Cholesky factor of the dense block M (upper triangle read)."""
    if M.shape[0] == 0:
        return M
    try:
        return la.cholesky(M, lower=False, check_finite=False, overwrite_a=True)
    except la.LinAlgError:
        raise SolverError("Newton system: a pivot block is not positive definite") from None


def _front(MVV, MVB, MBB):
    """R_V, W = R_V^{-T} M_VB and the update M_BB - W^T W (upper triangle) of one front."""
    R = _cholesky(MVV)
    if MVV.shape[0] == 0 or MBB.shape[0] == 0:
        return R, np.zeros((MVV.shape[0], MBB.shape[0])), MBB
    W = la.solve_triangular(R, MVB, trans="T", lower=False, check_finite=False, overwrite_b=True)
    return R, W, dsyrk(-1.0, W, beta=1.0, c=MBB, trans=1, lower=0, overwrite_c=1)
