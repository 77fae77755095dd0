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
# # 06 — Contact laws: finite-element Hertz and Cattaneo–Mindlin against closed forms and qsgran's law
#
# `contact_fem` solves the continuum contact problems behind qsgran's Hertz–Mindlin law with
# axisymmetric P2 finite elements (mode 0 for the normal load, Fourier mode 1 for the tangential
# load), a Boussinesq/Cerruti far field, and active sets on the condensed surface system.
# One sphere of an identical pair is modelled (Goodman's normal/tangential uncoupling is exact for
# identical materials). References: K. L. Johnson, *Contact Mechanics* (1985) §3.2, §4.2, §7.1–7.3;
# Mindlin (1949); Mindlin & Deresiewicz (1953); Elata & Berryman (1996).
#
# With `QSGRAN_NOTEBOOK_SMALL=1` the notebook uses its small sizes (the test suite runs it so).

# %%
import os

import matplotlib.pyplot as plt
import numpy as np

from contact_fem import analytic
from contact_fem.cattaneo import mindlin_contact
from contact_fem.crosscheck import compare, law_path, standard_paths
from contact_fem.hertz import axis_max_shear, hertz_contact, solve_normal, stresses_at
from contact_fem.mindlin import hysteresis_loop
from contact_fem.model import body_model
from contact_fem.path import fe_path, no_slip_force

SMALL = os.environ.get("QSGRAN_NOTEBOOK_SMALL") == "1"
N_B = 10
NUS = [0.3] if SMALL else [0.0, 0.3, 0.45]

# %% [markdown]
# ## 1. Hertz: two glass spheres (E = 70 GPa, ν = 0.3, R = 1 mm, h = 1 µm)
# Closed forms: F_N = (Ẽ √a / 3) h^{3/2}, b = √(a h)/2, p(r) = p0 √(1 − r²/b²), τ_max ≈ 0.31 p0 at 0.48 b.

# %%
E, R, H = 7e10, 1e-3, 1e-6
res = hertz_contact(0.3, E, R, H, n_b=N_B)
b_th, p0_th = analytic.hertz_contact_radius(R, H), analytic.hertz_p0(E, 0.3, R, H)
tau_th, depth_th = analytic.hertz_tau_max(0.3)
rows = [("F_N [N]", res.force, analytic.hertz_force(E, 0.3, R, H)),
        ("b [m]", res.contact_radius, b_th), ("p_max [Pa]", res.p_max, p0_th),
        ("tau_max/p_max", res.tau_max / res.p_max, tau_th), ("depth/b", res.tau_max_depth / b_th, depth_th)]
for name, fe, exact in rows:
    print(f"{name:>14s}  FE {fe:.5g}  closed form {exact:.5g}  error {fe / exact - 1:+.2%}")
    assert abs(fe / exact - 1) < 0.03

# %%
model = body_model(0.3, N_B)
state = solve_normal(model, 1.0)
z = np.linspace(0.0, 2.0, 81)
rr, tt, zz, _ = stresses_at(model, state, np.vstack([np.zeros_like(z), z]))
p0 = 2.0 / (np.pi * 0.91)
sr, sz = analytic.hertz_axis_stresses(z, 1.0, p0, 0.3)
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.5))
r = np.linspace(0, 1.2, 200)
ax1.plot(res.r / b_th, res.p / p0_th, "o", label="FE")
ax1.plot(r, analytic.hertz_pressure(r, 1.0, 1.0), label="Hertz")
ax1.set(xlabel="r / b", ylabel="p / p0", title="contact pressure")
ax1.legend()
ax2.plot(z, zz / p0, "o", ms=3, label="FE σ_z")
ax2.plot(z, sz / p0, "-", label="Johnson (3.45)")
ax2.plot(z, rr / p0, "s", ms=3, label="FE σ_r")
ax2.plot(z, sr / p0, "-")
ax2.plot(z, np.abs(zz - rr) / 2 / p0, ".", label="FE τ_1")
ax2.set(xlabel="z / b", ylabel="stress / p0", title="on the axis")
ax2.legend()
assert np.max(np.abs(zz - sz)) < 0.02 * p0

# %% [markdown]
# ## 2. Cattaneo–Mindlin: partial slip at constant F_N
# K_T(0)/K_N = 2(1−ν)/(2−ν); c/b = (1 − F_T/μF_N)^{1/3}; dF_T/dδ = K_T0 (1 − F_T/μF_N)^{1/3};
# dissipation per cycle in units of (μF_N)²/K_T0 (Mindlin–Deresiewicz).

