"""Cohesive powders (issue 7): aggregate fractal dimension, loose states, consolidation curve.

1. 2D ballistic cluster-cluster aggregation of rigid sticky grains (qsgran.aggregation,
   gas at Phi = 0.1): mass-radius fractal dimension over [2, 8] diameters, mean and spread
   over seeds, beside the seed's d_F ~ 1.55; and 3D from the dilute default gas (Phi = 0.01).
2. 2D DEM with adhesion F0 = 1 and rolling resistance (qsgran.cohesion.cohesive_law):
   direct compression of a motionless gas and aggregation-then-compression, each along the
   consolidation curve P* = 0.01, 0.03, 0.1, 0.3, 1: each step compresses at the strain rate
   1e-3 / T0 up to P*, then the stress servo holds P* to equilibrium (qsgran.cohesion.consolidate),
   each within the step budget; states that missed equilibrium are flagged equilibrium = false.
   Phi, z, loops, the force indeterminacy h beside 3 L - W, the fraction of tensile contacts,
   the mass-radius dimension and blob size of the packing, measured pressure and residuals.
   Then both procedures with mu_r = 0.05 at P* = 0.01, if the budget allows.

Prints one JSON object and writes bench/results/cohesion.json.

Usage: python bench/cohesion.py [--n 200] [--steps 1500000] [--seeds 10] [--budget 660]
"""
import argparse
import os
import time

import numpy as np

from qsgran.aggregation import aggregate_gas, fractal_dimension, unwrap
from qsgran.analysis.loops import force_indeterminacy, loop_count, rigid_joint_indeterminacy
from qsgran.analysis.fractal import loose_structure
from qsgran.cohesion import (aggregated_start, cohesive_law, cohesive_simulation, compress, consolidate,
                             gas_start, pull_off_deflection)
import report  # bench/report.py, beside this script

P_STARS = (0.01, 0.03, 0.1, 0.3, 1.0)


def fractal_dimensions(d, n, seeds, phi=None):
    """Mass-radius d_F over [2, 8] of ballistic aggregates, one per seed."""
    values, start = [], time.perf_counter()
    for seed in range(seeds):
        agg = aggregate_gas(n, d, phi=phi, seed=seed)
        values.append(fractal_dimension(unwrap(agg.packing, agg.contacts), 2.0, 8.0).dimension)
    return {"d": d, "n": n, "phi0": phi, "seeds": seeds, "values": values, "mean": float(np.mean(values)),
            "std": float(np.std(values, ddof=1)), "sem": float(np.std(values, ddof=1) / np.sqrt(seeds)),
            "wall_time": time.perf_counter() - start}


def describe(sim, state):
    """A state's figures, plus the rigid-joint check h = 3 L - W and the loose structure of the packing."""
    contacts, forces = sim.contacts_and_forces()
    packing = sim.packing
    loops = loop_count(packing.n, contacts)
    h = force_indeterminacy(packing, contacts).h
    r_max = min(5.0, 0.45 * packing.cell.widths().min())
    d_f, _, xi = loose_structure(packing, 1.5, r_max)
    return {**state.to_dict(), "indeterminacy": h, "rigid_joint_h": rigid_joint_indeterminacy(loops, packing.d),
            "wrapping": loops.wrapping, "tensile_fraction": float(np.mean(forces.fn < 0)) if len(forces) else 0.0,
            "mass_radius_dimension_1.5_to_5": d_f, "blob_size": xi}


def curve(procedure, n, steps, seed, law, deadline, p_stars=P_STARS, direct_rate=1e-3):
    """Consolidation curve of one procedure; stops (and says so) when the wall-time deadline passes."""
    start = time.perf_counter()
    fractal = None
    if procedure == "aggregation":
        aggregate, packing = aggregated_start(n, 2, law, phi0=0.1, seed=seed)
        fractal = fractal_dimension(unwrap(aggregate.packing, aggregate.contacts), 2.0, 8.0).dimension
    else:
        packing = gas_start(n, 2, phi0=0.3, seed=seed)
    sim = cohesive_simulation(packing, law, p_stars[0])
    if procedure == "direct":
        compress(sim, p_stars[0], direct_rate, steps)
    states = []
    for p_star in p_stars:
        if time.perf_counter() > deadline:
            break
        states += [describe(sim, s) for s in consolidate(sim, [p_star], steps)]
    return {"procedure": procedure, "n": n, "seed": seed, "mu_r": law.rolling.mu_r, "phi_start": packing.solid_fraction,
            "direct_rate": direct_rate if procedure == "direct" else None, "aggregate_fractal_dimension": fractal,
            "states": states, "complete": len(states) == len(p_stars), "wall_time": time.perf_counter() - start,
            "dt": sim.dt}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=200, help="grains of the DEM states")
    parser.add_argument("--steps", type=int, default=1500000,
                        help="step budget of each compression and each equilibration")
    parser.add_argument("--seeds", type=int, default=10, help="aggregates per fractal-dimension estimate")
    parser.add_argument("--budget", type=float, default=660.0, help="wall-time budget of the DEM part (s)")
    args = parser.parse_args()
    start = time.perf_counter()
    law = cohesive_law()
    result = {"law": law.to_dict(), "h0": pull_off_deflection(law), "p_stars": list(P_STARS),
              "seed_values": {"d_F_2d": 1.55, "note": "seed: d_F ~ 1.55 (2D ballistic aggregation, small RR); "
                              "loose states at P* = 0.01 after aggregation"},
              "fractal_2d": fractal_dimensions(2, 1000, args.seeds),
              "fractal_3d": fractal_dimensions(3, 1000, max(3, args.seeds // 2 - 1))}
    deadline = time.perf_counter() + args.budget
    result["direct"] = curve("direct", args.n, args.steps, 0, law, time.perf_counter() + 0.35 * args.budget)
    result["aggregation"] = curve("aggregation", args.n, args.steps, 0, law, time.perf_counter() + 0.5 * args.budget)
    # a larger rolling resistance, at P* = 0.01
    stiff = cohesive_law(mu_r=0.05)
    result["mu_r_0.05"] = {p: curve(p, args.n, args.steps, 0, stiff, deadline, P_STARS[:1])
                           for p in ("aggregation", "direct")}
    result["wall_time"] = time.perf_counter() - start
    result["cpu_count"] = os.cpu_count()
    result["load_average"] = os.getloadavg()
    report.write(result, "cohesion")


if __name__ == "__main__":
    main()
