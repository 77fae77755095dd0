"""Regenerate tests/data/soft500.h5 (run from the repository root: python tests/data/make_soft_packing.py).

500 bidisperse spheres (diameter ratio 1.4), compressed from a gas to Phi = 0.70 in
8 affine steps and relaxed after each by L-BFGS on the harmonic overlap energy
(bench/network.py, function ``packing``, seed 0); forces F_N = h (K_N = 1), F_T = 0.
"""
import os
import sys

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", "..", "bench"))
from network import packing  # noqa: E402

from qsgran import Forces, find_contacts, io  # noqa: E402

if __name__ == "__main__":
    p = packing(500, 0.70, 0)
    c = find_contacts(p)
    io.save(os.path.join(os.path.dirname(__file__), "soft500.h5"), p, c, Forces(c.overlap, np.zeros((len(c), 3))),
            attrs={"provenance": "tests/data/make_soft_packing.py: bench/network.py packing(500, 0.70, seed=0), "
                                 "harmonic K_N = 1, F_N = h"})
