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
# # 02 — Structure of the four isotropic states A, B, C, D
#
# The seed characterises a packing by much more than its density: coordination number and
# rattlers (z*, x0, x2), the distribution of normal forces (reduced moment Z(2)), friction
# mobilisation (M1 over the forces above the mean, M2 below), the fabric (Legendre coefficients
# b2, b4 of the contact orientations), and the gap-dependent coordination z(h) with the rattlers
# stuck to the backbone. This notebook computes them with `qsgran.analysis` on the states of
# `qsgran.procedures.isotropic` (A: frictionless compression then mu = 0.3; B: mu0 = 0.02; C: A dilated,
# agitated, recompressed with friction; D: compressed with mu = 0.3) and sets them beside the
# seed's table (Agnolin & Roux, PRE 76, 061302, 2007).
#
# The small mode (`QSGRAN_NOTEBOOK_SMALL=1`, used by the tests) prepares 100 soft grains
# (kappa = 2000) with I <= 1e-3 in under a minute: its numbers are not comparable with the seed's
# (N = 4000, kappa = 39000, I <= 1e-4), but the checks below hold in both modes. The full mode
# (N = 1000, glass beads at 10 kPa, I <= 1e-4) takes hours.

# %%
import os

import matplotlib.pyplot as plt
import numpy as np

from qsgran import Material, Params
from qsgran.analysis import (connectivity, fabric, force_distribution, gap_coordination, orientation_histogram,
                             summarize)
from qsgran.procedures.isotropic import Recipe, prepare

SMALL = os.environ.get("QSGRAN_NOTEBOOK_SMALL") == "1"
N = 100 if SMALL else 1000
BUDGET = 400_000 if SMALL else 20_000_000
MU = 0.3


def params():
    if SMALL:
        return Params(kappa=2000.0, mu=MU, inertia=1e-3, d=3)
    return Params.from_material(Material(), 10e3, mu=MU, inertia=1e-4, d=3)


states = {}
for procedure in "ABCD":
    sim, _ = prepare(Recipe(procedure, params()), N, seed=0, steps=BUDGET)
    contacts, forces = sim.contacts_and_forces()
    states[procedure] = (sim, contacts, forces)
print(f"N = {N}, kappa = {params().kappa:.0f}" + ("  (small test run: not comparable with the seed)" if SMALL else ""))

# %% [markdown]
# ## The seed's table, with fabric and stress

# %%
SEED = {"A": (0.637, 6.074, 1.3, 0.0, 1.53, 0.0, 0.0), "B": (0.6271, 5.80, 1.65, 1e-4, 1.52, 0.016, 0.018),
        "C": (0.635, 4.56, 13.3, 2.64, 1.65, 0.135, 0.181), "D": (0.593, 4.546, 11.1, 2.39, 1.58, 0.160, 0.217)}
rows = {}
for procedure, (sim, contacts, forces) in states.items():
    e_tilde = sim.law.normal.e_tilde
    rows[procedure] = summarize(sim.packing, contacts, forces, axis="z", mu=MU, frictional=True, e_tilde=e_tilde)

print("state   Phi     z*   x0(%)  x2(%)  Z(2)    M1     M2  |   b2     b4  |    P     q/P  | seed: Phi z* x0 x2 Z(2) M1 M2")
for procedure, r in rows.items():
    fab = r["fabric"]
    print(f"  {procedure}   {r['phi']:.4f} {r['z_star']:6.3f} {100 * r['x0']:5.1f} {100 * r['x2']:6.2f} "
          f"{r['Z']['2']:5.2f} {r['M1']:6.3f} {r['M2']:6.3f} | {fab['b2']:+.3f} {fab['b4']:+.3f} | "
          f"{r['pressure']:.4f} {r['deviator'] / r['pressure']:.1e} | {SEED[procedure]}")

# %% [markdown]
# q is the difference of the extreme principal stresses. The cell controls the diagonal
# components only, so q here measures the off-diagonal (shear) stresses that a small
# orthorhombic packing can hold in equilibrium: large at N = 100, expected to fall as 1/sqrt(N).
#
# Checks (both modes): the contact stress equals the controlled pressure P = 1 within the DEM's
# equilibrium tolerance (1e-4 P on each diagonal component); the seed's relations between
# <F_N>, z, Phi and P hold within 2 %; the fabric of these isotropic procedures is isotropic
# within 4 standard deviations of the finite-N noise (sigma(b2) = sqrt(5/Nc), sigma(b4) = 3/sqrt(Nc)
# for independent isotropic normals); and the seed's orderings: D is the loosest state, A is better
# coordinated than C and D, and friction is more mobilised at small forces (M2 > M1) in the
# frictional compressions C and D.

# %%
for procedure, r in rows.items():
    sim = states[procedure][0]
    assert np.all(np.abs(np.diag(r["stress"]) - 1.0) < sim.criterion.stress), procedure
    assert all(abs(rel["relative_error"]) < 0.02 for rel in r["relations"].values()), procedure
    nc = r["n_carrying"]
    assert abs(r["fabric"]["b2"]) < 4 * np.sqrt(5.0 / nc) and abs(r["fabric"]["b4"]) < 4 * 3.0 / np.sqrt(nc)
assert rows["D"]["phi"] < min(rows[s]["phi"] for s in "ABC")
assert rows["A"]["z_star"] > rows["C"]["z_star"] and rows["A"]["z_star"] > rows["D"]["z_star"]
assert rows["C"]["M2"] > rows["C"]["M1"] and rows["D"]["M2"] > rows["D"]["M1"]

