"""Axisymmetric forms: rigid motions carry no energy, the forms are symmetric positive."""
import numpy as np
import pytest
from skfem import Basis, ElementTriP2, ElementVector

from contact_fem.forms import mode0_form, mode1_form
from contact_fem.mesh import contact_mesh, graded_axis
from qsgran.errors import InputError


@pytest.fixture(scope="module")
def mesh():
    return contact_mesh(n_b=3, length=10.0)


def test_graded_axis():
    x = graded_axis(4, fine=1.5, length=40.0)
    assert x[0] == 0 and x[-1] == pytest.approx(40.0) and np.all(np.diff(x) > 0)
    assert np.allclose(x[:7], np.arange(7) / 4)            # uniform spacing b/n_b, r = b is a node
    with pytest.raises(InputError):
        graded_axis(1.5)


def test_mode0_rigid_axial_translation(mesh):
    basis = Basis(mesh, ElementVector(ElementTriP2()), intorder=4)
    k = mode0_form(1.0, 0.3).assemble(basis)
    u = np.zeros(basis.N)
    u[basis.nodal_dofs[1]] = u[basis.facet_dofs[1]] = 1.0
    assert abs(u @ k @ u) < 1e-10 * abs(k.diagonal()).sum()
    assert abs(k - k.T).max() < 1e-12 * abs(k).max()


def test_mode1_rigid_translation_and_positivity(mesh):
    basis = Basis(mesh, ElementVector(ElementTriP2(), 3), intorder=4)
    k = mode1_form(1.0, 0.3).assemble(basis)
    u = np.zeros(basis.N)
    u[basis.nodal_dofs[0]] = u[basis.facet_dofs[0]] = 1.0                   # S = 1, D = U_z = 0: rigid x-translation
    assert abs(u @ k @ u) < 1e-10 * abs(k.diagonal()).sum()
    v = np.random.default_rng(0).standard_normal(basis.N)
    assert v @ k @ v > 0
