"""Regenerate tests/data/isostatic_2d.h5 (run from the repository root).

30 bidisperse disks (diameter ratio 1.4, seed 1) from a gas at Phi = 0.5, compressed by
the DEM (qsgran.dem.Simulation) under a fully stress-controlled cell (sigma = P I,
shear stresses imposed to 0, so the cell shape relaxes: a shear-stabilised packing),
frictionless linear law K_N = 1e4 P (kappa = 1e4), zeta = 0.9, inertia bounds 1e-3
(1e-2 in the gas), until the equilibrium criterion (force, torque 1e-6, stress 1e-4,
kinetic 1e-10) holds. Result at the time of writing: Phi = 0.8349, one rattler,
59 contacts, h = 0, k = 0.
"""
import os

import numpy as np

from qsgran import from_name, granular_gas
from qsgran.dem import CellControl, Criterion, Simulation

if __name__ == "__main__":
    rng = np.random.default_rng(1)
    diameters = np.where(rng.uniform(size=30) < 0.5, 2 / 2.4, 2.8 / 2.4)
    gas = granular_gas(30, 2, phi=0.5, diameters=diameters, seed=1)
    law = from_name("linear-linear", kn=1e4, kt_over_kn=0.5, mu=0.0, zeta=0.9)
    control = CellControl(np.ones((2, 2), bool), np.eye(2), np.zeros((2, 2)), pressure=1.0, inertia=1e-3,
                          inertia_gas=1e-2)
    sim = Simulation(gas, law, control=control, criterion=Criterion(force=1e-6, torque=1e-6, stress=1e-4,
                                                                     kinetic=1e-10))
    sim.run(1_000_000, until_equilibrium=True, check_every=1000)
    sim.save(os.path.join(os.path.dirname(__file__), "isostatic_2d.h5"),
             attrs={"provenance": "tests/data/make_isostatic_2d.py (qsgran.dem, shear-stabilised, kappa = 1e4)"})