# %% [markdown]
# ## Force distributions, fabric and z(h) side by side
#
# P(F_N/<F_N>) on log-linear axes (the seed: flat or slightly increasing below the mean, roughly
# exponential above); P(cos theta) of the contact normals about z (1 for an isotropic fabric);
# z(h) for gaps up to 0.1 diameter, rattlers first stuck to the backbone as in the seed.

# %%
fig, ax = plt.subplots(1, 3, figsize=(13, 3.8))
bins = 12 if SMALL else 40
for procedure, (sim, contacts, forces) in states.items():
    conn = connectivity(sim.packing, contacts, forces, frictional=True)
    f, density = force_distribution(forces, conn.carrying, bins=bins)
    shown = density > 0
    ax[0].semilogy(f[shown], density[shown], "o-", ms=3, label=procedure)
    cos, p_cos = orientation_histogram(contacts, conn.carrying, axis="z", bins=6 if SMALL else 18)
    ax[1].plot(cos, p_cos, "o-", ms=3, label=procedure)
    zh = gap_coordination(sim.packing, h_max=0.1, rattlers=conn.rattlers if conn.x0 > 0 else None)
    ax[2].plot(zh.h, zh.z, label=procedure)
ax[0].semilogy(f, np.exp(-f), "k--", lw=0.8, label="exp(-f)")
ax[0].set(xlabel=r"$F_N/\langle F_N\rangle$", ylabel="probability density")
ax[1].axhline(1.0, color="k", lw=0.8, ls="--")
ax[1].set(xlabel=r"$\cos\theta$ (axis z)", ylabel=r"$P(\cos\theta)$", ylim=(0, 2))
ax[2].set(xlabel=r"$h/\langle a\rangle$", ylabel=r"$z(h)$")
for a in ax:
    a.legend(frameon=False, fontsize=8)
fig.tight_layout()

# %% [markdown]
# z(h) starts at the coordination number of the stuck packing, slightly above z = z*(1 - x0)
# since each stuck rattler adds at least one contact, and then rises: the denser, better
# coordinated states have more near neighbours. In the seed, the differences between states at
# h/a <= 0.04 are not determined by the density and are below the resolution of tomography.

# %%
for procedure, (sim, contacts, forces) in states.items():
    conn = connectivity(sim.packing, contacts, forces, frictional=True)
    zh = gap_coordination(sim.packing, h_max=0.1, points=11, rattlers=conn.rattlers if conn.x0 > 0 else None)
    assert zh.z[0] >= conn.z - 1e-12 and np.all(np.diff(zh.z) >= 0)
    b = fabric(contacts, conn.carrying, axis="z").coefficients
    print(procedure, "z =", round(conn.z, 3), " z(0), z(0.05), z(0.1) =", zh.z[[0, 5, 10]].round(3),
          " b2 =", round(b["b2"], 3))

# %% [markdown]
# ## A' against A: a long agitation orders the packing
#
# The seed: "A = fast compression, frictionless. A' = longer agitation (Lubachevsky-Stillinger
# algorithm) ... A' more ordered than A", the agitation "at 0.5 <= Phi <= 0.6" giving partial
# crystallisation. `Recipe("A'")` agitates the gas, frictionless and undamped at constant kinetic
# energy, at Phi = 0.58 (`qsgran.procedures.agitation`), then runs A's stages. Order is measured by
# Steinhardt's bond-order parameters of the contact bonds (`qsgran.analysis.order`: global Q6 = 0.575 for
# FCC, 0.485 for HCP, about N_bonds^-1/2 for a random packing). Small mode: the 100 grains above,
# agitated 50 time units sqrt(m/(aP)). Full mode: the N = 500 glass states of `bench/order.py`
# (bench/results/order_n500.json; A against A' after 20, 100 and 500 time units, four seeds).

# %%
import json
from pathlib import Path

import qsgran
from qsgran.analysis.order import order_entries

if SMALL:
    prime, _ = prepare(Recipe("A'", params(), agitation_time=50.0), N, seed=0, steps=BUDGET)
    sim_a, contacts_a, _ = states["A"]
    prime_contacts, _ = prime.contacts_and_forces()
    order = [{"state": "A", "seed": 0, "phi": sim_a.solid_fraction, **order_entries(sim_a.packing, contacts_a)},
             {"state": "A'", "seed": 0, "agitation_time": 50.0, "phi": prime.solid_fraction,
              **order_entries(prime.packing, prime_contacts)}]
else:
    results = Path(qsgran.__file__).resolve().parents[1] / "bench" / "results" / "order_n500.json"
    order = json.loads(results.read_text())["rows"]
for r in order:
    print(f"{r['state']:3s} seed {r['seed']}  agitation {r.get('agitation_time') or 0:5.0f}  Phi = {r['phi']:.4f}  "
          f"Q4 = {r['q4']:.3f}  Q6 = {r['q6']:.3f}  W6 = {r['w6']:+.3f}  <q6> = {r['q6_local']:.3f}")

# %% [markdown]
# Check: every A' state is denser and more ordered (higher global Q6) than the A state of its seed.

# %%
for r in order:
    if r["state"] == "A'":
        a = next(s for s in order if s["state"] == "A" and s["seed"] == r["seed"])
        assert r["phi"] > a["phi"] and r["q6"] > a["q6"], (r, a)
