"""Numba kernels of the explicit DEM: contact forces with objective spring history.

Every array is float64 and padded to three components: a 2D packing of disks is
computed as a 3D one with z = 0, the cell matrix padded with H_zz = 1 and spins
along z only, so one kernel serves both dimensions (the z components then stay
exactly zero).

Contact law per listed pair c = (i, j) and step (shared/methods.md section 5.1;
Cundall & Strack, Geotechnique 29, 47, 1979; Agnolin & Roux, PRE 76, 061302,
2007; Luding, Granular Matter 10, 235, 2008):

1. branch r = x_j - x_i + H m, h = R_i + R_j - |r|, n = r/|r|;
2. relative displacement of i with respect to j at the contact during the step,
   du = -(r - r_prev) + (l_i theta_i + l_j theta_j) x n, with theta the rotation
   increments and l = R - h/2 the distance from each centre to the contact point
   in the middle of the overlap, so that a rigid rotation of the pair creates no
   relative displacement (with l = R it would create h Omega x n, and a spurious
   F_T of order F_N times the angle for Hertz contacts); du_N = du.n (approach
   positive), du_T = du - du_N n;
3. F_N = max(0, F_N^e(h) + 2 zeta sqrt(m* K_N) du_N/dt);
4. objective rotation of the stored elastic F_T: projected on the new tangent
   plane (it follows the rolling of n), rotated about n by the mean pivoting
   increment (theta_i + theta_j).n/2, its norm kept;
5. F_T <- (K_T/K_T,old) F_T if K_T decreased (rescale), F_T += K_T du_T, then
   projected on |F_T| <= mu F_N^e (or mu F_N), as :func:`qsgran.laws.update_tangential`;
6. f = F_N n + F_T + 2 zeta_t sqrt(m* K_T) du_T/dt on j, -f on i; torques
   (R_i n) x (-f) on i and (-R_j n) x f on j (methods 5.1 step 7).

The law enters as a float64 vector built by :func:`law_vector`.
"""
import numpy as np
from numba import njit

# Indices in the law vector.
NORMAL_KIND, NORMAL_K, TANGENTIAL_KIND, TANGENTIAL_K, MU, ON_TOTAL, ZETA, ZETA_T, RESCALE = range(9)
LAW_SIZE = 9


def law_vector(law, damping=True):
    """Pack a :class:`qsgran.laws.ContactLaw` into the kernels' float64 vector.

    Parameters
    ----------
    law : ContactLaw
    damping : bool
        False zeroes the viscous parts (static evaluations).
    """
    p = np.zeros(LAW_SIZE)
    if law.normal.name == "hertz":
        p[NORMAL_KIND], p[NORMAL_K] = 1.0, law.normal.e_tilde
    else:
        p[NORMAL_KIND], p[NORMAL_K] = 0.0, law.normal.kn
    if law.tangential.name == "mindlin":
        p[TANGENTIAL_KIND], p[TANGENTIAL_K] = 1.0, law.tangential.ratio
    else:
        p[TANGENTIAL_KIND], p[TANGENTIAL_K] = 0.0, law.tangential.kt
    p[MU] = law.friction.mu
    p[ON_TOTAL] = 1.0 if law.friction.on == "total" else 0.0
    p[ZETA] = law.damping.zeta if damping else 0.0
    p[ZETA_T] = law.damping.zeta_t if damping else 0.0
    p[RESCALE] = 1.0 if law.rescale else 0.0
    return p


@njit(cache=True)
def normal_law(h, a_star, p):
    """Elastic normal force and stiffness (F_N^e, K_N) at deflection h > 0."""
    if p[NORMAL_KIND] == 1.0:
        root = np.sqrt(a_star * h)
        return p[NORMAL_K] / 3.0 * root * h, 0.5 * p[NORMAL_K] * root
    return p[NORMAL_K] * h, p[NORMAL_K]


