"""Closed forms of the Hertz and Cattaneo-Mindlin-Deresiewicz contact problems.

Single body (elastic half-space, Young modulus E, Poisson ratio nu, shear modulus
G = E/(2(1+nu))) pressed by a rigid frictionless paraboloid of radius R, which is
also one sphere of a pair of identical spheres (Johnson, Contact Mechanics, 1985,
sections 3.2, 4.2, 7.1-7.3; Mindlin 1949; Mindlin & Deresiewicz 1953).
"""
import numpy as np


def shear_modulus(young, nu):
    """G = E / (2 (1 + nu))."""
    return young / (2.0 * (1.0 + nu))


def hertz_force(young, nu, radius, deflection):
    """Force of a pair of identical spheres, F_N = (E~ sqrt(a) / 3) h^(3/2), a = 2 R, E~ = E/(1 - nu^2)."""
    return young / (1.0 - nu ** 2) * np.sqrt(2.0 * radius) / 3.0 * deflection ** 1.5


def hertz_contact_radius(radius, deflection):
    """Contact radius of the pair, b = sqrt(a h) / 2 (Johnson eq. 4.22 with R* = a/4)."""
    return np.sqrt(2.0 * radius * deflection) / 2.0


def hertz_p0(young, nu, radius, deflection):
    """Maximum pressure p0 = 3 F / (2 pi b^2) (Johnson eq. 4.23)."""
    b = hertz_contact_radius(radius, deflection)
    return 3.0 * hertz_force(young, nu, radius, deflection) / (2.0 * np.pi * b ** 2)


def hertz_pressure(r, b, p0):
    """p(r) = p0 sqrt(1 - r^2/b^2) for r < b, else 0."""
    return p0 * np.sqrt(np.clip(1.0 - (np.asarray(r) / b) ** 2, 0.0, None))


def hertz_axis_stresses(z, b, p0, nu):
    """Stresses on the axis under Hertz pressure, compression positive (Johnson eq. 3.45).

    sigma_z = p0 / (1 + z^2/b^2),
    sigma_r = p0 [(1 + nu)(1 - (z/b) arctan(b/z)) - 1 / (2 (1 + z^2/b^2))].
    """
    s = np.asarray(z, dtype=np.float64) / b
    sigma_z = p0 / (1.0 + s ** 2)
    with np.errstate(divide="ignore"):
        atan = np.where(s > 0, np.arctan(1.0 / np.where(s > 0, s, 1.0)), np.pi / 2)
    sigma_r = p0 * ((1.0 + nu) * (1.0 - s * atan) - 0.5 / (1.0 + s ** 2))
    return sigma_r, sigma_z


def hertz_tau_max(nu, samples=20001):
    """Maximum shear stress on the axis, tau_1 = max (sigma_z - sigma_r)/2, and its depth.

    Returns (tau_max / p0, depth / b); about (0.31, 0.48) for nu = 0.3 (Johnson 4.2).
    """
    z = np.linspace(1e-6, 3.0, samples)
    sigma_r, sigma_z = hertz_axis_stresses(z, 1.0, 1.0, nu)
    tau = 0.5 * np.abs(sigma_z - sigma_r)
    k = int(np.argmax(tau))
    return float(tau[k]), float(z[k])


def boussinesq(r, z, force, young, nu):
    """Displacements (u_r, u_z) of a half-space under a normal point force (Johnson eq. 3.23).

    u_r = (1+nu) P/(2 pi E) [r z/rho^3 - (1-2nu) r/(rho (rho+z))],
    u_z = (1+nu) P/(2 pi E) [z^2/rho^3 + 2(1-nu)/rho], rho = sqrt(r^2 + z^2), z into the body.
    """
    rho = np.hypot(r, z)
    c = (1.0 + nu) * force / (2.0 * np.pi * young)
    return (c * (r * z / rho ** 3 - (1.0 - 2.0 * nu) * r / (rho * (rho + z))),
            c * (z ** 2 / rho ** 3 + 2.0 * (1.0 - nu) / rho))


