"""Velocity Verlet integration in a deforming periodic cell (numba).

Grains are stored by fractional coordinates s (x = H s) and fluctuating
velocities v about the affine field, x_dot = v + L x with L = -e_dot
(shared/methods.md sections 5.2-5.3). One step:

1. half kick v += dt F / (2m), omega += dt T / (2 I_g);
2. cell H <- (1 - dt e_dot) H, drift s += dt H^-1 v, rotation increments
   theta = omega dt;
3. contact forces at the new positions (:func:`qsgran.dem.kernels.pair_forces`)
   plus a body force (the hook for gravity);
4. half kick, then the servo sets e_dot for the next step.

The SLLOD term -L v of the fluctuating velocity is dropped: it is O(I) relative
to the accelerations at the strain rates the cap allows.
"""
import numpy as np
from numba import njit

from .control import servo_rate
from .kernels import pair_forces


@njit(cache=True)
def _positions(s, H, s_ref, x):
    """x = H s, and the largest displacement |H (s - s_ref)| since the last list build."""
    worst = 0.0
    for i in range(s.shape[0]):
        disp2 = 0.0
        for a in range(3):
            x[i, a] = H[a, 0] * s[i, 0] + H[a, 1] * s[i, 1] + H[a, 2] * s[i, 2]
            da = H[a, 0] * (s[i, 0] - s_ref[i, 0]) + H[a, 1] * (s[i, 1] - s_ref[i, 1]) \
                + H[a, 2] * (s[i, 2] - s_ref[i, 2])
            disp2 += da * da
        worst = max(worst, disp2)
    return np.sqrt(worst)


@njit(cache=True)
def _kick(v, w, force, torque, body, inv_mass, inv_moment, half_dt):
    for i in range(v.shape[0]):
        km, ki = half_dt * inv_mass[i], half_dt * inv_moment[i]
        for a in range(3):
            v[i, a] += km * (force[i, a] + body[i, a])
            w[i, a] += ki * torque[i, a]


@njit(cache=True)
def _drift(s, v, w, H, edot, dt, rot):
    """Deform the cell, move the grains; returns the new H."""
    H_new = (np.eye(3) - dt * edot) @ H
    Hinv = np.linalg.inv(H_new)
    for i in range(s.shape[0]):
        for a in range(3):
            s[i, a] += dt * (Hinv[a, 0] * v[i, 0] + Hinv[a, 1] * v[i, 1] + Hinv[a, 2] * v[i, 2])
            rot[i, a] = dt * w[i, a]
    return H_new


@njit(cache=True)
def advance(grains, pairs, cell, control, p, body, dt, nsteps, skin, rmax, d, out):
    """Run up to ``nsteps`` steps; stop early when the neighbour list must be rebuilt.

    Parameters
    ----------
    grains : tuple (s, v, w, force, torque, radii, mass, moment, s_ref, x, rot)
    pairs : tuple (pi, pj, image, rprev, ft, ktp, fn, ft_total)
    cell : tuple (H, H_ref, edot, stress_sum); H and edot updated in place
    control : tuple (stressed, target, rate, scalars) with scalars =
        (pressure, cap, cap_gas, pressure_gas, servo_periods, gas_time, coupled)
    p : law vector; body : (N, 3) body force; dt : time step
    skin, rmax : list skin and largest radius (rebuild criterion)
    out : (5,) float array: n_contacts, kn_max, bulk_sum, then (in and out) the
        dense flag and the pressure averaged over ``gas_time`` (exponential
        moving average), which sets the dense flag once >= pressure_gas P

    Returns
    -------
    steps : int
        Steps done.
    rebuild : bool
        True if the grains moved enough that pairs may be missing from the list:
        2 max|u| + |H H_ref^-1 - 1|_F (2 R_max + skin) > skin.
    """
    s, v, w, force, torque, radii, mass, moment, s_ref, x, rot = grains
    pi, pj, image, rprev, ft, ktp, fn, ft_total = pairs
    H, H_ref, edot, stress_sum = cell
    stressed, target, rate, scalars = control
    pressure, cap, cap_gas, pressure_gas, servo_periods, gas_time, coupled = scalars
    dense, p_avg = out[3], out[4]
    total_mass = mass.sum()
    inv_mass, inv_moment = 1.0 / mass, 1.0 / moment
    H_ref_inv = np.linalg.inv(H_ref)
    for step in range(nsteps):
        _kick(v, w, force, torque, body, inv_mass, inv_moment, 0.5 * dt)
        H[:, :] = _drift(s, v, w, H, edot, dt, rot)
        worst = _positions(s, H, s_ref, x)
        nc, kn_max, bulk_sum = pair_forces(x, H, radii, mass, pi, pj, image, rprev, ft, ktp, rot, dt, p,
                                           force, torque, fn, ft_total, stress_sum)
        _kick(v, w, force, torque, body, inv_mass, inv_moment, 0.5 * dt)
        volume = np.linalg.det(H)
        p_avg += (np.trace(stress_sum) / (d * volume) - p_avg) * min(1.0, dt / gas_time)
        if dense == 0.0 and p_avg >= pressure_gas * pressure:
            dense = 1.0
        servo_rate(stress_sum, volume, bulk_sum, total_mass, d, stressed, target, rate, pressure,
                   cap if dense == 1.0 else cap_gas, dense == 0.0, servo_periods, coupled == 1.0, edot)
        out[0], out[1], out[2], out[3], out[4] = nc, kn_max, bulk_sum, dense, p_avg
        strain = np.sqrt(np.sum((H @ H_ref_inv - np.eye(3)) ** 2))
        if 2.0 * worst + strain * (2.0 * rmax + skin) > skin:
            return step + 1, True
    return nsteps, False
