"""Tangential contact with Coulomb friction (Cattaneo-Mindlin), one sphere of an identical pair.

The tangential mode-1 problem of :class:`.model.BodyModel` is solved on its
condensed surface system with a node-wise stick/slip active set (shared/methods.md
section 4.4): a stick node follows the rigid translation t = delta/2 of the contact
plane (S_i = t - s_i, D_i frozen, s_i its accumulated slip); a slip node carries
the x-force +-mu N_i, N_i the normal nodal force of the Hertz solution, and a free
D. A stick node whose reaction exceeds mu N_i starts slipping in the direction of
its reaction; a slip node whose slip increment opposes its friction force sticks
again. Normal and tangential problems uncouple for identical materials (Goodman
1962), so N_i is the frictionless Hertz solution. The Cerruti far field of the
current tangential force Q closes the system (Johnson 1985, sections 3.2, 7.2).
"""
from dataclasses import dataclass, replace

import numpy as np

from qsgran.errors import ConvergenceError


@dataclass(frozen=True)
class TangentialState:
    """Stick/slip state of the surface nodes and the last converged solution (model units).

    Attributes
    ----------
    contact, stick : ndarray of bool, shape (n,)
        Nodes with a positive normal force; those of them that stick.
    sign : ndarray, shape (n,)
        Direction (+1/-1) of the friction force of slipping nodes, 0 otherwise.
    slip, d_frozen : ndarray, shape (n,)
        Accumulated slip s_i (S_i = t - s_i when stuck) and the frozen D_i.
    u : ndarray
        Condensed surface solution [S_0..S_n-1, D of nodes with r > 0].
    t, force : float
        Half the tangential displacement of the pair, and the tangential force Q.
    coulomb_excess : float
        Largest |R_i|/(mu N_i) - 1 of "pinned" nodes: with P2 elements a mid-edge
        node can exceed mu N_i when stuck yet slip backwards when released (the
        nodal forces of quadratic elements are not monotone); such a node is kept
        stuck for the rest of the step and its excess is recorded here.
    """

    contact: np.ndarray
    stick: np.ndarray
    sign: np.ndarray
    slip: np.ndarray
    d_frozen: np.ndarray
    u: np.ndarray
    t: float = 0.0
    force: float = 0.0
    coulomb_excess: float = 0.0


def initial_state(model, normal_force):
    """Unloaded state: every contact node stuck, no slip."""
    n = len(model.r_nodes)
    contact = np.asarray(normal_force) > 0
    return TangentialState(contact, contact.copy(), np.zeros(n), np.zeros(n), np.zeros(n),
                           np.zeros(n + len(model.d_nodes)))


def update_contact(model, state, normal_force):
    """New normal contact set: entering nodes stick where they are, leaving nodes become free."""
    n = len(model.r_nodes)
    contact = np.asarray(normal_force) > 0
    entering = contact & ~state.contact
    slip, d_frozen = state.slip.copy(), state.d_frozen.copy()
    slip[entering] = state.t - state.u[:n][entering]
    d_now = np.zeros(n)
    d_now[model.d_nodes] = state.u[n:]
    d_frozen[entering] = d_now[entering]
    stick = (state.stick & contact) | entering
    sign = np.where(contact & ~stick, state.sign, 0.0)
    return replace(state, contact=contact, stick=stick, sign=sign, slip=slip, d_frozen=d_frozen)


def _fixed_values(model, state):
    """Fixed dofs F (stuck S and D), their t-coefficient e and offset u0; loaded dofs L."""
    n = len(model.r_nodes)
    stick_d = state.stick[model.d_nodes]
    fixed = np.concatenate([np.flatnonzero(state.stick), n + np.flatnonzero(stick_d)])
    e = np.concatenate([np.ones(state.stick.sum()), np.zeros(stick_d.sum())])
    u0 = np.concatenate([-state.slip[state.stick], state.d_frozen[model.d_nodes][stick_d]])
    loaded = np.setdiff1d(np.arange(n + len(model.d_nodes)), fixed)
    return fixed, e, u0, loaded


def _solve_linear(model, state, load, control, value):
    """Solve the condensed system for fixed stick/slip sets; ``control`` is "force" or "displacement"."""
    cond = model.tangential
    s, f = cond.schur, cond.far_column
    fixed, e, u0, loaded = _fixed_values(model, state)
    nl = len(loaded)
    m = np.zeros((nl + 2, nl + 2))
    rhs = np.zeros(nl + 2)
    s_lf = s[np.ix_(loaded, fixed)]
    m[:nl, :nl] = s[np.ix_(loaded, loaded)]
    m[:nl, nl] = s_lf @ e
    m[:nl, nl + 1] = f[loaded]
    rhs[:nl] = load[loaded] - s_lf @ u0
    m[nl, :nl] = e @ s[np.ix_(fixed, loaded)]
    m[nl, nl] = e @ s[np.ix_(fixed, fixed)] @ e
    m[nl, nl + 1] = e @ f[fixed] - 1.0
    rhs[nl] = -e @ s[np.ix_(fixed, fixed)] @ u0 - load[:len(model.r_nodes)][np.isin(
        np.arange(len(model.r_nodes)), loaded)].sum()
    m[nl + 1, nl + (0 if control == "displacement" else 1)] = 1.0
    rhs[nl + 1] = value
    x = np.linalg.solve(m, rhs)
    u = np.zeros(len(load))
    u[loaded] = x[:nl]
    u[fixed] = x[nl] * e + u0
    return u, float(x[nl]), float(x[nl + 1])


