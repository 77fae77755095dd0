"""qsgran: micromechanics of model granular materials.

Periodic explicit DEM, packing analysis and the contact-network solver
(quasistatic limit I -> 0 and rigid limit kappa -> infinity), after J.-N. Roux's
programme "Generation, compression, quasistatic deformation of model granular
materials".
"""
from .cell import Cell
from .contacts import Contacts, Forces, contacts_from_pairs, find_contacts
from .errors import ConvergenceError, FileFormatError, InfeasibleError, InputError, QsgranError, SolverError
from .laws import ContactLaw, from_name
from .packing import Packing, granular_gas
from .params import Material, Params, Units

__version__ = "0.1.0"

__all__ = [
    "Cell", "Contacts", "Forces", "contacts_from_pairs", "find_contacts", "ContactLaw", "from_name",
    "Packing", "granular_gas", "Material", "Params", "Units", "QsgranError", "InputError", "FileFormatError",
    "ConvergenceError", "SolverError", "InfeasibleError", "__version__",
]
