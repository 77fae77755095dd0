"""Perfect lattices of touching unit-diameter grains, for tests with exact answers.

Each function returns a :class:`qsgran.Packing` in a periodic orthorhombic cell
holding whole unit cells, nearest neighbours at distance exactly 1 (diameter 1).
Because touching grains have overlap 0 up to rounding, list their contacts with
:func:`touching_contacts` (a tiny positive gap), not ``find_contacts(p)``.

Minimum sizes (find_contacts needs every cell width > 2): fcc n >= 2,
hcp nx >= 3, ny >= 2, nz >= 2, simple_cubic n >= 3, triangular nx >= 3, ny >= 2,
square n >= 3.

| lattice      | z  | solid fraction        |
|--------------|----|-----------------------|
| fcc, hcp     | 12 | pi / (3 sqrt 2)       |
| simple_cubic | 6  | pi / 6                |
| triangular   | 6  | pi / (2 sqrt 3)       |
| square       | 4  | pi / 4                |
"""
import numpy as np

from qsgran import Cell, Packing, find_contacts


def _replicate(basis, cell_lengths, counts):
    """Copies of the basis (fractional coordinates of one unit cell) on a grid."""
    basis = np.asarray(basis, dtype=float)
    grid = np.stack(np.meshgrid(*[np.arange(n) for n in counts], indexing="ij"), axis=-1).reshape(-1, len(counts))
    frac = (grid[:, None, :] + basis[None, :, :]).reshape(-1, len(counts))
    lengths = np.asarray(cell_lengths, dtype=float)
    x = frac * lengths
    return Packing(x, np.full(len(x), 0.5), Cell.box(lengths * np.asarray(counts)))


def fcc(nx, ny, nz):
    """Face-centred cubic: cubic unit cell of side sqrt 2 with 4 grains."""
    basis = [[0, 0, 0], [0.5, 0.5, 0], [0.5, 0, 0.5], [0, 0.5, 0.5]]
    return _replicate(basis, [np.sqrt(2.0)] * 3, (nx, ny, nz))


def hcp(nx, ny, nz):
    """Hexagonal close packed (ABAB stacking): orthohexagonal cell 1 x sqrt 3 x sqrt(8/3), 4 grains."""
    basis = [[0, 0, 0], [0.5, 0.5, 0], [0.5, 1.0 / 6.0, 0.5], [0, 2.0 / 3.0, 0.5]]
    return _replicate(basis, [1.0, np.sqrt(3.0), np.sqrt(8.0 / 3.0)], (nx, ny, nz))


def simple_cubic(nx, ny, nz):
    """Simple cubic lattice of side 1."""
    return _replicate([[0, 0, 0]], [1.0, 1.0, 1.0], (nx, ny, nz))


def triangular(nx, ny):
    """2D triangular (hexagonal) lattice: rectangular cell 1 x sqrt 3 with 2 disks."""
    return _replicate([[0, 0], [0.5, 0.5]], [1.0, np.sqrt(3.0)], (nx, ny))


def square(nx, ny):
    """2D square lattice of side 1."""
    return _replicate([[0, 0]], [1.0, 1.0], (nx, ny))


def touching_contacts(packing, gap=1e-9):
    """Contacts of a lattice: pairs closer than ``gap`` (touching up to rounding)."""
    return find_contacts(packing, gap=gap)