def solve_tangential(model, state, normal_force, mu, control, value, max_iter=200):
    """One quasi-static step to a prescribed tangential force or half-displacement t.

    Parameters
    ----------
    model : BodyModel
    state : TangentialState
        Converged state of the previous step (its contact set must match ``normal_force``).
    normal_force : ndarray, shape (n,)
        Normal nodal forces N_i of the current normal solution.
    mu : float
        Friction coefficient (``inf``: no slip).
    control : {"force", "displacement"}
    value : float
        Q, or t = delta/2 (model units).

    Returns
    -------
    TangentialState
    """
    n = len(model.r_nodes)
    limit = np.where(state.contact, mu * np.where(state.contact, normal_force, 1.0), 0.0)
    scale = max(limit.max() if np.isfinite(mu) else 0.0, 1e-300)
    trial, pinned = state, np.zeros(n, dtype=bool)
    for _ in range(max_iter):
        load = np.zeros(len(state.u))
        slipping = trial.contact & ~trial.stick
        load[:n][slipping] = trial.sign[slipping] * limit[slipping]
        u, t, force = _solve_linear(model, trial, load, control, value)
        reaction = model.tangential.reactions(u, force)[:n]
        over = trial.stick & ~pinned & (np.abs(reaction) > limit + 1e-10 * scale)
        back = slipping & (trial.sign * (t - u[:n] - state.slip) < -1e-12 * max(abs(t), 1e-300))
        if not over.any() and not back.any():
            excess = np.max(np.abs(reaction[pinned]) / limit[pinned] - 1.0, initial=0.0)
            return _accept(model, trial, u, t, force, excess)
        pinned |= back & (state.stick | (trial.sign != state.sign))
        stick = (trial.stick & ~over) | back
        sign = np.where(over, np.sign(reaction), np.where(back, 0.0, trial.sign))
        trial = replace(trial, stick=stick, sign=sign)
    raise ConvergenceError(f"mu: the stick/slip set did not settle in {max_iter} iterations")


def _accept(model, state, u, t, force, excess):
    n = len(model.r_nodes)
    slipping = state.contact & ~state.stick
    slip, d_frozen = state.slip.copy(), state.d_frozen.copy()
    slip[slipping] = t - u[:n][slipping]
    d_now = np.zeros(n)
    d_now[model.d_nodes] = u[n:]
    d_frozen[slipping] = d_now[slipping]
    return replace(state, slip=slip, d_frozen=d_frozen, u=u, t=t, force=force, coulomb_excess=float(excess))


def stick_radius_estimate(model, state, normal_force, mu, b):
    """Stick radius c from the stick/slip boundary, and the node bracket that contains it.

    The last stick node r_s has the reserve phi = 1 - |R_i|/(mu N_i); c is
    interpolated inside [r_s, r_next] with the Cattaneo-Mindlin form of the reserve,
    phi^2 = (c^2 - r^2)/(b^2 - r^2) (Johnson 1985, eq. 7.36), i.e.
    c^2 = r_s^2 + phi^2 (b^2 - r_s^2), clipped to the bracket.

    Returns
    -------
    c, (r_stick, r_slip) : float, tuple of float
    """
    n = len(model.r_nodes)
    stuck = np.flatnonzero(state.stick & state.contact)
    if len(stuck) == 0:
        return 0.0, (0.0, float(model.r_nodes[0]))
    k = stuck.max()
    r_s, r_next = float(model.r_nodes[k]), float(model.r_nodes[min(k + 1, n - 1)])
    reaction = model.tangential.reactions(state.u, state.force)[:n]
    phi = 1.0 - abs(reaction[k]) / (mu * normal_force[k]) if np.isfinite(mu) else 1.0
    c = np.sqrt(r_s ** 2 + phi ** 2 * max(b ** 2 - r_s ** 2, 0.0))
    return float(np.clip(c, r_s, r_next)), (r_s, r_next)


def drive_force(model, normal_force, mu, forces, state=None):
    """Force-controlled tangential path Q_k at constant normal load.

    Returns
    -------
    delta : ndarray
        Tangential displacement of the pair, delta = 2 t, at each Q_k.
    states : list of TangentialState
    """
    state = initial_state(model, normal_force) if state is None else state
    states = []
    for q in forces:
        state = solve_tangential(model, state, normal_force, mu, "force", float(q))
        states.append(state)
    return np.array([2.0 * s.t for s in states]), states


def no_slip_stiffness(model, normal_force):
    """K_T(0) of the pair, Q/delta with every contact node stuck (model units)."""
    delta, _ = drive_force(model, normal_force, np.inf, [1.0])
    return 1.0 / float(delta[0])


def hysteresis_loop(model, normal_force, mu, amplitude, steps=40):
    """Loading to Q*, unloading to -Q*, reloading to Q* (Mindlin-Deresiewicz cycle).

    Parameters
    ----------
    amplitude : float
        Q* = amplitude mu P, 0 < amplitude < 1, P = sum(N_i).
    steps : int
        Force increments per branch.

    Returns
    -------
    force, delta : ndarray
        The whole path, loading then unloading then reloading.
    dissipation : float
        Area of the closed loop, sum of trapezoids of Q d delta over unloading and reloading.
    """
    q_star = amplitude * mu * float(np.sum(normal_force))
    load = np.linspace(0.0, q_star, steps + 1)[1:]
    down = np.linspace(q_star, -q_star, 2 * steps + 1)[1:]
    forces = np.concatenate([load, down, -down])
    delta, _ = drive_force(model, normal_force, mu, forces)
    loop_q, loop_d = forces[steps - 1:], delta[steps - 1:]
    work = float(np.sum(0.5 * (loop_q[1:] + loop_q[:-1]) * np.diff(loop_d)))
    return forces, delta, work
