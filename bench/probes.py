"""The network solver's Cauchy tangent against the DEM's strain probes at full size (issue 17).

On states A and D (N = 4000, seed 0, glass at 10 kPa, made by bench/assembling.py) with friction raised to
1e9 so that nothing slides, re-equilibrated at sigma = P I to the tight criterion of bench/quasistatic.py
(its ``tight_base`` files, shared): for each of the six Voigt strain directions e_k (engineering shears,
compression positive) the cell and the grains are deformed affinely by +-``--step`` e_k (default 1e-6),
the cell then held fixed while the DEM relaxes to the tight criterion, the rattlers and pivoting
2-contact spheres stopped at each failed test (``Simulation.quench_stalled``, the rule of
``Stepwise(quench=True)``). Column k of the DEM's tangent is (sigma(+) - sigma(-)) / (2 step) (central:
the second order cancels). The network's is :func:`qsgran.moduli.cauchy_tangent` (the energy Hessian's
response plus the prestress terms; tests/moduli/test_moduli_dem.py at N = 500).

Reported: both tangents, the relative difference of each diagonal term, of the matrix (Frobenius), of
the isotropic B and G (:func:`qsgran.moduli.isotropic`), and the wall time of each route. States in
--no-rescale-states (default D) are probed again with the rescale of F_T on decreasing K_T switched off
(bench/quasistatic.py's elastic study found it behind D's difference under stress steps).

Writes bench/results/probes.json (probes_n<N>.json for another --state-n, _step<step> for another --step).

Usage: python bench/probes.py [--states A D] [--state-n 4000] [--seed 0] [--step 1e-6]
"""
import argparse
import json
import os
import time

import numpy as np

from qsgran import io
from qsgran.dem import CellControl
from qsgran.errors import ConvergenceError
from qsgran.moduli import cauchy_tangent, isotropic
from qsgran.procedures.loading.driver import start_simulation
from qsgran.voigt import VOIGT, from_voigt
import quasistatic  # bench/quasistatic.py, beside this script: the tight criterion and the bases
import report  # bench/report.py

CHUNK = 2000  # steps between tests of the criterion (and quenches)


def relax(sim, budget):
    """Run to the tight criterion, quenching the zero modes at each failed test; returns the steps."""
    start = sim.step
    while sim.step - start < budget:
        try:
            sim.run(CHUNK, until_equilibrium=True)
            return sim.step - start
        except ConvergenceError:
            sim.quench_stalled()
    raise SystemExit(f"probes: no tight equilibrium after {budget} steps (residual force "
                     f"{sim.residuals().force:.1e}); raise --budget")


def probe(base, strain, budget):
    """Love-Weber stress of the base state after the affine step ``strain`` (d x d, compression positive)
    and relaxation in the fixed cell; (stress, steps)."""
    sim = start_simulation(io.load(base), base)
    d = sim.d
    sim.control = CellControl(np.zeros((d, d), bool), np.zeros((d, d)), np.zeros((d, d)), pressure=1.0)
    sim.criterion = quasistatic.TIGHT
    sim.deform(np.eye(d) - strain)
    steps = relax(sim, budget)
    return np.asarray(sim.stress), steps


def dem_tangent(base, step, budget):
    """The DEM's tangent from central strain probes, with the steps and wall time."""
    sim = start_simulation(io.load(base), base)
    d, nv = sim.d, len(VOIGT[sim.d])
    shears = np.array([1.0 if a == b else 0.5 for a, b in VOIGT[d]])
    T, steps, wall = np.zeros((nv, nv)), [], time.perf_counter()
    for k in range(nv):
        e = from_voigt(step * np.eye(nv)[k] * shears, d)
        (plus, n_plus), (minus, n_minus) = probe(base, e, budget), probe(base, -e, budget)
        T[:, k] = quasistatic.voigt(0.5 * (plus - minus)) / step
        steps += [n_plus, n_minus]
        print(f"probes: column {k + 1}/{nv}, {n_plus} + {n_minus} steps", flush=True)
    return T, steps, time.perf_counter() - wall


def compare(T_dem, T_net):
    """Relative differences: diagonal terms, the matrix, B and G."""
    b_dem, g_dem = isotropic(T_dem)
    b_net, g_net = isotropic(T_net)
    return {"diagonal": (np.abs(np.diag(T_dem) - np.diag(T_net)) / np.abs(np.diag(T_net))).tolist(),
            "matrix": float(np.linalg.norm(T_dem - T_net) / np.linalg.norm(T_net)),
            "bulk": [b_dem, b_net, abs(b_dem - b_net) / b_net], "shear": [g_dem, g_net, abs(g_dem - g_net) / g_net]}


def one_state(args, state, rescale):
    """Both routes on one state (and law variant)."""
    tag = f"{state}_mu1e+09" + ("" if rescale else "_norescale")
    base = quasistatic.tight_base(quasistatic.state_file(args, state), 1e9, tag, args, rescale=rescale)
    sim = start_simulation(io.load(base), base)
    contacts, forces = sim.contacts_and_forces()
    wall = time.perf_counter()
    T_net = cauchy_tangent(sim.packing, contacts, sim.law, forces)
    net_wall = time.perf_counter() - wall
    T_dem, steps, dem_wall = dem_tangent(base, args.step, args.budget)
    row = {"state": state, "rescale": rescale, "step": args.step, "T_dem": T_dem.tolist(), "T_net": T_net.tolist(),
           "network_wall_s": net_wall, "dem_wall_s": dem_wall, "dem_steps": steps, **compare(T_dem, T_net)}
    print({k: row[k] for k in ("state", "rescale", "diagonal", "matrix", "bulk", "shear")}, flush=True)
    return row


def earlier_rows(name, seed):
    """The rows of bench/results/<name>.json for this seed (other states are kept; a state run again is
    replaced)."""
    path = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", f"{name}.json")
    if not os.path.exists(path):
        return []
    with open(path) as handle:
        earlier = json.load(handle)
    return earlier["rows"] if earlier.get("seed") == seed else []


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--states", nargs="+", default=["A", "D"])
    parser.add_argument("--state-n", type=int, default=4000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--step", type=float, default=1e-6)
    parser.add_argument("--budget", type=int, default=2_000_000, help="steps of each probe's relaxation")
    parser.add_argument("--no-rescale-states", nargs="*", default=["D"])
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args()
    name = ("probes" + ("" if args.state_n == 4000 else f"_n{args.state_n}")
            + ("" if args.step == 1e-6 else f"_step{args.step:g}"))
    rows = earlier_rows(name, args.seed)
    for state in args.states:
        for rescale in [True] + ([False] if state in args.no_rescale_states else []):
            rows = [r for r in rows if (r["state"], r["rescale"]) != (state, rescale)] + [one_state(args, state, rescale)]
            report.write({"state_n": args.state_n, "seed": args.seed, "rows": rows}, name, echo=False)


if __name__ == "__main__":
    main()