@njit(cache=True)
def _objective(ft, c, n0, n1, n2, pivot):
    """Rotate the stored F_T of pair c into the new tangent plane, then about n."""
    f0, f1, f2 = ft[c, 0], ft[c, 1], ft[c, 2]
    norm2 = f0 * f0 + f1 * f1 + f2 * f2
    if norm2 == 0.0:
        return 0.0, 0.0, 0.0
    dot = f0 * n0 + f1 * n1 + f2 * n2
    t0, t1, t2 = f0 - dot * n0, f1 - dot * n1, f2 - dot * n2
    t0, t1, t2 = t0 + pivot * (n1 * t2 - n2 * t1), t1 + pivot * (n2 * t0 - n0 * t2), t2 + pivot * (n0 * t1 - n1 * t0)
    tn2 = t0 * t0 + t1 * t1 + t2 * t2
    if tn2 == 0.0:
        return 0.0, 0.0, 0.0
    scale = np.sqrt(norm2 / tn2)
    return t0 * scale, t1 * scale, t2 * scale


@njit(cache=True)
def pair_forces(x, H, radii, mass, pi, pj, image, rprev, ft, ktp, rot, dt, p,
                force, torque, fn_out, ft_out, stress):
    """Contact forces of all listed pairs, accumulated on the grains (steps 1-6).

    Parameters
    ----------
    x : (N, 3) Cartesian positions; H : (3, 3) cell; radii, mass : (N,)
    pi, pj : (M,) int64 pair indices; image : (M, 3) float64 image shifts
    rprev : (M, 3) branch vectors at the previous evaluation (updated in place)
    ft : (M, 3) elastic tangential forces, ktp : (M,) K_T of the previous
        evaluation (the spring history, updated in place)
    rot : (N, 3) rotation increments theta since the previous evaluation
    dt : float, duration of the increment (for the viscous forces)
    p : law vector (:func:`law_vector`)
    force, torque : (N, 3) outputs (zeroed here); fn_out (M,), ft_out (M, 3):
        F_N and the total F_T; stress : (3, 3) output, sum of f (x) r

    Returns
    -------
    n_contacts : int
    kn_max : float
        Stiffest K_N (for the time step).
    bulk_sum : float
        sum K_N |r|^2 (Voigt bulk modulus times d^2 V).
    """
    force[:] = 0.0
    torque[:] = 0.0
    stress[:] = 0.0
    n_contacts, kn_max, bulk_sum = 0, 0.0, 0.0
    s00, s01, s02, s10, s11, s12, s20, s21, s22 = 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0
    for c in range(pi.shape[0]):
        i, j = pi[c], pj[c]
        r0 = x[j, 0] - x[i, 0] + H[0, 0] * image[c, 0] + H[0, 1] * image[c, 1] + H[0, 2] * image[c, 2]
        r1 = x[j, 1] - x[i, 1] + H[1, 0] * image[c, 0] + H[1, 1] * image[c, 1] + H[1, 2] * image[c, 2]
        r2 = x[j, 2] - x[i, 2] + H[2, 0] * image[c, 0] + H[2, 1] * image[c, 1] + H[2, 2] * image[c, 2]
        d0, d1, d2 = r0 - rprev[c, 0], r1 - rprev[c, 1], r2 - rprev[c, 2]
        rprev[c, 0], rprev[c, 1], rprev[c, 2] = r0, r1, r2
        dist2 = r0 * r0 + r1 * r1 + r2 * r2
        ri, rj = radii[i], radii[j]
        fn_out[c] = 0.0
        ft_out[c, 0], ft_out[c, 1], ft_out[c, 2] = 0.0, 0.0, 0.0
        if dist2 >= (ri + rj) * (ri + rj):
            ft[c, 0], ft[c, 1], ft[c, 2] = 0.0, 0.0, 0.0
            ktp[c] = 0.0
            continue
        dist = np.sqrt(dist2)
        h = ri + rj - dist
        inv = 1.0 / dist
        n0, n1, n2 = r0 * inv, r1 * inv, r2 * inv
        fne, kn = normal_law(h, 4.0 * ri * rj / (ri + rj), p)
        kt = p[TANGENTIAL_K] * kn if p[TANGENTIAL_KIND] == 1.0 else p[TANGENTIAL_K]
        mstar = mass[i] * mass[j] / (mass[i] + mass[j])
        li, lj = ri - 0.5 * h, rj - 0.5 * h
        w0 = li * rot[i, 0] + lj * rot[j, 0]
        w1 = li * rot[i, 1] + lj * rot[j, 1]
        w2 = li * rot[i, 2] + lj * rot[j, 2]
        u0, u1, u2 = -d0 + w1 * n2 - w2 * n1, -d1 + w2 * n0 - w0 * n2, -d2 + w0 * n1 - w1 * n0
        un = u0 * n0 + u1 * n1 + u2 * n2
        u0, u1, u2 = u0 - un * n0, u1 - un * n1, u2 - un * n2
        fn = fne
        if p[ZETA] > 0.0:
            fn += 2.0 * p[ZETA] * np.sqrt(mstar * kn) * un / dt
        if fn < 0.0:
            fn = 0.0
        pivot = 0.5 * ((rot[i, 0] + rot[j, 0]) * n0 + (rot[i, 1] + rot[j, 1]) * n1 + (rot[i, 2] + rot[j, 2]) * n2)
        t0, t1, t2 = _objective(ft, c, n0, n1, n2, pivot)
        if p[RESCALE] == 1.0 and kt < ktp[c]:
            shrink = kt / ktp[c]
            t0, t1, t2 = t0 * shrink, t1 * shrink, t2 * shrink
        t0, t1, t2 = t0 + kt * u0, t1 + kt * u1, t2 + kt * u2
        limit = p[MU] * (fn if p[ON_TOTAL] == 1.0 else fne)
        tn2 = t0 * t0 + t1 * t1 + t2 * t2
        if tn2 > limit * limit:
            scale = limit / np.sqrt(tn2)
            t0, t1, t2 = t0 * scale, t1 * scale, t2 * scale
        ft[c, 0], ft[c, 1], ft[c, 2] = t0, t1, t2
        ktp[c] = kt
        if p[ZETA_T] > 0.0:
            alpha_t = 2.0 * p[ZETA_T] * np.sqrt(mstar * kt) / dt
            t0, t1, t2 = t0 + alpha_t * u0, t1 + alpha_t * u1, t2 + alpha_t * u2
        f0, f1, f2 = fn * n0 + t0, fn * n1 + t1, fn * n2 + t2
        fn_out[c] = fn
        ft_out[c, 0], ft_out[c, 1], ft_out[c, 2] = t0, t1, t2
        force[j, 0] += f0
        force[j, 1] += f1
        force[j, 2] += f2
        force[i, 0] -= f0
        force[i, 1] -= f1
        force[i, 2] -= f2
        q0, q1, q2 = n1 * f2 - n2 * f1, n2 * f0 - n0 * f2, n0 * f1 - n1 * f0
        torque[i, 0] -= ri * q0
        torque[i, 1] -= ri * q1
        torque[i, 2] -= ri * q2
        torque[j, 0] -= rj * q0
        torque[j, 1] -= rj * q1
        torque[j, 2] -= rj * q2
        s00 += f0 * r0
        s01 += f0 * r1
        s02 += f0 * r2
        s10 += f1 * r0
        s11 += f1 * r1
        s12 += f1 * r2
        s20 += f2 * r0
        s21 += f2 * r1
        s22 += f2 * r2
        n_contacts += 1
        if kn > kn_max:
            kn_max = kn
        bulk_sum += kn * dist2
    stress[0, 0], stress[0, 1], stress[0, 2] = s00, s01, s02
    stress[1, 0], stress[1, 1], stress[1, 2] = s10, s11, s12
    stress[2, 0], stress[2, 1], stress[2, 2] = s20, s21, s22
    return n_contacts, kn_max, bulk_sum
