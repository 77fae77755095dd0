"""Objectives over the admissible set, shared by the cvxpy and the direct solvers.

With x = f / s the scaled forces on the used rows of G (:class:`Reduced`):

* ``feasibility``: no objective; an interior point returns a point near the
  analytic centre of the admissible set (not a physical selection).
* ``min-norm``: min (1/2) sum f^2, the minimum-norm representative.
* ``energy``: min (1/2) f^T k^-1 f, the complementary elastic energy with contact
  stiffnesses k (Castigliano / Menabrea); without sliding, and from a stress-free
  state, the limit of stiff elastic contacts.
* ``min`` / ``max``: extremes of a linear functional c . f, for instance one
  contact's F_N: the force indeterminacy made visible (Snoeijer et al., PRL 92,
  054302, 2004).
* ``load-factor``: max lambda with G^T f = F_0 + lambda F_1 (lower-bound limit
  analysis; see :func:`qsgran.rigid.load_factor`).
"""
import numpy as np

from ..checks import as_array
from ..errors import InputError

KINDS = ("feasibility", "min-norm", "energy", "min", "max", "load-factor")


def check_kind(kind, stiffness, functional, direction):
    """Validate the objective name and that its data is given."""
    if kind not in KINDS:
        raise InputError(f"objective: expected one of {', '.join(KINDS)}, got {kind!r}")
    needs = {"energy": ("stiffness", stiffness), "min": ("functional", functional),
             "max": ("functional", functional), "load-factor": ("direction", direction)}
    if kind in needs and needs[kind][1] is None:
        raise InputError(f"{needs[kind][0]}: the {kind!r} objective needs it")


def quadratic_weights(reduced, kind, stiffness):
    """Diagonal of P in x (weights of (1/2) sum w x^2), or None for a linear objective.

    Parameters
    ----------
    stiffness : array_like, shape (N_c,) or (N_c, c)
        Contact stiffnesses (K_N, or K_N then K_T per contact) for ``energy``.
    """
    if kind == "min-norm":
        return np.ones(len(reduced.rows))
    if kind != "energy":
        return None
    problem = reduced.problem
    nc, c = problem.n_contacts, problem.rows_per_contact
    k = as_array(stiffness, "stiffness")
    if k.shape == (nc,):
        k = np.repeat(k, c)
    elif k.shape == (nc, c):
        k = k.ravel()
    else:
        raise InputError(f"stiffness: expected shape ({nc},) or ({nc}, {c}), got {k.shape}")
    if np.any(k <= 0):
        raise InputError("stiffness: every contact stiffness must be > 0")
    return 1.0 / k[reduced.rows]


def linear_term(reduced, kind, functional):
    """q in x for ``min`` (c) or ``max`` (-c), restricted to the used rows; None otherwise.

    Parameters
    ----------
    functional : array_like, shape (c N_c,)
        Coefficients on the rows of G (see :func:`normal_force_functional`).
    """
    if kind not in ("min", "max"):
        return None
    cvec = as_array(functional, "functional", shape=(reduced.problem.rigidity.shape[0],))
    cvec = cvec[reduced.rows]
    if not np.any(cvec):
        raise InputError("functional: all coefficients on the used rows are zero")
    return cvec if kind == "min" else -cvec


def physical_objective(kind, f, weights, cvec, load_factor):
    """The objective value in physical units from the unscaled forces on the used rows."""
    if weights is not None:
        return float(0.5 * np.sum(weights * f ** 2))
    if cvec is not None:
        return float(cvec @ f) if kind == "min" else float(-cvec @ f)
    return float(load_factor) if kind == "load-factor" else 0.0


def normal_force_functional(problem, contact):
    """The functional c . f = F_N of one contact (index into the rows of G)."""
    nc = problem.n_contacts
    if not 0 <= int(contact) < nc:
        raise InputError(f"contact: index must lie in [0, {nc}), got {contact}")
    cvec = np.zeros(problem.rigidity.shape[0])
    cvec[int(contact) * problem.rows_per_contact] = 1.0
    return cvec
