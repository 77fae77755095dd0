"""Mechanisms: grain and cell velocities q that a load excites.

A velocity field q (on the columns of G) gives each contact the approach rate
Delta = G q (compression positive). It is compatible with rigid grains under
associated Coulomb friction when every contact opens at least mu times as fast
as it slips,

    -Delta_N,c >= mu |Delta_T,c|    (frictionless: -Delta_N,c >= 0),

that is, -Delta lies in the dual cone K* = {(a, b): a >= mu |b|} of the force
cone K = {|F_T| <= mu F_N}: the dilatant, associated flow rule (shared/methods.md section 3.4). By Farkas' lemma for
conic systems, no admissible force set exists exactly when some compatible q
receives positive work F_ext . q > 0: for admissible f one would have
F_ext . q = f . G q <= 0. Real, non-associated friction slides without
dilation, so these mechanisms (and the load factor of
:func:`qsgran.rigid.load_factor`) are upper-bound idealisations.
"""
import numpy as np


def approach_rates(problem, q):
    """Delta = G q per contact, shape (N_c, c): normal then tangential components."""
    return (problem.rigidity @ np.asarray(q, dtype=np.float64)).reshape(-1, problem.rows_per_contact)


def compatibility(problem, q):
    """Work of the load and the worst violation of the flow rule, relative to max |Delta|.

    Returns
    -------
    work : float
        F_ext . q.
    violation : float
        max_c max(0, mu |Delta_T| + Delta_N) / max_c |Delta_c| (0 for a compatible q).
    """
    delta = approach_rates(problem, q)
    dn = delta[:, 0]
    slip = np.linalg.norm(delta[:, 1:], axis=1) if problem.frictional else 0.0
    bad = np.maximum(problem.mu * slip + dn, 0.0) if problem.frictional else np.maximum(dn, 0.0)
    size = np.abs(delta if problem.frictional else dn).max(initial=0.0)
    return float(problem.load @ q), float(bad.max(initial=0.0) / size) if size > 0 else 0.0


def describe(problem, q, tol=1e-6):
    """One-line account of a mechanism: work, contacts opening and sliding."""
    delta = approach_rates(problem, q)
    size = np.abs(delta).max(initial=0.0)
    if size == 0:
        return f"work {problem.load @ q:.3g} with no contact moving (unrestrained degrees of freedom)"
    opening = -delta[:, 0] > tol * size
    sliding = np.linalg.norm(delta[:, 1:], axis=1) > tol * size if problem.frictional else np.zeros_like(opening)
    return (f"work F.q = {problem.load @ q:.3g}, {int(opening.sum())} of {len(delta)} contacts open, "
            f"{int((opening & sliding).sum())} of them slide (associated, dilatant flow)")
