"""FrontalFactor (multifrontal LU / Cholesky kept for solves) against scipy's sparse solvers."""
import numpy as np
import pytest
import scipy.sparse as sp
import scipy.sparse.linalg as spla

from qsgran import Forces, InputError, SolverError, from_name
from qsgran.network.counts import grain_dof_table
from qsgran.network.factor import FrontalFactor
from qsgran.network.stiffness import stiffness_matrix

import softspheres

LAW = from_name("linear-linear", kn=1.0, kt_over_kn=0.5, mu=0.5)


@pytest.fixture(scope="module")
def grain_block():
    """K_uu + 1e-3 I of a 3D soft packing with random tangential forces (non-symmetric), its dofs and positions."""
    p, c, f = softspheres.soft_packing(60, 3, 0.72, seed=4)
    rng = np.random.default_rng(1)
    ft = rng.normal(size=(len(c), 3))
    ft -= np.einsum("ca,ca->c", ft, c.normal)[:, None] * c.normal
    K, dofs = stiffness_matrix(p, c, LAW, forces=Forces(f.fn, 0.3 * f.fn[:, None] * ft))
    n_in = dofs.strain.start
    A = (K[:n_in][:, :n_in] + 1e-3 * sp.eye(n_in)).tocsr()
    return A, grain_dof_table(dofs), p.cell.wrapped_fractional(p.x[dofs.grains]), p.cell.widths()


def test_lu_solve_matches_superlu(grain_block):
    """Shift 1e-3 K_N: condition <~ 1e4, so 1e-10 relative agreement leaves a margin of ~1e2 over round-off."""
    A, table, coords, widths = grain_block
    assert abs(A - A.T).max() > 1e-6 * abs(A).max()
    b = np.random.default_rng(2).normal(size=(A.shape[0], 3))
    x = FrontalFactor(A, table, coords, widths, mode="lu", leaf_size=8).solve(b)
    ref = spla.splu(A.tocsc()).solve(b)
    assert np.abs(x - ref).max() <= 1e-10 * np.abs(ref).max()
    assert FrontalFactor(A, table, coords, widths, leaf_size=8).solve(b[:, 0]).shape == (A.shape[0],)


def test_cholesky_solve_matches_superlu(grain_block):
    A, table, coords, widths = grain_block
    S = (0.5 * (A + A.T)).tocsr()
    b = np.random.default_rng(3).normal(size=A.shape[0])
    x = FrontalFactor(S, table, coords, widths, mode="cholesky", leaf_size=8).solve(b)
    assert np.abs(x - spla.spsolve(S.tocsc(), b)).max() <= 1e-10 * np.abs(x).max()


def test_bad_input_and_indefinite_matrix(grain_block):
    A, table, coords, widths = grain_block
    with pytest.raises(InputError, match="mode"):
        FrontalFactor(A, table, coords, widths, mode="qr")
    with pytest.raises(InputError, match="grain"):
        FrontalFactor(A, table[:-1], coords[:-1], widths)
    with pytest.raises(InputError, match="b: expected"):
        FrontalFactor(A, table, coords, widths).solve(np.ones(A.shape[0] + 1))
    S = (0.5 * (A + A.T)).tocsr()
    with pytest.raises(SolverError, match="positive definite"):
        FrontalFactor(S - 2.0 * abs(S).max() * sp.eye(S.shape[0]), table, coords, widths, mode="cholesky")
