"""Graded axisymmetric meshes of a truncated half-space, in units of the contact radius.

The quarter domain [0, L] x [0, L] in (r, z), z the depth into the body, is meshed
with tensor-product triangles: uniform spacing b/n_b over the contact region
[0, fine] in r and z, then geometric growth out to L (shared/methods.md section 4.3:
uniform h_e <= b/10 with P2 over 1.5 b, graded x1.15 beyond, gives about 1 % on the
Hertz quantities).

Named boundaries: ``top`` (z = 0, the contact surface), ``axis`` (r = 0) and
``far`` (r = L or z = L, where the point-load far field is imposed).
"""
import numpy as np
from skfem import MeshTri

from qsgran.checks import positive
from qsgran.errors import InputError


def graded_axis(n_b, fine=1.5, length=40.0, growth=1.15):
    """Node coordinates 0 = x_0 < ... < x_n = length.

    Spacing 1/n_b on [0, fine], then each interval ``growth`` times the previous
    one, the graded part stretched so that the last node lands on ``length``.
    Nodes fall on every multiple of 1/n_b inside [0, fine], so r = b is a node.
    """
    if int(n_b) != n_b or n_b < 2:
        raise InputError(f"n_b: number of elements across the contact radius must be an integer >= 2, got {n_b}")
    positive(fine, "fine")
    if length <= 2 * fine or growth <= 1.0:
        raise InputError(f"length, growth: need length > 2 fine and growth > 1, got {length}, {growth}")
    n_fine = int(round(fine * n_b))
    coords = list(np.linspace(0.0, n_fine / n_b, n_fine + 1))
    step = 1.0 / n_b
    while coords[-1] < length:
        step *= growth
        coords.append(coords[-1] + step)
    coords = np.array(coords)
    start = coords[n_fine]
    coords[n_fine:] = start + (coords[n_fine:] - start) * (length - start) / (coords[-1] - start)
    return coords


def contact_mesh(n_b=10, fine=1.5, length=40.0, growth=1.15):
    """Triangular mesh of [0, L]^2 in units of the contact radius b, with named boundaries.

    Parameters
    ----------
    n_b : int
        Elements across the contact radius in the uniform region.
    fine : float
        Extent of the uniform region, in units of b.
    length : float
        Domain size L / b (40 makes the truncation negligible once the
        point-load far field is imposed on ``far``).
    growth : float
        Ratio of successive intervals in the graded region.

    Returns
    -------
    skfem.MeshTri
    """
    axis = graded_axis(n_b, fine, length, growth)
    mesh = MeshTri.init_tensor(axis, axis)
    tol = 1e-9 * length
    return mesh.with_boundaries({
        "top": lambda x: x[1] < tol,
        "axis": lambda x: x[0] < tol,
        "far": lambda x: np.maximum(x[0], x[1]) > length - tol,
    })
