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
# # 04 — Isostaticity: z*, h and k of frictionless packings as κ grows, and with friction
#
# Roux (PRE 61, 6802, 2000): in the rigid limit κ → ∞ a frictionless packing is isostatic — its
# force-carrying network has no self-stress (h = 0) and no mechanism (k = 0), so z* → 2d = 6 —
# while with friction rigidity only requires z* ≥ d + 1 = 4 (seed, "bounds on coordination
# numbers"). Here the DEM (`qsgran.dem`) compresses a granular gas of spheres isotropically under
# P = 1 in a **fully stress-controlled cell** (shear stresses held at 0, so the cell shape relaxes
# and the counts with the cell degrees of freedom apply), Hertz contacts with stiffness number κ;
# `qsgran.network.count` gives the rank of the rigidity matrix, h and k after rattler removal.
#
# Counting (shared/methods.md §1.2): h = c N_c − rank G, k = N_f − rank G − (trivial modes), with
# N_f = 3N* + 6 (frictionless: translations and cell strain) or 6N* + 6 (frictional).
#
# Speed: the inertia number is capped at I ≤ 1e-3 (the seed's quasistatic bound is 1e-4), and the
# small mode (`QSGRAN_NOTEBOOK_SMALL=1`, used by the test suite) stops at κ = 1e3 with N = 40; the
# full mode runs κ = 1e2 … 1e6 with N = 200 and takes hours on two cores.

# %%
import os
import time

import matplotlib.pyplot as plt
import numpy as np

from qsgran import Params, granular_gas
from qsgran.analysis import connectivity, coordination_bounds
from qsgran.dem import CellControl, Criterion, Simulation
from qsgran.network import count

SMALL = os.environ.get("QSGRAN_NOTEBOOK_SMALL") == "1"
N = 40 if SMALL else 200
KAPPAS = [1e2, 3e2, 1e3] if SMALL else [1e2, 1e3, 1e4, 1e5, 1e6]
KAPPA_FRICTION = 1e3 if SMALL else 1e4
SEED = 2


def compressed(kappa, mu, n=N, seed=SEED):
    """Gas at Phi = 0.45 compressed by the DEM at P = 1 (all stress components controlled)."""
    gas = granular_gas(n, 3, phi=0.45, seed=seed)
    law = Params(kappa=kappa, mu=mu, law="hertz", d=3, zeta=0.9).contact_law()
    control = CellControl(np.ones((3, 3), bool), np.eye(3), np.zeros((3, 3)), pressure=1.0, inertia=1e-3,
                          inertia_gas=1e-2)
    sim = Simulation(gas, law, control=control,
                     criterion=Criterion(force=1e-5, torque=1e-5, stress=1e-4, kinetic=1e-10))
    sim.run(20_000_000, until_equilibrium=True, check_every=1000)
    contacts, forces = sim.contacts_and_forces()
    return sim.packing, contacts, forces


def describe(kappa, mu):
    start = time.perf_counter()
    p, c, f = compressed(kappa, mu)
    frictional = mu > 0
    r = count(p, c, f, frictional=frictional)
    conn = connectivity(p, c, f, frictional=frictional)
    return {"kappa": kappa, "mu": mu, "phi": p.solid_fraction, "z_star": conn.z_star, "x0": conn.x0,
            "h": r.h, "k": r.k, "h_per_grain": r.h / (r.n_grains - r.n_rattlers), "rank": r.rank,
            "n_rows": r.n_rows, "n_dof": r.n_dof, "k_total": r.k_total, "trivial": r.trivial,
            "conn": conn, "seconds": time.perf_counter() - start}


# %% [markdown]
# ## 1. Frictionless packings, κ from soft to stiff

# %%
rows = [describe(kappa, 0.0) for kappa in KAPPAS]
for r in rows:
    print(f"kappa = {r['kappa']:8.0e}  Phi = {r['phi']:.4f}  z* = {r['z_star']:.3f}  x0 = {r['x0']:.3f}  "
          f"h = {r['h']:4d} (h/N* = {r['h_per_grain']:.3f})  k = {r['k']}  ({r['seconds']:.1f} s)")

# %%
kappa = np.array([r["kappa"] for r in rows])
fig, ax = plt.subplots(1, 2, figsize=(9, 3.5))
ax[0].semilogx(kappa, [r["z_star"] for r in rows], "o-")
ax[0].axhline(6.0, color="k", ls="--", label="isostatic 2d = 6")
ax[0].set(xlabel="kappa", ylabel="z*", title="frictionless")
ax[0].legend()
ax[1].loglog(kappa, [max(r["h_per_grain"], 1e-4) for r in rows], "o-")
ax[1].set(xlabel="kappa", ylabel="h / N*", title="force indeterminacy per grain")
fig.tight_layout()

# %% [markdown]
# Checks: every state is rigid (k = 0, no mechanism beyond the global translations), the
# Maxwell–Calladine identity h − k_total = c N_c − N_f holds, z* and h/N* fall as κ grows, and z*
# approaches 6 from above (each contact of a stiffer packing closes a smaller overlap, so fewer
# redundant contacts carry force).

# %%
for r in rows:
    assert r["k"] == 0, r
    assert r["h"] - r["k_total"] == r["n_rows"] - r["n_dof"]
assert rows[-1]["z_star"] < rows[0]["z_star"] and rows[-1]["h_per_grain"] < rows[0]["h_per_grain"]
assert rows[-1]["z_star"] > 6.0 - 0.1                 # never below the rigid frictionless value (finite N)
print("z* - 6 at the stiffest kappa:", rows[-1]["z_star"] - 6.0)

# %% [markdown]
# ## 2. With friction (μ = 0.3, compressed with friction: the seed's procedure D)
# Frictional rigidity needs z* ≥ d + 1 = 4 (the sphere bound 4 − 2x₂/(3(1 − x₀)) accounts for the free
# spins of two-contact grains, counted here as trivial modes); the network is hyperstatic (h > 0).

# %%
fr = describe(KAPPA_FRICTION, 0.3)
bounds = coordination_bounds(fr["conn"], 3)
print(f"mu = 0.3, kappa = {KAPPA_FRICTION:.0e}: Phi = {fr['phi']:.4f}, z* = {fr['z_star']:.3f}, h = {fr['h']}, "
      f"k = {fr['k']}, trivial = {fr['trivial']}, bounds = {bounds}")
assert fr["k"] == 0 and fr["h"] > 0
assert bounds["sphere_lower"]["holds"] and fr["z_star"] < 6.0
