"""Accessors of a DEM state: packing, velocities, stress, kinetic energy, residuals, contacts (mixed into Simulation).

They return physics quantities, unpadded ((N, d) vectors; spins (N,) in 2D and
(N, 3) in 3D): the other rooms read the DEM through them, never through the
padded arrays of :mod:`qsgran.dem.state`.
"""
import numpy as np

from ..cell import Cell
from ..checks import as_array
from ..contacts import Contacts, Forces
from ..errors import InputError
from ..packing import Packing
from .equilibrium import residuals


class Observers:
    """Views of a :class:`qsgran.dem.Simulation` state (``self.state``, a :class:`qsgran.dem.state.DemState`)."""

    @property
    def packing(self):
        """Current positions (Cartesian, x = H s) and cell as a :class:`Packing`."""
        d, state = self.d, self.state
        H = state.H[:d, :d]
        return Packing(state.grains.s[:, :d] @ H.T, state.grains.radii, Cell(H.copy()))

    @property
    def step(self):
        """Steps integrated since the start."""
        return self.state.step

    @property
    def time(self):
        """Time integrated since the start (reduced units)."""
        return self.state.time

    @property
    def n_contacts(self):
        """Contacts (pairs and wall) of the last force evaluation."""
        return int(self.state.n_contacts)

    @property
    def evaluated_pairs(self):
        """Pairs in the list evaluated at every step (within the pair skin; contacts or not)."""
        return len(self.state.pairs.i)

    @property
    def masses(self):
        """(N,) grain masses (a unit-diameter grain has mass 1; frozen grains included)."""
        return self._derived()[0].copy()

    @property
    def frozen(self):
        """(N,) bool: the grains held fixed (infinite mass)."""
        return self.state.grains.frozen.copy()

    def _vectors(self, name):
        return getattr(self.state.grains, name)[:, :self.d].copy()

    def _set_vectors(self, name, values):
        rows = getattr(self.state.grains, name)
        rows[:, :self.d] = as_array(values, name, shape=(len(rows), self.d))

    @property
    def velocities(self):
        """(N, d) fluctuating velocities v about the affine field (x_dot = v + L x); settable."""
        return self._vectors("v")

    @velocities.setter
    def velocities(self, v):
        self._set_vectors("v", v)

    @property
    def spins(self):
        """Angular velocities omega: (N,) about z in 2D, (N, 3) in 3D; settable."""
        w = self.state.grains.w
        return w[:, 2].copy() if self.d == 2 else w.copy()

    @spins.setter
    def spins(self, w):
        if self.d == 2:
            self.state.grains.w[:, 2] = as_array(w, "spins", shape=(self.state.n,))
        else:
            self.state.grains.w[:] = as_array(w, "spins", shape=(self.state.n, 3))

    @property
    def forces(self):
        """(N, d) net contact force on each grain at the last evaluation (body forces excluded)."""
        return self._vectors("force")

    @property
    def body_forces(self):
        """(N, d) external body forces (gravity, :attr:`gravity`, or set directly); settable."""
        return self._vectors("body")

    @body_forces.setter
    def body_forces(self, f):
        self._set_vectors("body", f)

    @property
    def strain_rate(self):
        """(d, d) strain rate e_dot of the cell (compression positive; H_dot = -e_dot H)."""
        return self.state.edot[:self.d, :self.d].copy()

    @property
    def is_dense(self):
        """True once the pressure averaged over the control's gas time has reached its gas threshold."""
        return self.state.dense == 1.0

    @is_dense.setter
    def is_dense(self, dense):
        """Declare the packing dense (the servo then uses the jammed cap on I), or a gas again (the pressure
        average then restarts from 0)."""
        self.state.dense = 1.0 if dense else 0.0
        if not dense:
            self.state.p_avg = 0.0

    @property
    def averaged_pressure(self):
        """The pressure averaged over the control's gas time (the servo's moving average)."""
        return float(self.state.p_avg)

    @property
    def solid_fraction(self):
        """Solid fraction Phi."""
        return self.packing.solid_fraction

    @property
    def stress(self):
        """Love-Weber stress sigma = (1/V) sum f (x) r (d, d), compression positive."""
        d = self.d
        return self.state.stress_sum[:d, :d] / np.linalg.det(self.state.H[:d, :d])

    @property
    def pressure(self):
        """Mean stress tr(sigma)/d."""
        return float(np.trace(self.stress)) / self.d

    def deform(self, F):
        """Deform the cell affinely, H <- F H, the grains following (their fractional positions kept).

        Parameters
        ----------
        F : (d, d) array_like
            Deformation gradient, det F > 0 (e.g. lambda 1 for a dilation by lambda).
        """
        F = as_array(F, "F", shape=(self.d, self.d))
        if not np.linalg.det(F) > 0:
            raise InputError(f"F: the deformation gradient must have det F > 0, got {np.linalg.det(F):.3g}")
        H = self.state.H
        H[:self.d, :self.d] = F @ H[:self.d, :self.d]

    def kinetic_energy(self, min_contacts=0):
        """Translational plus rotational kinetic energy of the fluctuating motion.

        Parameters
        ----------
        min_contacts : int
            Count only grains with at least this many force-carrying contacts.
        """
        mass, moment = self._derived()[:2]
        grains = self.state.grains
        per_grain = mass * np.sum(grains.v ** 2, axis=1) + moment * np.sum(grains.w ** 2, axis=1)
        if min_contacts > 0:
            per_grain = per_grain[self._degree() >= min_contacts]
        return 0.5 * float(np.sum(per_grain))

    def _degree(self):
        """Number of force-carrying contacts (F_N != 0) of each grain, the wall's included."""
        pairs, wall = self.state.pairs, self.state.wall
        touching, on_wall = pairs.fn != 0, wall.fn != 0
        return np.bincount(np.concatenate([pairs.i[touching], pairs.j[touching], wall.i[on_wall]]),
                           minlength=self.state.n)

    def quench_zero_modes(self, min_contacts=None):
        """Zero the velocity and spin of every grain with fewer than ``min_contacts`` (default d)
        force-carrying contacts.

        Such a grain moves in a zero mode of the contact network: a rattler (0 or 1 contact) in its
        cage, and in 3D a two-contact sphere rotating about the line through its two contact points,
        a motion (rotation and the translation it entails) that neither contact resists: one mechanism
        per 2-coordinated sphere (J.-N. Roux's lecture, the bound z* >= 4 - 2 x2 / (3 (1 - x0)) it
        gives; Agnolin & Roux, PRE 76, 061302, 2007). No dissipation acts on that motion
        but collisions, so a tight kinetic criterion waits for it indefinitely (state D at N = 4000:
        the pivots of 89 two-contact spheres held the kinetic residual at 2.6e-14 P a^3 per grain, the
        rattlers' collisions the force residual at 2e-7 <F_N>). The forces are unchanged by the quench,
        so an equilibrium of the network stays one.

        Parameters
        ----------
        min_contacts : int, optional
            2 stops the rattlers only; d (default) also the 2-contact spheres in 3D, whose translation
            is coupled to their neighbours' while the network is still moving.

        Returns
        -------
        int
            The number of grains quenched.
        """
        loose = self._degree() < (self.d if min_contacts is None else min_contacts)
        loose &= ~self.state.grains.frozen
        self.state.grains.v[loose] = 0.0
        self.state.grains.w[loose] = 0.0
        return int(np.count_nonzero(loose))

    def quench_stalled(self):
        """The quench of ``Stepwise(quench=True)``, after a failed test of the criterion: the rattlers are
        stopped, and the 2-contact spheres too (:meth:`quench_zero_modes`, ``min_contacts`` = d) once the
        forces, torques and stress meet the criterion, so that only their pivots' kinetic energy is left;
        stopped earlier, their coupling to the moving network slows its relaxation (64 spheres of state
        D, mu = 1e9: 17,400 steps against 6,800 unquenched for dq = 1e-3 P). Returns the grains quenched."""
        res, criterion = self.residuals(), self.criterion
        static = res.force < criterion.force and res.torque < criterion.torque and res.stress < criterion.stress
        return self.quench_zero_modes(None if static else 2)

    def residuals(self):
        """Equilibrium residuals (:func:`qsgran.dem.equilibrium.residuals`) of the mobile grains."""
        grains = self.state.grains
        mobile = ~grains.frozen
        spin = grains.torque[mobile, 2:] if self.d == 2 else grains.torque[mobile]
        fn = np.concatenate([self.state.pairs.fn, self.state.wall.fn])
        return residuals(grains.force[mobile, :self.d] + grains.body[mobile, :self.d], spin, fn,
                         self.kinetic_energy(2), self.stress, self.control, 2.0 * float(grains.radii.mean()))

    def _carrying(self, fn, gap):
        """Pairs that carry force: F_N != 0 (adhesive contacts may pull, F_N < 0); with adhesion every pair
        in contact (gap < 0) is kept, including one whose elastic push exactly balances the adhesion (F_N = 0)."""
        touching = fn != 0
        adhesion = getattr(self.law, "adhesion", None)
        if adhesion is not None and adhesion.f0 > 0:
            touching |= gap < 0
        return touching

    def wall_forces(self):
        """Contacts with the wall: dict of ``grain`` (k,), ``fn`` (k,), ``ft`` (k, d) (force on the grain by the wall
        is -fn n - ft with n = -e_{d-1}, i.e. fn pushes the grain up)."""
        wall, radii = self.state.wall, self.state.grains.radii
        height = 0.0 if self.wall is None else self.wall.height
        touching = self._carrying(wall.fn, wall.xprev[:, self.d - 1] - height - radii[wall.i])
        return {"grain": wall.i[touching].copy(), "fn": wall.fn[touching].copy(),
                "ft": wall.ft_total[touching, :self.d].copy()}

    def contacts_and_forces(self):
        """Force-carrying pairs (:meth:`_carrying`) as :class:`Contacts` and :class:`Forces`."""
        d, pairs, radii = self.d, self.state.pairs, self.state.grains.radii
        touching = self._carrying(pairs.fn, np.linalg.norm(pairs.branch, axis=1) - radii[pairs.i] - radii[pairs.j])
        ij = np.stack([pairs.i[touching], pairs.j[touching]], axis=1)
        image = np.rint(pairs.image[touching, :d]).astype(np.int64)
        branch = pairs.branch[touching, :d].copy()
        length = np.linalg.norm(branch, axis=1)
        contacts = Contacts(ij, image, branch, branch / length[:, None],
                            radii[ij[:, 0]] + radii[ij[:, 1]] - length)
        return contacts, Forces(pairs.fn[touching], pairs.ft_total[touching, :d])
