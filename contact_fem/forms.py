"""Axisymmetric linear-elasticity forms for scikit-fem (mode 0 and Fourier mode 1).

Coordinates (x0, x1) = (r, z), z the depth into the body. scikit-fem has no
axisymmetric elasticity model, so the forms are written here from the strain
amplitudes (Zienkiewicz & Taylor, The Finite Element Method vol. 1, axisymmetric
solids under non-symmetric load; E. L. Wilson, AIAA J. 3, 2269, 1965). Quadrature
points never lie on the axis, so the 1/r terms are evaluated safely.
"""
import numpy as np
from skfem import BilinearForm


def lame(young, nu):
    """Lame constants (lambda, mu) of an isotropic solid."""
    return young * nu / ((1.0 + nu) * (1.0 - 2.0 * nu)), young / (2.0 * (1.0 + nu))


def mode0_strains(u, r):
    """(eps_rr, eps_tt, eps_zz, gamma_rz) of u = (U_r, U_z): U_r,r, U_r/r, U_z,z, U_r,z + U_z,r."""
    g = u.grad
    return g[0, 0], np.asarray(u)[0] / r, g[1, 1], g[0, 1] + g[1, 0]


def mode1_strains(u, r):
    """Strain amplitudes of u = (S, D, U_z), U_r = S + D, U_theta = S - D.

    cos terms: eps_rr = U_r,r, eps_tt = (U_r - U_theta)/r, eps_zz = U_z,z,
    gamma_rz = U_r,z + U_z,r; sin terms: gamma_rt = -[U_theta,r + (U_r - U_theta)/r],
    gamma_tz = -[U_theta,z + U_z/r]. A rigid x-translation (S = const, D = U_z = 0)
    has zero strain.
    """
    g, v = u.grad, np.asarray(u)
    return (g[0, 0] + g[1, 0], 2.0 * v[1] / r, g[2, 1], g[0, 1] + g[1, 1] + g[2, 0],
            -(g[0, 0] - g[1, 0] + 2.0 * v[1] / r), -(g[0, 1] - g[1, 1] + v[2] / r))


def _energy(lam, mu, normal, normal_t, shear, shear_t):
    trace, trace_t = sum(normal), sum(normal_t)
    return (lam * trace * trace_t + 2.0 * mu * sum(a * b for a, b in zip(normal, normal_t))
            + mu * sum(a * b for a, b in zip(shear, shear_t)))


def mode0_form(young, nu):
    """a(u, v) = 2 pi int r [lambda tr e tr e' + 2 mu e:e' + mu g_rz g'_rz] dr dz."""
    lam, mu = lame(young, nu)

    @BilinearForm
    def form(u, v, w):
        r = w.x[0]
        eu, ev = mode0_strains(u, r), mode0_strains(v, r)
        return 2.0 * np.pi * r * _energy(lam, mu, eu[:3], ev[:3], eu[3:], ev[3:])

    return form


def mode1_form(young, nu):
    """a(u, v) = pi int r [lambda tr tr' + 2 mu e:e' + mu (g_rz g'_rz + g_rt g'_rt + g_tz g'_tz)] dr dz.

    The factor is pi because int cos^2 = int sin^2 = pi over a turn; the load
    conjugate to S is the total x-force.
    """
    lam, mu = lame(young, nu)

    @BilinearForm
    def form(u, v, w):
        r = w.x[0]
        eu, ev = mode1_strains(u, r), mode1_strains(v, r)
        return np.pi * r * _energy(lam, mu, eu[:3], ev[:3], eu[3:], ev[3:])

    return form


def mode0_stress(grad, value, r, young, nu):
    """Stresses (sigma_rr, sigma_tt, sigma_zz, sigma_rz), tension positive, of a mode-0 field."""
    lam, mu = lame(young, nu)
    e_rr, e_tt, e_zz = grad[0, 0], value[0] / r, grad[1, 1]
    trace = e_rr + e_tt + e_zz
    return (lam * trace + 2 * mu * e_rr, lam * trace + 2 * mu * e_tt, lam * trace + 2 * mu * e_zz,
            mu * (grad[0, 1] + grad[1, 0]))
