"""FIRE relaxation of frictionless compressions (qsgran.dem.integrator, Bitzek et al. 2006)."""
import numpy as np
import pytest

from qsgran.dem import CellControl
from qsgran.dem.procedures import Recipe, initial_simulation, prepare
from qsgran.errors import InputError
from qsgran.params import Params


def frictionless(d, fire, n=100):
    """Compress a frictionless gas at P = 1 to equilibrium; returns the simulation and its report."""
    recipe = Recipe("A", Params(kappa=1000.0, mu=0.3, zeta=0.98, inertia=1e-3, d=d), fire=fire)
    sim = initial_simulation(recipe, n, seed=3)
    sim.law = recipe.params.contact_law(0.0)
    sim.control = CellControl.isotropic(1.0, d, inertia=1e-3, inertia_gas=1e-2, coupled=True)
    sim.fire = fire
    report = sim.run(2_000_000, until_equilibrium=True, check_every=500)
    return sim, report


@pytest.mark.slow
@pytest.mark.parametrize("d", [2, 3])
def test_fire_reaches_the_same_kind_of_equilibrium_sooner(d):
    damped, slow = frictionless(d, fire=False)
    relaxed, fast = frictionless(d, fire=True)
    assert fast["equilibrium"] and slow["equilibrium"]
    # the criterion holds in both (force, torque, stress 1e-4, kinetic 1e-8), so the pressures agree to 1e-4
    assert relaxed.pressure == pytest.approx(1.0, abs=1e-4)
    # both compress identically until the target pressure is first reached; what FIRE is for is the
    # relaxation after that, which must not take longer than the damped dynamics
    assert fast["steps"] <= slow["steps"]
    # the same compression history gives the same packing density to the precision the criterion fixes it
    # (Phi moves by O(stress residual / bulk modulus) ~ 1e-6, rearrangements after arming excepted: 2e-3)
    assert relaxed.solid_fraction == pytest.approx(damped.solid_fraction, abs=2e-3)


def test_fire_is_refused_with_friction():
    recipe = Recipe("D", Params(kappa=1000.0, mu=0.3, inertia=1e-3, d=2))
    sim = initial_simulation(recipe, 20, seed=0)
    with pytest.raises(InputError, match="fire"):
        sim.fire = True


@pytest.mark.slow
def test_fire_does_not_stay_on_after_a_stage():
    recipe = Recipe("A", Params(kappa=1000.0, mu=0.3, zeta=0.98, inertia=1e-3, d=2), fire=True)
    sim, reports = prepare(recipe, 40, seed=1, steps=2_000_000)
    assert not sim.fire and all(r["equilibrium"] for r in reports)
    assert np.all(np.isfinite(sim.a["v"]))
