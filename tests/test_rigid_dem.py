"""Frictionless DEM forces converge to the unique rigid forces of their isostatic network, like 1/kappa.

A frictionless packing is prepared by the DEM (procedure D with mu = 0, linear
law F_N = K_N h, K_N = kappa in reduced units) under isotropic pressure P = 1 with
a homothetic cell, then re-equilibrated at kappa = 1e3, 1e4, 1e5 on the SAME
contact network: each start has the overlaps h = F_N(1e3) / kappa (found by
Newton's method on the gap equations), so that the DEM relaxes without the
transient that would rearrange a fragile frictionless packing.

The rigid reference lives on the kappa -> infinity geometry: the configuration
where every contact of the network touches exactly (gaps h_c = 0, again Newton on
the gap equations). A homothetic cell imposes only the mean stress, so the rigid
problem has the grain translations and the volume as unknowns: the load is
V tr(sigma) = V d P on the volume column. With N_c = d (N' - 1) + 1 contacts and a
full-rank G the network is isostatic (Roux, PRE 61, 6802, 2000): the rigid forces
are unique, fixed by the load. The DEM state at stiffness kappa differs from the
rigid geometry by displacements O(h) = O(1 / kappa), and so do its forces.
"""
import numpy as np
import pytest

from qsgran import Cell, Packing, Params, find_contacts
from qsgran.dem import CellControl, Criterion, Simulation
from qsgran.dem.procedures import Recipe, prepare
from qsgran.rigid import homothetic_set, solve, with_overlaps

KAPPAS = (1e3, 1e4, 1e5)
# Residual forces, torques and stress mismatch below 1e-8 <F_N>: the force error at kappa = 1e5
# is ~1e-5 <F_N> or more (measured below), so the DEM's own imbalance perturbs it by < 1e-3 of
# itself. The default 1e-4 would swamp it. (1e-9 is not reachable at kappa = 1e5: the round-off
# of h = R_i + R_j - |r| times K_N = 1e5 leaves residuals of a few 1e-9.)
TIGHT = Criterion(force=1e-8, torque=1e-8, stress=1e-8, kinetic=1e-20)


def relaxed(packing, kappa, d):
    """The DEM equilibrium at stiffness kappa from ``packing`` (FIRE, homothetic cell at P = 1)."""
    law = Params(kappa=kappa, mu=0.0, law="linear", d=d).contact_law(0.0)
    sim = Simulation(packing, law, CellControl.isotropic(1.0, d, inertia=1e-3, coupled=True), criterion=TIGHT)
    sim.fire = True
    sim.run(400000, until_equilibrium=True, check_every=500)
    return sim


def network(sim):
    """Force-carrying pairs (i < j, sorted) and their normal forces."""
    contacts, forces = sim.contacts_and_forces()
    ij = np.sort(contacts.ij, axis=1)
    order = np.lexsort(ij.T[::-1])
    return ij[order], forces.fn[order]


def kappa_series(d, n, seed, reference=0):
    """DEM forces at KAPPAS and the rigid forces on one network, or None if it is not isostatic or changes.

    The network is that of the DEM state at KAPPAS[reference] (prepared at 1e3, then relaxed
    there); the other stiffnesses start from the overlaps F_N / kappa of that state. At
    kappa = 1e3 near-contacts (gaps < 1e-3) often close and add a redundant contact, and a
    relaxation may still open or close one: the claim is about one isostatic network, so such
    samples are skipped (the caller takes the next seed).
    """
    params = Params(kappa=KAPPAS[0], mu=0.0, law="linear", d=d, inertia=1e-3)
    recipe = Recipe("D", params, polydispersity=1.4, fire=True)  # identical spheres would crystallise
    sim = relaxed(prepare(recipe, n=n, seed=seed, steps=400000)[0].packing, KAPPAS[reference], d)
    ij, fn_ref = network(sim)
    n_kept = len(np.unique(ij))
    if len(ij) != d * (n_kept - 1) + 1:
        return None
    touching, image = with_overlaps(sim.packing, ij, np.zeros(len(ij)))
    rigid = homothetic_set(touching, ij, image)
    # isostatic: N_c = d (N' - 1) + 1 unknowns (translations less a rigid shift, volume) and full rank,
    # so no self-stress (h = 0, unique forces) and no mechanism
    assert np.linalg.matrix_rank(rigid.rigidity.toarray()) == len(ij)
    fn_rigid = solve(rigid, "min-norm").fn
    fn_dem = []
    for k, kappa in enumerate(KAPPAS):
        if k == reference:
            fn_dem.append(fn_ref)
            continue
        ij_k, fn_k = network(relaxed(with_overlaps(sim.packing, ij, fn_ref / kappa)[0], kappa, d))
        if not np.array_equal(ij_k, ij):
            return None
        fn_dem.append(fn_k)
    return fn_dem, fn_rigid


@pytest.mark.slow
@pytest.mark.parametrize("d, n", [(2, 30)])
# Not in 3D: with 30 polydisperse spheres the kappa = 1e4 networks were isostatic but the 1e3
# states always had 2-5 more contacts (gaps < 1e-3 closing), so no one network spans 1e3-1e5.
def test_dem_forces_converge_to_the_isostatic_rigid_forces_like_one_over_kappa(d, n):
    series = next((s for s in map(lambda seed: kappa_series(d, n, seed), range(1, 16)) if s is not None), None)
    assert series is not None, "no isostatic network kept at all three stiffnesses among seeds 1-15"
    fn_dem, fn_rigid = series
    errors = [np.abs(fn - fn_rigid).max() / fn_rigid.mean() for fn in fn_dem]
    slope = np.polyfit(np.log10(KAPPAS), np.log10(errors), 1)[0]
    last = np.log10(errors[2] / errors[1])
    # error = c1 / kappa + c2 / kappa^2 + ...: fragile isostatic networks have a large second-order
    # term (kappa * error = 176, 116, 112 <F_N> on seed 4 in 2D: +57% at 1e3, +3% at 1e4), which
    # tilts the three-point slope by ~0.1; the last decade is nearly asymptotic (c2 / (c1 kappa)
    # ~ 0.03 at 1e4 shifts it by ~0.02), and the DEM residuals (1e-8) add < 1e-3 at 1e5. A floor,
    # kappa^(-1/2) or kappa^(-2) would give 0, -0.5 or -2.
    assert slope == pytest.approx(-1.0, abs=0.15), (errors, slope)
    assert last == pytest.approx(-1.0, abs=0.05), (errors, last)


@pytest.mark.parametrize("d", [2, 3])
def test_square_lattice_overlaps_and_homothetic_forces(d):
    """Simple cubic lattice, spacing 1: overlaps 0.01 = a homothetic shrink to 0.99; F_N = P a^(d-1)."""
    n = 3
    x = np.array(np.meshgrid(*[np.arange(n)] * d, indexing="ij"), dtype=float).reshape(d, -1).T
    lattice = Packing(x + 0.1, np.full(n ** d, 0.5), Cell(np.eye(d) * n))
    ij = find_contacts(lattice, gap=1e-9).ij
    moved, image = with_overlaps(lattice, ij, np.full(len(ij), 0.01))
    assert moved.cell.H == pytest.approx(0.99 * lattice.cell.H, abs=1e-13)
    assert find_contacts(moved).overlap == pytest.approx(0.01, abs=1e-13)
    # each bond carries F_N = P times the cell face per bond, 0.99^(d-1) after the shrink
    fn = solve(homothetic_set(moved, ij, image, pressure=2.0), "min-norm").fn
    assert fn == pytest.approx(2.0 * 0.99 ** (d - 1), rel=1e-9)
