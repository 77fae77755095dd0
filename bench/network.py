"""Benchmark of the network solver on an N = 4000 frictional 3D packing (not a test).

The packing: 4000 bidisperse spheres (diameter ratio 1.4), compressed from a gas in
small affine steps to Phi = 0.70 and relaxed after each step by L-BFGS on the
harmonic overlap energy (a fast frictionless relaxation written here; no DEM
packing of this size is stored in the repository). Contact law: linear-linear,
K_N = 1, K_T / K_N = 0.8235 (Mindlin at nu = 0.3), frictional network (d rows
per contact, rotations), F_T = 0.

Measured: wall time of ``qsgran.network.count`` (sparse inertia method, two
factorisations: the count and the gap certificate) and of
``qsgran.moduli.elastic_tensor`` (full 6 x 6 tensor), peak resident memory.
Prints JSON and writes bench/results/network.json.

OpenBLAS runs single-threaded here (set before numpy loads): on this 2-core machine
shared by several jobs, its spinning threads made the many small dense fronts of the
elimination ~10x slower (N = 1000: 15 s with 2 threads under load, 1.2 s with one).

Usage: python bench/network.py [--n 4000] [--seed 0] [--packing FILE] [--save FILE]
"""
import argparse
import os
import resource
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np  # noqa: E402
from scipy.optimize import minimize  # noqa: E402

from qsgran import Forces, Packing, find_contacts, from_name, granular_gas, io  # noqa: E402
from qsgran.moduli import elastic_tensor  # noqa: E402
from qsgran.network import count  # noqa: E402
import report  # noqa: E402  (bench/report.py, beside this script)


class OverlapEnergy:
    """Harmonic energy sum h^2 / 2 and its gradient, with a Verlet list (margin 0.3).

    The list is rebuilt whenever a grain has moved more than half the margin since
    the last build, so it always holds every overlapping pair.
    """

    def __init__(self, packing, margin=0.3):
        self.packing, self.margin, self.x_ref = packing, margin, None

    def _pairs(self, x):
        if self.x_ref is None or np.abs(x - self.x_ref).max() > 0.5 * self.margin:
            near = find_contacts(self.packing.with_positions(x), gap=self.margin)
            self.pairs, self.x_ref = (near.ij[:, 0], near.ij[:, 1], near.image.astype(float)), x.copy()
        return self.pairs

    def __call__(self, x_flat):
        x = x_flat.reshape(-1, 3)
        i, j, image = self._pairs(x)
        r = x[j] - x[i] + image @ self.packing.cell.H.T
        ell = np.linalg.norm(r, axis=1)
        h = np.maximum(self.packing.radii[i] + self.packing.radii[j] - ell, 0.0)
        g = h[:, None] * r / ell[:, None]
        grad = np.zeros_like(x)
        np.add.at(grad, i, g)
        np.add.at(grad, j, -g)
        return 0.5 * np.sum(h ** 2), grad.ravel()


def relax(p, gtol):
    """L-BFGS on the overlap energy at fixed cell."""
    res = minimize(OverlapEnergy(p), p.x.ravel(), jac=True, method="L-BFGS-B",
                   options={"gtol": gtol, "ftol": 1e-18, "maxiter": 100000, "maxcor": 30})
    return p.with_positions(res.x.reshape(-1, 3))


def packing(n, phi, seed):
    """Gas at 0.4 compressed in 8 affine steps to phi, relaxed after each."""
    rng = np.random.default_rng(seed)
    diameters = np.where(rng.uniform(size=n) < 0.5, 2.0 / 2.4, 2.8 / 2.4)
    p = granular_gas(n, 3, phi=0.4, diameters=diameters, seed=seed)
    for target in np.linspace(0.4, phi, 9)[1:]:
        scale = (p.solid_fraction / target) ** (1.0 / 3.0)
        p = relax(Packing(p.x * scale, p.radii, p.cell.deformed(np.eye(3) * scale)), gtol=1e-6)
    return relax(p, gtol=1e-10)


def timed(fn, *args, **kwargs):
    """Result, wall time and CPU time of this process (the machine is shared: both are reported)."""
    start, cpu = time.perf_counter(), time.process_time()
    out = fn(*args, **kwargs)
    return out, (time.perf_counter() - start, time.process_time() - cpu)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--n", type=int, default=4000)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--packing", help="reuse a packing saved by --save (skips the relaxation)")
    parser.add_argument("--save", help="save the relaxed packing to this qsgran file")
    args = parser.parse_args()
    if args.packing:
        p, prep_s = io.load(args.packing).packing, None
    else:
        p, (prep_s, _) = timed(packing, args.n, 0.70, args.seed)
    c = find_contacts(p)
    forces = Forces(c.overlap, np.zeros((len(c), 3)))
    if args.save:
        io.save(args.save, p, c, forces)
    law = from_name("linear-linear", kn=1.0, kt_over_kn=0.8235, mu=0.5)
    counts, count_s = timed(count, p, c, forces, frictional=True, method="sparse")
    _, count1_s = timed(count, p, c, forces, frictional=True, method="sparse", gap_probe=None)
    moduli, moduli_s = timed(elastic_tensor, p, c, law, forces, frictional=True)
    overlap_lever, overlap_s = timed(elastic_tensor, p, c, law, forces, frictional=True, lever="overlap")
    frictionless, frictionless_s = timed(count, p, c, forces, frictional=False, method="sparse")
    result = {
        "n_grains": p.n, "n_contacts": len(c), "phi": p.solid_fraction, "packing_s": prep_s,
        "counts": {"n_dof": counts.n_dof, "n_rows": counts.n_rows, "rank": counts.rank, "h": counts.h,
                   "k": counts.k, "n_rattlers": counts.n_rattlers, "trivial": counts.trivial, "gap": counts.gap,
                   "seconds": count_s[0], "cpu_seconds": count_s[1],
                   "seconds_without_gap_certificate": count1_s[0], "cpu_seconds_without_gap_certificate": count1_s[1]},
        "counts_frictionless": {"h": frictionless.h, "k": frictionless.k, "seconds": frictionless_s[0],
                                "cpu_seconds": frictionless_s[1]},
        "moduli": {"bulk": moduli.bulk, "shear": moduli.shear, "bulk_affine": moduli.bulk_affine,
                   "shear_affine": moduli.shear_affine, "seconds": moduli_s[0], "cpu_seconds": moduli_s[1]},
        "moduli_dem_lever": {"bulk": overlap_lever.bulk, "shear": overlap_lever.shear, "seconds": overlap_s[0],
                             "cpu_seconds": overlap_s[1],
                             "note": "lever='overlap': non-symmetric K, LU fronts"},
        "load_average_1min": os.getloadavg()[0],
        "peak_rss_gb": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1e6,
        "cpu_count": os.cpu_count(),
    }
    report.write(result, "network")


if __name__ == "__main__":
    main()