# %%
for nu in NUS:
    out = mindlin_contact(nu, 0.5, 0.5, n_b=N_B).to_dict()
    print(f"nu={nu}: K_T0/K_N FE {out['kt0_over_kn']:.4f} closed {analytic.mindlin_stiffness_ratio(nu):.4f}; "
          f"c/b FE {out['stick_radius_over_b']:.4f} closed {analytic.stick_radius(0.5):.4f}; "
          f"W FE {out['dissipation']:.4f} closed {analytic.mindlin_dissipation(0.5):.4f}")
    assert abs(out["kt0_over_kn"] / analytic.mindlin_stiffness_ratio(nu) - 1) < 0.02

# %%
cm = mindlin_contact(0.3, 0.5, 0.75, n_b=N_B)
c = float(analytic.stick_radius(0.75))
fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 3.5))
r = np.linspace(0, 1, 300)
ax1.plot(cm.r, cm.traction, "o", label="FE q/(μ p0)")
ax1.plot(r, analytic.mindlin_traction(r, 1.0, c, 1.0, 1.0), label="Cattaneo–Mindlin")
ax1.plot(cm.r, cm.pressure, "s", mfc="none", label="FE p/p0")
ax1.set(xlabel="r / b", xlim=(0, 1.2), title="F_T = 0.75 μ F_N")
ax1.legend()
q = np.linspace(-0.75, 0.75, 200)
ax2.plot(cm.loop_delta, cm.loop_force, ".", label="FE")
ax2.plot(analytic.masing_displacement(q, 0.75), q, "-", label="Mindlin–Deresiewicz")
ax2.plot(-analytic.masing_displacement(-q, 0.75), q, "-", color="C1")
ax2.set(xlabel="δ K_T0/(μ F_N)", ylabel="F_T/(μ F_N)", title="hysteresis loop")
ax2.legend()
print(f"dissipation FE {cm.dissipation:.4f}, closed form {analytic.mindlin_dissipation(0.75):.4f}")
assert abs(cm.dissipation / analytic.mindlin_dissipation(0.75) - 1) < 0.05

# %% [markdown]
# ## 3. Path dependence without slip (μ = ∞) and qsgran's law
# Normal-then-tangential loading gives F_T = K_T(h) δ, proportional loading (2/3) K_T(h) δ
# (Elata & Berryman 1996). qsgran's incremental law F_T += K_T(h) Δu_T reproduces it; the rescale
# F_T ← (K_T'/K_T) F_T on unloading is what the continuum does when the stuck disk recedes.
# Units: E = 1, sphere radius 1.

# %%
model = body_model(0.3, N_B)
rows_inf = compare(model, np.inf)
rows_mu = compare(model, 0.3)
h1 = standard_paths()["normal_then_tangential"][0][-1]
print("mu = inf: proportional / normal-then-tangential, FE",
      rows_inf["proportional"]["ft_fe"] / rows_inf["normal_then_tangential"]["ft_fe"], "closed form 2/3")
for mu, rows in (("inf", rows_inf), ("0.3", rows_mu)):
    print(f"\nmu = {mu}")
    for name, row in rows.items():
        print(f"{name:>24s}  " + "  ".join(f"{k}={v:+.4g}" for k, v in row.items()))
assert abs(rows_inf["proportional"]["ft_fe"] / rows_inf["normal_then_tangential"]["ft_fe"] - 2 / 3) < 0.01
for rows in (rows_inf, rows_mu):
    for name in ("tangential_cycle", "rectangle", "rectangle_reverse"):
        assert rows[name]["work_law"] >= -1e-9 and rows[name]["work_fe"] >= -1e-9
assert rows_inf["rectangle"]["work_law_no_rescale"] < 0

# %%
fig, axes = plt.subplots(1, 2, figsize=(10, 3.5))
for ax, mu in zip(axes, (np.inf, 0.3)):
    for k, name in enumerate(("normal_then_tangential", "proportional", "tangential_cycle", "rectangle")):
        h, d, _ = standard_paths()[name]
        ax.plot(d, fe_path(model, h, d, mu).ft, "-", color=f"C{k}", label=f"{name} (FE)")
        ax.plot(d, law_path(0.3, mu, h, d)[1], "--", color=f"C{k}")
    ax.set(xlabel="δ", ylabel="F_T", title=f"μ = {mu}: FE (solid) and qsgran law (dashed)")
axes[0].legend(fontsize=7)

# %% [markdown]
# **Reading.** The law is exact where the continuum has no slip (μ = ∞: loading, proportional paths,
# receding contacts, where the rescale is the continuum rule). With friction it is stiffer than
# Cattaneo–Mindlin below the Coulomb limit (no partial slip: no dissipation for cycles below
# μF_N, where the continuum dissipates ∝ amplitude³) and it slides at δ = μF_N/K_T instead of
# 1.5 μF_N/K_T0. On every closed path tried, the law with the rescale dissipates (work ≥ 0); without
# the rescale it creates energy on the rectangle cycle.
