"""Consistency checks of the arrays handed to the analysis functions.

Every analysis function takes a :class:`~qsgran.packing.Packing`, its
:class:`~qsgran.contacts.Contacts` and (for force statistics) the aligned
:class:`~qsgran.contacts.Forces`. These checks make a mismatch fail loudly with
the name of the offending argument instead of giving silently wrong numbers.
"""
import numpy as np

from ..contacts import Contacts, Forces
from ..errors import InputError
from ..packing import Packing


def check_packing(packing):
    """Return ``packing`` after checking its type (an empty packing is refused)."""
    if packing is None:
        raise InputError("packing: got None (an empty packing); load or build a Packing with N >= 2 grains")
    if not isinstance(packing, Packing):
        raise InputError(f"packing: expected a qsgran.Packing, got {type(packing).__name__}")
    return packing


def check_contacts(packing, contacts):
    """Check that ``contacts`` refer to the grains and dimension of ``packing``."""
    check_packing(packing)
    if not isinstance(contacts, Contacts):
        raise InputError(f"contacts: expected a qsgran.Contacts, got {type(contacts).__name__}; "
                         "build it with find_contacts(packing)")
    nc = len(contacts)
    if nc and contacts.d != packing.d:
        raise InputError(f"contacts: dimension {contacts.d} does not match the packing (d = {packing.d}); "
                         "use the contacts of this packing")
    for name in ("image", "branch", "normal"):
        arr = getattr(contacts, name)
        if arr.shape != (nc, packing.d):
            raise InputError(f"contacts.{name}: expected shape ({nc}, {packing.d}), got {arr.shape}; "
                             "rebuild the contacts with contacts_from_pairs")
    if contacts.overlap.shape != (nc,):
        raise InputError(f"contacts.overlap: expected shape ({nc},), got {contacts.overlap.shape}")
    if nc and (contacts.ij.min() < 0 or contacts.ij.max() >= packing.n):
        raise InputError(f"contacts.ij: grain indices must lie in [0, {packing.n}) for this packing of "
                         f"N = {packing.n} grains; the contacts belong to another packing")
    return contacts


def check_forces(contacts, forces, required=True):
    """Check that ``forces`` are aligned with ``contacts`` and that F_N >= 0.

    Parameters
    ----------
    contacts : Contacts
    forces : Forces or None
    required : bool
        Raise when ``forces`` is None (a force-dependent quantity was asked for).
    """
    if forces is None:
        if required:
            raise InputError("forces: this quantity needs contact forces, and none were given (the file has "
                             "no /contacts/fn); run the DEM to equilibrium (qsgran prepare) or analyse the "
                             "geometry only")
        return None
    if not isinstance(forces, Forces):
        raise InputError(f"forces: expected a qsgran.Forces, got {type(forces).__name__}")
    if len(forces) != len(contacts):
        raise InputError(f"forces: {len(forces)} forces for {len(contacts)} contacts; pass the forces "
                         "aligned with these contacts")
    if len(forces) and forces.ft.shape[1] != contacts.d:
        raise InputError(f"forces.ft: expected shape ({len(forces)}, {contacts.d}), got {forces.ft.shape}")
    if np.any(forces.fn < 0):
        worst = float(forces.fn.min())
        raise InputError(f"forces.fn: normal forces must be >= 0 (repulsive, no adhesion); the smallest is "
                         f"{worst:.3g}; adhesive contacts are not supported by this analysis")
    return forces


def check_tol(tol):
    """Relative force threshold, finite and in [0, 1)."""
    tol = float(tol)
    if not np.isfinite(tol) or tol < 0 or tol >= 1:
        raise InputError(f"tol: the relative force threshold must be finite and in [0, 1), got {tol}")
    return tol