def cerruti_mode1(r, z, force, young, nu):
    """Mode-1 amplitudes (U_r, U_theta, U_z) of a tangential point force Q along x (Johnson eq. 3.86).

    u_r = U_r cos(theta), u_theta = -U_theta sin(theta), u_z = U_z cos(theta) with
    c = Q/(4 pi G), A = 1/rho + (1-2nu)/(rho+z), B = 1/rho^3 - (1-2nu)/(rho (rho+z)^2):
    U_r = c (A + r^2 B), U_theta = c A, U_z = c [r z/rho^3 + (1-2nu) r/(rho (rho+z))].
    """
    rho = np.hypot(r, z)
    c = force / (4.0 * np.pi * shear_modulus(young, nu))
    a_term = 1.0 / rho + (1.0 - 2.0 * nu) / (rho + z)
    b_term = 1.0 / rho ** 3 - (1.0 - 2.0 * nu) / (rho * (rho + z) ** 2)
    return (c * (a_term + r ** 2 * b_term), c * a_term,
            c * (r * z / rho ** 3 + (1.0 - 2.0 * nu) * r / (rho * (rho + z))))


def mindlin_stiffness_ratio(nu):
    """K_T(0)/K_N = 2(1 - nu)/(2 - nu) (Johnson eq. 7.39 with K_N = 2 E* b)."""
    return 2.0 * (1.0 - nu) / (2.0 - nu)


def stick_radius(ratio):
    """c/b = (1 - F_T/(mu F_N))^(1/3) (Johnson eq. 7.37)."""
    return (1.0 - np.asarray(ratio)) ** (1.0 / 3.0)


def mindlin_displacement(ratio):
    """Loading curve delta K_T0/(mu F_N) = (3/2)[1 - (1 - F_T/(mu F_N))^(2/3)] (Johnson eq. 7.42).

    delta is the tangential displacement of the pair, K_T0 its no-slip stiffness.
    """
    return 1.5 * (1.0 - (1.0 - np.asarray(ratio)) ** (2.0 / 3.0))


def tangent_stiffness_ratio(ratio):
    """dF_T/d delta / K_T0 = (1 - F_T/(mu F_N))^(1/3) on the loading curve."""
    return (1.0 - np.asarray(ratio)) ** (1.0 / 3.0)


def masing_displacement(ratio, amplitude):
    """Mindlin-Deresiewicz unloading from F_T* = amplitude mu F_N (Masing rule; Johnson eq. 7.58).

    delta(F_T) = delta(F_T*) - 2 delta_load((F_T* - F_T)/2), in units of mu F_N / K_T0.
    """
    return mindlin_displacement(amplitude) - 2.0 * mindlin_displacement((amplitude - np.asarray(ratio)) / 2.0)


def mindlin_dissipation(amplitude):
    """Energy dissipated per cycle +-F_T*, in units of (mu F_N)^2 / K_T0 (Johnson eq. 7.60).

    W = (3/2) [(24/5)(1 - (1 - x)^(5/3)) - 4 x (1 + (1 - x)^(2/3))], x = F_T*/(mu F_N),
    the area of the Masing loop; W ~ (2/9) x^3 for small x.
    """
    x = np.asarray(amplitude, dtype=np.float64)
    return 1.5 * (4.8 * (1.0 - (1.0 - x) ** (5.0 / 3.0)) - 4.0 * x * (1.0 + (1.0 - x) ** (2.0 / 3.0)))


def mindlin_traction(r, b, c, p0, mu):
    """Cattaneo-Mindlin tangential traction (Johnson 1985, eq. 7.35).

    q(r) = mu p0 [sqrt(1 - r^2/b^2) - (c/b) sqrt(1 - r^2/c^2)]; the second term is
    present for r < c only, so q = mu p(r) on the slip annulus c < r < b.
    """
    r = np.asarray(r, dtype=np.float64)
    inner = (c / b) * np.sqrt(np.clip(1.0 - (r / c) ** 2, 0.0, None)) if c > 0 else 0.0
    return mu * p0 * (np.sqrt(np.clip(1.0 - (r / b) ** 2, 0.0, None)) - inner)
