"""Cohesive powders (issue 7): aggregate fractal dimension, loose states, consolidation curve.

1. 2D ballistic cluster-cluster aggregation of rigid sticky grains (qsgran.aggregation,
   gas at Phi = 0.1): mass-radius fractal dimension over [2, 8] diameters, mean and spread
   over seeds, beside the seed's d_F ~ 1.55; and 3D from the dilute default gas (Phi = 0.01).
2. 2D DEM with adhesion F0 = 1 and rolling resistance (qsgran.cohesion.cohesive_law):
   direct compression of a gas and aggregation-then-compression, each along the
   consolidation curve P* = 0.01, 0.03, 0.1, 0.3, 1: each step compresses at the strain rate
   1e-3 / T0 up to P*, then the stress servo holds P* to equilibrium (qsgran.cohesion.consolidate),
   each within the step budget; states that missed equilibrium are flagged equilibrium = false.
   Phi, z, loops, measured pressure and residuals.

Prints one JSON object and writes bench/results/cohesion.json.

Usage: python bench/cohesion.py [--n 300] [--steps 200000] [--seeds 10] [--budget 780]
"""
import argparse
import os
import time

import numpy as np

from qsgran.aggregation import aggregate_gas, fractal_dimension, unwrap
from qsgran.cohesion import (cohesive_law, cohesive_simulation, consolidate, aggregated_start, gas_start,
                             pull_off_deflection)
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


def curve(procedure, n, steps, seed, law, deadline):
    """Consolidation curve of one procedure; stops (and says so) when the wall-time deadline passes."""
    start = time.perf_counter()
    fractal = None
    if procedure == "aggregation":
        aggregate, packing = aggregated_start(n, 2, law, phi0=0.1, seed=seed)
        fractal = fractal_dimension(unwrap(aggregate.packing, aggregate.contacts), 2.0, 8.0).dimension
    else:
        packing = gas_start(n, 2, phi0=0.3, seed=seed)
    sim = cohesive_simulation(packing, law, P_STARS[0])
    states = []
    for p_star in P_STARS:
        if time.perf_counter() > deadline:
            break
        states += [s.to_dict() for s in consolidate(sim, [p_star], steps)]
    return {"procedure": procedure, "n": n, "seed": seed, "phi_start": packing.solid_fraction,
            "aggregate_fractal_dimension": fractal, "states": states, "complete": len(states) == len(P_STARS),
            "wall_time": time.perf_counter() - start, "dt": sim.dt}


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=300, help="grains of the DEM states")
    parser.add_argument("--steps", type=int, default=200000, help="step budget per pressure step")
    parser.add_argument("--seeds", type=int, default=10, help="aggregates per fractal-dimension estimate")
    parser.add_argument("--budget", type=float, default=780.0, help="wall-time budget of the DEM part (s)")
    args = parser.parse_args()
    start = time.perf_counter()
    law = cohesive_law()
    result = {"law": law.to_dict(), "h0": pull_off_deflection(law), "p_stars": list(P_STARS),
              "seed_values": {"d_F_2d": 1.55, "note": "seed: d_F ~ 1.55 (2D ballistic aggregation, small RR); "
                              "loose states at P* = 0.01 after aggregation"},
              "fractal_2d": fractal_dimensions(2, 1000, args.seeds),
              "fractal_3d": fractal_dimensions(3, 1000, max(3, args.seeds // 2))}
    deadline = time.perf_counter() + args.budget
    half = time.perf_counter() + args.budget / 2
    result["direct"] = curve("direct", args.n, args.steps, 0, law, half)
    result["aggregation"] = curve("aggregation", args.n, args.steps, 0, law, deadline)
    result["wall_time"] = time.perf_counter() - start
    result["cpu_count"] = os.cpu_count()
    result["load_average"] = os.getloadavg()
    report.write(result, "cohesion")


if __name__ == "__main__":
    main()
