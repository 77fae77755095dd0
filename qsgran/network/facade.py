"""A thin facade over the network functions: one packing, its contacts, forces and law."""
from dataclasses import dataclass

from ..contacts import Contacts, Forces
from ..errors import InputError
from ..packing import Packing
from .counts import count
from .rigidity import force_vector, rigidity_matrix
from .stiffness import stiffness_matrix


@dataclass(frozen=True)
class Network:
    """Contact network of a packing (functions first; this only binds their common inputs).

    Examples
    --------
    >>> from qsgran import Cell, Packing, contacts_from_pairs
    >>> p = Packing([[0.5, 0.5], [1.5, 0.5]], [0.5, 0.5], Cell.box([3.0, 3.0]))
    >>> net = Network(p, contacts_from_pairs(p, [[0, 1]]))
    >>> net.rigidity()[0].shape
    (2, 9)
    """

    packing: Packing
    contacts: Contacts
    forces: Forces | None = None
    law: object = None
    frictional: bool = True

    def rigidity(self, cell=True, rattlers=None):
        """(G, DofMap), :func:`~qsgran.network.rigidity.rigidity_matrix`."""
        return rigidity_matrix(self.packing, self.contacts, self.frictional, cell, rattlers)

    def load(self, cell=True, rattlers=None):
        """G^T f for the stored forces: external forces, torques / R and V sigma."""
        if self.forces is None:
            raise InputError("forces: this network has no contact forces; pass forces=Forces(fn, ft)")
        G, dofs = self.rigidity(cell, rattlers)
        return G.T @ force_vector(self.contacts, self.forces, dofs)

    def counts(self, **options):
        """:func:`~qsgran.network.counts.count` with this network's forces and friction model."""
        return count(self.packing, self.contacts, self.forces, frictional=self.frictional, **options)

    def stiffness(self, **options):
        """(K, DofMap), :func:`~qsgran.network.stiffness.stiffness_matrix` (needs a law)."""
        if self.law is None:
            raise InputError("law: the stiffness needs a contact law; pass law=qsgran.from_name(...)")
        return stiffness_matrix(self.packing, self.contacts, self.law, self.forces, frictional=self.frictional,
                                **options)
