"""Stepwise(quench=True): the zero modes of the contact network stopped, the equilibrium unchanged.

State: tests/data/load_D3.h5 (64 spheres of state D, Hertz-Mindlin) with friction raised to 1e9 (nothing
slides), relaxed to a criterion with a tight kinetic bound. A sphere with exactly two force-carrying
contacts at c1, c2 has one mechanism (J.-N. Roux's lecture, h = k = 1 for one mobile sphere between two
fixed ones): the rotation omega u about the line through c1 and c2 (u = (c2 - c1) / |c2 - c1|), with the
centre velocity omega u x (x - c1), leaves both contact points at rest, so no contact force resists or
damps it. The tests give such a pivot to one sphere, built here from the contact geometry.
"""
import os

import numpy as np
import pytest

from qsgran import io
from qsgran.dem import CellControl, Criterion
from qsgran.errors import ConvergenceError
from qsgran.procedures.loading import Stepwise, run_path
from qsgran.procedures.loading.driver import start_simulation

DATA = os.path.join(os.path.dirname(os.path.dirname(__file__)), "data", "load_D3.h5")
# the kinetic bound is the tight one of bench/quasistatic.py's elastic steps; the stress bound 1e-4 P is
# the default: this small sample's cell does not settle below 1.6e-5 P (measured, forces at 1e-11 <F_N>)
CRITERION = Criterion(force=1e-8, torque=1e-8, stress=1e-4, kinetic=1e-14)


def degrees(sim):
    """Force-carrying contacts per grain, counted from the contact list."""
    contacts, _ = sim.contacts_and_forces()
    return np.bincount(contacts.ij.ravel(), minlength=sim.packing.n)


def give_pivot(sim, omega):
    """Set the pivot of one 2-contact sphere: spin omega u, centre velocity omega u x (x - c1)."""
    contacts, _ = sim.contacts_and_forces()
    grain = int(np.flatnonzero(degrees(sim) == 2)[0])
    points = []
    for k in np.flatnonzero((contacts.ij == grain).any(axis=1)):
        sign = 1.0 if contacts.ij[k, 0] == grain else -1.0   # the normal points from ij[k, 0] to ij[k, 1]
        points.append(sim.packing.x[grain] + sign * sim.packing.radii[grain] * contacts.normal[k])
    u = (points[1] - points[0]) / np.linalg.norm(points[1] - points[0])
    v, w = sim.velocities.copy(), sim.spins.copy()
    v[grain] = omega * np.cross(u, sim.packing.x[grain] - points[0])
    w[grain] = omega * u
    sim.velocities, sim.spins = v, w
    return grain


@pytest.fixture(scope="module")
def pivoting(tmp_path_factory):
    """The relaxed state with one sphere pivoting, saved; and the same state at rest."""
    sim = start_simulation(io.load(DATA), DATA)
    sim.law = sim.law.with_friction(1e9)
    sim.criterion = CRITERION
    sim.control = CellControl.isotropic(1.0, 3, components="all", inertia=1e-3)
    # every grain stopped first: the prepared state's rattlers and pivots keep the kinetic energy at 3e-11
    # P a^3 per grain after 10^6 steps (measured), the same zero modes as below
    sim.velocities, sim.spins = np.zeros_like(sim.velocities), np.zeros_like(sim.spins)
    assert sim.run(200_000, until_equilibrium=True)["equilibrium"]
    folder = tmp_path_factory.mktemp("quench")
    sim.save(folder / "rest.h5")
    grain = give_pivot(sim, 1e-5)
    sim.save(folder / "pivot.h5")
    return str(folder / "rest.h5"), str(folder / "pivot.h5"), grain


def test_quench_stops_exactly_the_grains_with_fewer_than_d_contacts(pivoting):
    sim = start_simulation(io.load(pivoting[1]), pivoting[1])
    rng = np.random.default_rng(0)
    v, w = rng.normal(size=(sim.packing.n, 3)), rng.normal(size=(sim.packing.n, 3))
    sim.velocities, sim.spins = v, w
    forces = sim.contacts_and_forces()[1].fn.copy()
    loose = degrees(sim) < 3
    assert 0 < loose.sum() < sim.packing.n
    assert sim.quench_zero_modes() == loose.sum()
    assert np.all(sim.velocities[loose] == 0) and np.all(sim.spins[loose] == 0)
    assert np.array_equal(sim.velocities[~loose], v[~loose]) and np.array_equal(sim.spins[~loose], w[~loose])
    assert np.array_equal(sim.contacts_and_forces()[1].fn, forces)
    rattlers = degrees(sim) < 2
    sim.velocities, sim.spins = v, w
    assert sim.quench_zero_modes(2) == rattlers.sum() < loose.sum()


def test_a_pivot_is_a_zero_mode_the_quench_removes(pivoting):
    rest, pivot, grain = pivoting
    sim = start_simulation(io.load(pivot), pivot)
    energy = sim.kinetic_energy(2)
    sim.run(20_000)
    # undamped: the pivot keeps its kinetic energy (measured: 1 - 1e-6 of it after 20,000 steps), where a
    # motion the contacts resist would have been damped at zeta = 0.98 within a few hundred steps
    assert sim.kinetic_energy(2) > 0.5 * energy
    path = Stepwise(dq=1e-3, increments=1, inertia=1e-3)
    with pytest.raises(ConvergenceError):
        run_path(path, source=pivot, steps=100_000)
    quenched, _ = run_path(Stepwise(dq=1e-3, increments=1, inertia=1e-3, quench=True), source=pivot,
                           steps=100_000)
    reference, _ = run_path(path, source=rest, steps=100_000)
    assert quenched.curve["equilibrium"][-1] and reference.curve["equilibrium"][-1]
    eps, eps_ref = np.asarray(quenched.curve["eps"][-1]), np.asarray(reference.curve["eps"][-1])
    # the same equilibrium of the same network: the strains may differ by the stress bound's share, 1e-4 P
    # against dq = 1e-3 P (10 %); measured 1.9e-6 (7,000 steps quenched, 6,800 for the state at rest)
    assert np.linalg.norm(eps - eps_ref) < 0.1 * np.linalg.norm(eps_ref)
