"""Elastic moduli of states A, C, D against pressure along one isotropic compression (issue 17).

As Agnolin & Roux did (PRE 76, 061304, 2007, "AR III"), each state is compressed, not re-prepared: the
N = 4000 states of bench/assembling.py (glass, 10 kPa, mu = 0.3) follow the isotropic cycle of
bench/quasistatic.py (IsotropicCycle, levels 10^(k/2) P = 31.6 kPa ... 10 MPa, then back to 10 kPa, each
level to the equilibrium criterion; the same checkpointed files, bench/work/qs_cycle_<state>_n<N>_seed<s>.h5,
so that a run serves both studies). At every stored level (up and down):

- B, G of the network solver (qsgran.moduli.elastic_tensor), with the geometric (prestress) term and
  without it (``geometric=False``);
- the affine (unrelaxed) B, G, and their Voigt estimates from the contact sums (``bulk_voigt``, eq. (5) of shared/methods.md) and the
  closed form in P, z, Phi (``bulk_voigt_hertz``, every contact at the mean force);
- z*, x0, the mean normal stiffness <K_N>, the force indeterminacy h (qsgran.network.count) and h per
  unit volume.

Moduli are in units of the reference pressure P = 10 kPa (the files' reduced units) and in MPa. The figure
(bench/figures/moduli_pressure.png): B and G against P, log-log, with the P^(1/3) slope of a Hertzian
network of fixed geometry; G / G_Voigt against z*.

Usage: python bench/moduli_pressure.py [--states A C D] [--seeds 0 1] [--state-n 4000] [--collect]
"""
import argparse
import copy
import json
import os

import numpy as np

from qsgran import io
from qsgran.analysis import connectivity
from qsgran.dem import Simulation
from qsgran.moduli import elastic_tensor
from qsgran.network import count
from qsgran.network.stiffness import contact_stiffness
from qsgran.procedures.loading import IsotropicCycle
import quasistatic  # bench/quasistatic.py, beside this script: the cycle runs and their files
import report  # bench/report.py

P_REF = 10e3  # Pa, the pressure of the prepared states (reduced unit of stress)


def level(path, k):
    """The moduli and descriptors of record k of a cycle file (module docstring)."""
    sim = Simulation.from_record(io.load(f"{path}:records/{k}"))
    contacts, forces = sim.contacts_and_forces()
    with_geo = elastic_tensor(sim.packing, contacts, sim.law, forces, frictional=True)
    without = elastic_tensor(sim.packing, contacts, sim.law, forces, frictional=True, geometric=False)
    conn = connectivity(sim.packing, contacts, forces, frictional=True)
    h = count(sim.packing, contacts, forces, frictional=True).h
    kn, _ = contact_stiffness(sim.packing, contacts, sim.law)
    return {"record": k, "p": float(np.trace(sim.stress)) / sim.d, "phi": sim.solid_fraction,
            "z_star": float(conn.z_star), "x0": 100 * float(conn.x0), "kn_mean": float(np.mean(kn)),
            "h": int(h), "h_per_volume": h / sim.packing.cell.volume,
            "B": with_geo.bulk, "G": with_geo.shear, "B_no_prestress": without.bulk, "G_no_prestress": without.shear,
            "B_voigt": with_geo.bulk_voigt, "G_voigt": with_geo.shear_voigt,
            "B_voigt_hertz": with_geo.bulk_voigt_hertz, "G_voigt_hertz": with_geo.shear_voigt_hertz,
            "B_affine": with_geo.bulk_affine, "G_affine": with_geo.shear_affine}


def one_run(args, state, seed):
    """The cycle of one state and seed (run or resumed by bench/quasistatic.py), analysed at each stored level."""
    qargs = copy.copy(args)
    qargs.seed = seed
    out, totals = quasistatic.run(IsotropicCycle(levels=quasistatic.HALF_DECADES, inertia=1e-4),
                                  quasistatic.state_file(qargs, state), f"cycle_{state}", qargs)
    path = quasistatic.work_file(f"cycle_{state}", qargs)
    stored = np.flatnonzero(np.asarray(out.curve["stored"]))
    levels = [level(path, int(k)) for k in stored]
    for row in levels:
        print(f"{state} seed {seed} record {row['record']}: p {row['p']:.3g} P, B {row['B']:.4g}, G {row['G']:.4g}, "
              f"z* {row['z_star']:.3f}", flush=True)
    return {"state": state, "seed": seed, "finished": bool(totals["finished"]), "levels": levels}


def figure(runs, name):
    """B, G against P (log-log, the P^(1/3) slope drawn) and G / G_Voigt against z*; bench/figures/<name>.png."""
    import matplotlib.pyplot as plt
    fig, (left, right) = plt.subplots(1, 2, figsize=(9.0, 3.8))
    for run, color in zip(runs, plt.cm.tab10.colors):
        p = np.array([lv["p"] for lv in run["levels"]]) * P_REF / 1e6
        label = f"{run['state']} seed {run['seed']}"
        left.loglog(p, [lv["B"] * P_REF / 1e6 for lv in run["levels"]], "o-", color=color, ms=3, label=f"B {label}")
        left.loglog(p, [lv["G"] * P_REF / 1e6 for lv in run["levels"]], "s--", color=color, ms=3, label=f"G {label}")
        right.plot([lv["z_star"] for lv in run["levels"]], [lv["G"] / lv["G_voigt"] for lv in run["levels"]], "o",
                   color=color, ms=3, label=label)
    if runs:
        p = np.array([1e-2, 10.0])
        left.loglog(p, 300.0 * p ** (1 / 3), "k:", lw=1, label="slope 1/3")
    left.set(xlabel="P (MPa)", ylabel="modulus (MPa)")
    right.set(xlabel="z*", ylabel="G / G_Voigt")
    left.legend(fontsize=6, ncol=2)
    right.legend(fontsize=6)
    report.save_figure(fig, name)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--states", nargs="+", default=["A", "C", "D"])
    parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
    parser.add_argument("--state-n", type=int, default=4000)
    parser.add_argument("--collect", action="store_true", help="only draw the figure of the JSON's runs")
    parser.add_argument("--quiet", action="store_true")
    args = parser.parse_args()
    runs, name = [], "moduli_pressure" if args.state_n == 4000 else f"moduli_pressure_n{args.state_n}"
    if args.collect:                                 # the figure of the runs already in the JSON
        with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), "results", f"{name}.json")) as handle:
            return figure(json.load(handle)["runs"], name)
    for state in args.states:
        for seed in args.seeds:
            runs.append(one_run(args, state, seed))
            report.write({"state_n": args.state_n, "p_ref_pa": P_REF, "runs": runs}, name, echo=False)
    figure(runs, name)


if __name__ == "__main__":
    main()
