"""State A' against state A (issue 17, "crystallisation and order"): Phi, z*, and Steinhardt's bond order.

The seed: "A = fast compression, frictionless. A' = longer agitation (Lubachevsky-Stillinger algorithm)
... A' more ordered than A", the agitation at 0.5 <= Phi <= 0.6 giving "partial crystallisation". State A
is bench/assembling.py's file (bench/work/A_n<N>_seed<s>.h5, prepared by it when missing); A' is prepared
here (qsgran.procedures.isotropic.Recipe("A'"), glass at 10 kPa, mu = 0.3, I = 1e-4, for each of
--agitation-times at --phi-agitation), checkpointed in bench/work/Aprime_t<time>_n<N>_seed<s>.h5 (a run stopped inside the agitation
restarts the agitation). For each: Phi, z*, x0, x2, Z(2), M1, M2 and the order keys of ``qsgran analyze``
(qsgran.analysis.order.order_entries: global Q4, Q6, W6 of the force-carrying contacts' bonds, and their
local means). References: random packings Q6 ~ 0 for N -> infinity (a finite sample ~ N_bonds^-1/2), FCC
Q6 = 0.575, HCP 0.485 (Steinhardt, Nelson & Ronchetti, PRB 28, 784, 1983; tests/analysis of this repository).

Writes bench/results/order.json.

Usage: python bench/order.py [--n 4000] [--seeds 0] [--agitation-times 20 100 500] [--phi-agitation 0.58]
"""
import argparse
import os

from qsgran import io
from qsgran.analysis.order import order_entries
from qsgran.dem import Simulation
from qsgran.params import Material, Params
from qsgran.procedures.isotropic import Recipe
import assembling  # bench/assembling.py, beside this script: the descriptors of its table
import report  # bench/report.py
import runs  # bench/runs.py

HERE = os.path.dirname(os.path.abspath(__file__))


def describe(path):
    """bench/assembling.py's descriptors (Phi, z*, x0, x2, Z(2), M1, M2, residuals) and the order keys of
    the equilibrated state in ``path``."""
    sim = Simulation.from_record(io.load(path))
    return {**assembling.describe(sim), **order_entries(sim.packing, sim.contacts_and_forces()[0])}


def prime_state(args, seed, duration):
    """The A' file of a seed and agitation time, prepared (or resumed) with the bench's recipe (bench/runs.py)."""
    path = os.path.join(args.workdir, f"Aprime_t{duration:g}_n{args.n}_seed{seed}.h5")
    params = Params.from_material(Material(), 10e3, mu=0.3, inertia=1e-4, d=3)
    recipe = Recipe("A'", params, agitation_time=duration, phi_agitation=args.phi_agitation)
    if runs.finished(path, recipe) is None and runs.run(path, recipe, seed, args, progress=not args.quiet) is None:
        raise SystemExit(f"order: the A' preparation of seed {seed} did not reach equilibrium; see {path}")
    return path


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=4000)
    parser.add_argument("--seeds", type=int, nargs="+", default=[0])
    parser.add_argument("--agitation-times", type=float, nargs="+", default=[20.0, 100.0, 500.0])
    parser.add_argument("--phi-agitation", type=float, default=0.58)
    parser.add_argument("--steps", type=int, default=5_000_000, help="budget of each compression stage")
    parser.add_argument("--checkpoint-every", type=int, default=100_000)
    parser.add_argument("--workdir", default=os.path.join(HERE, "work"))
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args()
    rows = []
    for seed in args.seeds:
        a = os.path.join(args.workdir, f"A_n{args.n}_seed{seed}.h5")
        if not os.path.exists(a):
            raise SystemExit(f"order: {a} is missing; prepare it with python bench/assembling.py --states A")
        rows.append({"state": "A", "seed": seed, **describe(a)})
        print(rows[-1], flush=True)
        for duration in args.agitation_times:
            rows.append({"state": "A'", "seed": seed, "agitation_time": duration, "phi_agitation": args.phi_agitation,
                         **describe(prime_state(args, seed, duration))})
            print(rows[-1], flush=True)
            report.write({"n": args.n, "rows": rows}, "order" if args.n == 4000 else f"order_n{args.n}", echo=False)


if __name__ == "__main__":
    main()
