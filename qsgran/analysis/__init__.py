"""Micromechanical descriptors of packings (seed: J.-N. Roux's lecture).

Functions over :class:`~qsgran.packing.Packing`, :class:`~qsgran.contacts.Contacts`
and :class:`~qsgran.contacts.Forces` returning small frozen result objects.
"""
from .connectivity import Connectivity, connectivity, coordination_bounds

__all__ = ["Connectivity", "connectivity", "coordination_bounds"]
