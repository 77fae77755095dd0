# ---
# jupyter:
#   jupytext:
#     text_representation:
#       extension: .py
#       format_name: percent
#   kernelspec:
#     display_name: Python 3
#     language: python
#     name: python3
# ---

# %% [markdown]
# # 03 — Elastic moduli against pressure along one isotropic compression
#
# The seed's programme (Agnolin & Roux, PRE 76, 061304, 2007, "AR III"): the bulk modulus B of an
# isotropically compressed packing of Hertz–Mindlin glass beads stays near the Voigt estimate, the
# shear modulus G falls far below it when the coordination number is low, and G correlates with the
# degree of force indeterminacy. As in AR III each state is *compressed*, not re-prepared, along the
# isotropic cycle (`qsgran.procedures.loading.IsotropicCycle`, each level to equilibrium), and at each
# level the network solver gives B and G (`qsgran.moduli.elastic_tensor`: static condensation, the
# geometric prestress term on and off) beside their Voigt estimates (eq. (5) of shared/methods.md,
# contact sums), z*, and the force indeterminacy h (`qsgran.network.count`).
#
# Small mode (`QSGRAN_NOTEBOOK_SMALL=1`, the tests): 64 soft spheres (κ = 1000, I ≤ 1e-3), states A and D,
# two levels (3.2 P and 10 P) and back, computed here — not comparable with the seed's numbers. Full mode:
# the N = 4000 glass states (10 kPa → 10 MPa in half decades, two seeds) of `bench/moduli_pressure.py`,
# read from bench/results/moduli_pressure.json (run the bench first: hours of CPU per state).

# %%
import json
import os
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np

import qsgran

SMALL = os.environ.get("QSGRAN_NOTEBOOK_SMALL") == "1"
ROOT = Path(qsgran.__file__).resolve().parents[1]


def level(record):
    """B, G with and without the prestress term, the Voigt estimates, z*, h of one stored level."""
    from qsgran.analysis import connectivity
    from qsgran.dem import Simulation
    from qsgran.moduli import elastic_tensor
    from qsgran.network import count

    sim = Simulation.from_record(record)
    c, f = sim.contacts_and_forces()
    m = elastic_tensor(sim.packing, c, sim.law, f, frictional=True)
    m0 = elastic_tensor(sim.packing, c, sim.law, f, frictional=True, geometric=False)
    conn = connectivity(sim.packing, c, f, frictional=True)
    return {"p": float(np.trace(sim.stress)) / sim.d, "z_star": float(conn.z_star), "B": m.bulk, "G": m.shear,
            "B_no_prestress": m0.bulk, "G_no_prestress": m0.shear, "B_voigt": m.bulk_voigt,
            "G_voigt": m.shear_voigt, "B_affine": m.bulk_affine, "G_affine": m.shear_affine,
            "h_per_volume": count(sim.packing, c, f, frictional=True).h / sim.packing.cell.volume}


if SMALL:
    from qsgran import io
    from qsgran.params import Params
    from qsgran.procedures.isotropic import Recipe, prepare
    from qsgran.procedures.loading import IsotropicCycle, run_path

    params = Params(kappa=1000.0, mu=0.3, zeta=0.98, inertia=1e-3, d=3)
    runs = []
    for procedure in ("A", "D"):
        prepare(Recipe(procedure, params), 64, seed=0, steps=400_000, output=f"{procedure}.h5")
        cycle, _ = run_path(IsotropicCycle(levels=(10 ** 0.5, 10.0), inertia=1e-3), source=f"{procedure}.h5",
                            output=f"cycle_{procedure}.h5")
        stored = np.flatnonzero(np.asarray(cycle.curve["stored"]))
        runs.append({"state": procedure, "seed": 0,
                     "levels": [level(io.load(f"cycle_{procedure}.h5:records/{k}")) for k in stored]})
    P_REF = 1.0          # reduced units: moduli in units of the preparation pressure
else:
    result = json.loads((ROOT / "bench" / "results" / "moduli_pressure.json").read_text())
    runs, P_REF = result["runs"], result["p_ref_pa"] / 1e6   # MPa
for run in runs:
    for lv in run["levels"]:
        print(f"{run['state']} seed {run['seed']}  p = {lv['p']:7.2f} P  z* = {lv['z_star']:.3f}  "
              f"B = {lv['B']:9.1f} (Voigt {lv['B_voigt']:9.1f})  G = {lv['G']:9.1f} (Voigt {lv['G_voigt']:9.1f})  "
              f"G without prestress {lv['G_no_prestress']:9.1f}")

# %%
fig, ax = plt.subplots(1, 3, figsize=(12, 3.6))
for run, color in zip(runs, plt.cm.tab10.colors):
    p = np.array([lv["p"] for lv in run["levels"]]) * P_REF
    tag = f"{run['state']} {run['seed']}"
    ax[0].loglog(p, [lv["B"] * P_REF for lv in run["levels"]], "o-", color=color, ms=3, label=f"B {tag}")
    ax[0].loglog(p, [lv["G"] * P_REF for lv in run["levels"]], "s--", color=color, ms=3, label=f"G {tag}")
    ax[1].plot([lv["z_star"] for lv in run["levels"]], [lv["G"] / lv["G_voigt"] for lv in run["levels"]], "o",
               color=color, ms=3, label=tag)
    ax[2].plot([lv["h_per_volume"] for lv in run["levels"]], [lv["G"] / lv["G_voigt"] for lv in run["levels"]],
               "o", color=color, ms=3, label=tag)
p = np.array([min(lv["p"] for r in runs for lv in r["levels"]), max(lv["p"] for r in runs for lv in r["levels"])])
b0 = runs[0]["levels"][0]["B"] / runs[0]["levels"][0]["p"] ** (1 / 3)
ax[0].loglog(p * P_REF, b0 * p ** (1 / 3) * P_REF, "k:", label="slope 1/3")
ax[0].set(xlabel="P (MPa)" if not SMALL else "P (units of P0)", ylabel="modulus")
ax[1].set(xlabel="z*", ylabel="G / G_Voigt")
ax[2].set(xlabel="h / V (force indeterminacy per unit volume)", ylabel="G / G_Voigt")
ax[0].legend(fontsize=6, ncol=2)
ax[1].legend(fontsize=7)
fig.tight_layout()
if not SMALL:
    fig.savefig(ROOT / "bench" / "figures" / "moduli_pressure_notebook.png", dpi=120)

# %% [markdown]
# Checks (AR III's trends, at every level): relaxation lowers both moduli below the affine values, G
# much more than B; B within 25 % of its Voigt estimate, G far below it; the poorly coordinated state D
# is softer in shear (lower G/B) than the well coordinated A at the same pressure; B rises with p.

# %%
for run in runs:
    for lv in run["levels"]:
        assert lv["B"] <= lv["B_affine"] and lv["G"] <= lv["G_affine"]
        assert lv["G"] / lv["G_affine"] < lv["B"] / lv["B_affine"]
        assert abs(lv["B"] / lv["B_voigt"] - 1.0) < 0.25 and lv["G"] < 0.9 * lv["G_voigt"]
    up = run["levels"][: 1 + int(np.argmax([lv["p"] for lv in run["levels"]]))]
    assert all(b["B"] > a["B"] for a, b in zip(up, up[1:]))
a = next(r for r in runs if r["state"] == "A")["levels"][0]
d = next(r for r in runs if r["state"] == "D")["levels"][0]
assert d["z_star"] < a["z_star"] and d["G"] / d["B"] < a["G"] / a["B"]
