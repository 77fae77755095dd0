"""Bench of contact_fem: accuracy and cost of the FE Hertz and Cattaneo-Mindlin solutions.

Targets (issue 3): Hertz to 1 % in at most 5 s; a Cattaneo-Mindlin loading curve of
8 levels to 2 % in at most 30 s, each timed from scratch (mesh, assembly,
factorisation, condensation and solves). Prints JSON and writes
bench/results/fem.json. Run: ``python bench/fem.py``.
"""
import time

import numpy as np

from contact_fem import analytic
from contact_fem.hertz import fit_pressure, hertz_contact, pressure_l2_error, solve_normal, surface_pressure
from contact_fem.mindlin import drive_force, no_slip_stiffness, stick_radius_estimate
from contact_fem.model import BodyModel
import report  # bench/report.py, beside this script

E, RADIUS, H, MU = 7e10, 1e-3, 1e-6, 0.5


def bench_hertz(nu, n_b):
    start = time.perf_counter()
    res = hertz_contact(nu, E, RADIUS, H, n_b)
    seconds = time.perf_counter() - start
    b = analytic.hertz_contact_radius(RADIUS, H)
    tau, depth = analytic.hertz_tau_max(nu)
    scale = np.sqrt(RADIUS * H / 2)
    l2 = pressure_l2_error(res.r / scale, res.p * scale / (E * H / 2), 1.0, 2.0 / (np.pi * (1 - nu ** 2)))
    return {"nu": nu, "n_b": n_b, "seconds": seconds,
            "force_error": res.force / analytic.hertz_force(E, nu, RADIUS, H) - 1,
            "contact_radius_error": res.contact_radius / b - 1,
            "p_max_error": res.p_max / analytic.hertz_p0(E, nu, RADIUS, H) - 1,
            "pressure_l2_error": l2,
            "tau_max_error": res.tau_max / res.p_max / tau - 1,
            "tau_depth_error": res.tau_max_depth / b / depth - 1}


def bench_mindlin(nu, n_b, levels=8):
    start = time.perf_counter()
    model = BodyModel(nu, n_b)
    normal = solve_normal(model, 1.0)
    load = normal.nodal_force
    ratios = np.linspace(0.1, 0.8, levels)
    delta, states = drive_force(model, load, MU, ratios * MU * normal.force)
    seconds = time.perf_counter() - start
    r, p = surface_pressure(model.r_nodes, load)
    b, _ = fit_pressure(r, p, 1.0)
    kn = 0.75 * normal.force
    kt0_closed = analytic.mindlin_stiffness_ratio(nu) * kn
    curve = delta * kt0_closed / (MU * normal.force) / analytic.mindlin_displacement(ratios) - 1
    c = np.array([stick_radius_estimate(model, s, load, MU, b)[0] / b for s in states])
    return {"nu": nu, "n_b": n_b, "levels": levels, "seconds": seconds,
            "kt0_over_kn_error": no_slip_stiffness(model, load) / kn / analytic.mindlin_stiffness_ratio(nu) - 1,
            "curve_max_error": float(np.max(np.abs(curve))),
            "stick_radius_max_error": float(np.max(np.abs(c / analytic.stick_radius(ratios) - 1))),
            "max_coulomb_excess": max(s.coulomb_excess for s in states)}


def main():
    results = {"hertz": [bench_hertz(0.3, n_b) for n_b in (5, 10, 20)],
               "mindlin": [bench_mindlin(0.3, 10), bench_mindlin(0.3, 20), bench_mindlin(0.45, 10)],
               "targets": {"hertz": "1 % in <= 5 s", "mindlin": "8 levels to 2 % in <= 30 s"}}
    report.write(results, "fem")


if __name__ == "__main__":
    main()
