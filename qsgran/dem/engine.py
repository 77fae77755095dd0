"""The DEM simulation: state, runs with a step budget, checkpoints and progress.

A :class:`Simulation` owns the mutable state (fractional positions, velocities,
spins, forces, the pair list with its spring history, the cell and its strain
rate, the step counter). Its arrays are padded to three components (see
:mod:`qsgran.dem.kernels`). :meth:`Simulation.state_dict` is the ``/dem`` group of a
checkpoint, from which :meth:`Simulation.from_record` resumes the same trajectory
bit for bit.
"""
import sys
import time

import numpy as np

from .. import io
from ..contacts import Contacts, Forces
from ..errors import ConvergenceError, InputError
from ..laws import from_dict as law_from_dict
from ..packing import Packing
from ..cell import Cell
from .control import CellControl, servo_rate
from .equilibrium import Criterion, residuals
from .integrator import advance
from .kernels import law_vector, pair_forces
from .neighbours import build_pairs, carry_history

STATE_ARRAYS = ("s", "H", "radii", "v", "w", "force", "torque", "body", "s_ref", "H_ref", "edot",
                "stress_sum", "pi", "pj", "image", "rprev", "ft", "ktp", "fn", "ft_total")


def _pad(a, width=3):
    out = np.zeros((len(a), width))
    out[:, :a.shape[1]] = a
    return out


class Simulation:
    """Explicit DEM of spheres (d = 3) or disks (d = 2) in a periodic cell.

    Parameters
    ----------
    packing : Packing
        Initial positions, radii and cell.
    law : ContactLaw
        Contact law in reduced units (:meth:`qsgran.params.Params.contact_law`).
    control : CellControl, optional
        Cell control (default: fixed cell).
    skin : float
        Verlet skin delta_s (default 0.15 mean diameters).
    dt_fraction : float
        dt = dt_fraction sqrt(m*_min / K_N) at the stiffest contact (default 0.1).
    force_scale : float
        Largest contact force expected, in units of P a^(d-1): it sets the
        Hertz K_N of the initial time step (default 5).
    criterion : Criterion
        Equilibrium thresholds.
    """

    def __init__(self, packing, law, control=None, skin=0.15, dt_fraction=0.1, force_scale=5.0,
                 criterion=None):
        if not isinstance(packing, Packing):
            raise InputError("packing: expected a qsgran.Packing")
        d = packing.d
        self.d, self.law, self.skin, self.dt_fraction = d, law, float(skin), float(dt_fraction)
        self.control = CellControl.fixed(d) if control is None else control
        self.criterion = Criterion() if criterion is None else criterion
        H = np.eye(3)
        H[:d, :d] = packing.cell.H
        n = packing.n
        self.a = {"s": _pad(packing.cell.fractional(packing.x)), "H": H, "radii": packing.radii.copy(),
                  "v": np.zeros((n, 3)), "w": np.zeros((n, 3)), "force": np.zeros((n, 3)),
                  "torque": np.zeros((n, 3)), "body": np.zeros((n, 3)), "edot": np.zeros((3, 3)),
                  "stress_sum": np.zeros((3, 3))}
        self.step, self.time, self.dense, self.p_avg = 0, 0.0, 0.0, 0.0
        self.n_contacts, self.kn_max, self.bulk_sum = 0, 0.0, 0.0
        self._inertia = None
        self.dt = self._time_step(self._derived()[0], force_scale)
        self._rebuild(fresh=True)
        self.settle()

    # ----------------------------------------------------------------- set-up
    @property
    def control(self):
        """The cell control; setting it recomputes the strain rate of the next step."""
        return self._control

    @control.setter
    def control(self, value):
        if not isinstance(value, CellControl) or value.d != self.d:
            raise InputError(f"control: expected a CellControl for d = {self.d}")
        self._control = value
        if hasattr(self, "a"):
            a = self.a
            stressed, target, rate = value.padded()
            cap, cap_gas = value.caps()
            servo_rate(a["stress_sum"], float(np.linalg.det(a["H"])), self.bulk_sum, float(self._derived()[0].sum()),
                       self.d, stressed, target, rate, value.pressure, cap if self.dense == 1.0 else cap_gas,
                       self.dense == 0.0, value.servo_periods, value.coupled, a["edot"])

    def _time_step(self, mass, force_scale):
        """dt from the stiffest expected contact, K_N = (1/2)(3a*)^(1/3) E~^(2/3) F^(1/3) for Hertz (seed)."""
        if self.law.normal.name == "hertz":
            a_star = 2.0 * self.a["radii"].max()
            force = force_scale * self.control.pressure * (2.0 * self.a["radii"].mean()) ** (self.d - 1)
            kn = 0.5 * (3.0 * a_star) ** (1 / 3) * self.law.normal.e_tilde ** (2 / 3) * force ** (1 / 3)
        else:
            kn = self.law.normal.kn
        return self.dt_fraction * float(np.sqrt(0.5 * mass.min() / kn))

    def _derived(self):
        """Masses and moments of inertia (reduced density: a unit-diameter grain has mass 1)."""
        if getattr(self, "_inertia", None) is None:
            radii = self.a["radii"]
            packing = Packing(np.zeros((len(radii), self.d)), radii, Cell(np.eye(self.d)))
            self._inertia = packing.masses(), packing.moments_of_inertia()
        return self._inertia

    def _rebuild(self, fresh=False):
        a = self.a
        a["s"] = a["s"] - np.floor(a["s"])  # wrapped: the image shifts refer to s in [0, 1)
        pi, pj, image, branch = build_pairs(a["s"], a["H"], a["radii"], self.skin, self.d)
        n = len(a["radii"])
        keys = pi * n + pj
        m = len(pi)
        new = [branch, np.zeros((m, 3)), np.zeros(m)]
        if not fresh:
            new = carry_history(a["pi"] * n + a["pj"], keys, [a["rprev"], a["ft"], a["ktp"]], new)
        a.update(pi=pi, pj=pj, image=image, rprev=new[0], ft=new[1], ktp=new[2], fn=np.zeros(m),
                 ft_total=np.zeros((m, 3)), s_ref=a["s"].copy(), H_ref=a["H"].copy())

    def settle(self):
        """Evaluate the forces at the current positions without moving (no spring increment)."""
        a = self.a
        mass, _ = self._derived()
        x = a["s"] @ a["H"].T
        out = pair_forces(x, a["H"], a["radii"], mass, a["pi"], a["pj"], a["image"], a["rprev"], a["ft"], a["ktp"],
                          np.zeros_like(x), self.dt, law_vector(self.law), a["force"], a["torque"], a["fn"],
                          a["ft_total"], a["stress_sum"])
        self.n_contacts, self.kn_max, self.bulk_sum = out

    # ------------------------------------------------------------------ runs
    def _advance(self, nsteps):
        a = self.a
        mass, moment = self._derived()
        x = np.zeros_like(a["s"])
        grains = (a["s"], a["v"], a["w"], a["force"], a["torque"], a["radii"], mass, moment, a["s_ref"], x,
                  np.zeros_like(a["s"]))
        pairs = (a["pi"], a["pj"], a["image"], a["rprev"], a["ft"], a["ktp"], a["fn"], a["ft_total"])
        stressed, target, rate = self.control.padded()
        cap, cap_gas = self.control.caps()
        scalars = (self.control.pressure, cap, cap_gas, self.control.pressure_gas, self.control.servo_periods,
                   self.control.gas_time, 1.0 if self.control.coupled else 0.0)
        out = np.array([0.0, 0.0, 0.0, self.dense, self.p_avg])
        done, rebuild = advance(grains, pairs, (a["H"], a["H_ref"], a["edot"], a["stress_sum"]),
                                (stressed, target, rate, scalars), law_vector(self.law), a["body"], self.dt,
                                nsteps, self.skin, a["radii"].max(), self.d, out)
        self.step += done
        self.time += done * self.dt
        if done == 0:
            return 0, False
        self.n_contacts, self.kn_max, self.bulk_sum, self.dense, self.p_avg = int(out[0]), *out[1:]
        return done, rebuild

    def _adapt_time_step(self):
        """Shorten dt if a contact became stiffer than the initial estimate (at list rebuilds only,
        so that the trajectory does not depend on how a run is split)."""
        if self.kn_max > 0:
            mass, _ = self._derived()
            self.dt = min(self.dt, self.dt_fraction * float(np.sqrt(0.5 * mass.min() / self.kn_max)))

    def run(self, steps, until_equilibrium=False, check_every=200, checkpoint=None, checkpoint_every=None,
            progress=False, attrs=None):
        """Advance ``steps`` steps, or until equilibrium within that budget.

        Parameters
        ----------
        steps : int
            Step budget.
        until_equilibrium : bool
            Stop as soon as the criterion is met (checked every ``check_every``
            steps, once the packing is dense); raise if the budget runs out.
        checkpoint : path, optional
            File written every ``checkpoint_every`` steps and at the end.
        progress : bool
            Print a progress line on stderr at each check.
        attrs : dict, optional
            Root attributes written with the checkpoints.

        Returns
        -------
        dict
            steps done, wall time, pair and contact updates, equilibrium flag and residuals.

        Raises
        ------
        ConvergenceError
            If ``until_equilibrium`` and the budget is exhausted (the last
            checkpoint is kept and named in the message).
        """
        steps = int(steps)
        if steps < 0:
            raise InputError(f"steps: must be >= 0, got {steps}")
        self._advance(0)  # loads the compiled kernels before the clock starts
        start, wall, pair_updates, contact_updates = self.step, time.perf_counter(), 0, 0
        next_check = check_every - self.step % check_every  # checks at multiples of check_every
        next_save = self.step + checkpoint_every if checkpoint_every else None
        met = False
        while self.step - start < steps:
            chunk = min(steps - (self.step - start), next_check)
            if next_save is not None:
                chunk = min(chunk, next_save - self.step)
            done, rebuild = self._advance(chunk)
            pair_updates += done * len(self.a["pi"])
            contact_updates += done * self.n_contacts
            next_check -= done
            if rebuild:
                self._rebuild()
                self._adapt_time_step()
            if next_save is not None and self.step >= next_save:
                self.save(checkpoint, attrs)
                next_save += checkpoint_every
            if next_check <= 0:
                next_check = check_every
                res = self.residuals()
                met = self.dense == 1.0 and res.met(self.criterion)
                if progress:
                    self._progress(res, start, steps, wall)
                if met and until_equilibrium:
                    break
        elapsed = time.perf_counter() - wall
        res = self.residuals()
        met = met or (self.dense == 1.0 and res.met(self.criterion))
        if checkpoint is not None:
            self.save(checkpoint, attrs)
        report = {"steps": self.step - start, "wall_time": elapsed, "pair_updates": pair_updates,
                  "contact_updates": contact_updates, "equilibrium": met, **res.to_dict()}
        if until_equilibrium and not met:
            where = f"; last checkpoint {checkpoint}" if checkpoint is not None else ""
            raise ConvergenceError(
                f"steps: no equilibrium after {report['steps']} steps (step {self.step}, Phi = {self.solid_fraction:.4f}, "
                f"residuals force {res.force:.2e}, torque {res.torque:.2e}, stress {res.stress:.2e}, "
                f"kinetic {res.kinetic:.2e} against {self.criterion}){where}; raise the step budget")
        return report

    def _progress(self, res, start, steps, wall, every=5.0):
        """One line on stderr, at most every ``every`` seconds."""
        now = time.perf_counter()
        if now - getattr(self, "_printed", 0.0) < every:
            return
        self._printed = now
        done = self.step - start
        rate = done / max(time.perf_counter() - wall, 1e-9)
        left = (steps - done) / rate if rate > 0 else float("inf")
        p = self.pressure
        inertia = float(np.max(np.abs(np.diag(self.a["edot"])))) / np.sqrt(self.control.pressure)
        print(f"step {self.step:9d}  Phi {self.solid_fraction:.4f}  P/P_target {p / self.control.pressure:9.6f}  "
              f"z {2 * self.n_contacts / len(self.a['radii']):.3f}  I {inertia:.1e}  unbalanced {res.force:.1e}  "
              f"time left <= {left:.0f} s", file=sys.stderr, flush=True)

    # --------------------------------------------------------------- observers
    @property
    def packing(self):
        """Current positions (Cartesian, x = H s) and cell as a :class:`Packing`."""
        d = self.d
        H = self.a["H"][:d, :d]
        return Packing(self.a["s"][:, :d] @ H.T, self.a["radii"], Cell(H.copy()))

    @property
    def solid_fraction(self):
        """Solid fraction Phi."""
        return self.packing.solid_fraction

    @property
    def stress(self):
        """Love-Weber stress sigma = (1/V) sum f (x) r (d, d), compression positive."""
        d = self.d
        return self.a["stress_sum"][:d, :d] / np.linalg.det(self.a["H"][:d, :d])

    @property
    def pressure(self):
        """Mean stress tr(sigma)/d."""
        return float(np.trace(self.stress)) / self.d

    def kinetic_energy(self, min_contacts=0):
        """Translational plus rotational kinetic energy of the fluctuating motion.

        Parameters
        ----------
        min_contacts : int
            Count only grains with at least this many force-carrying contacts.
        """
        mass, moment = self._derived()
        a = self.a
        per_grain = mass * np.sum(a["v"] ** 2, axis=1) + moment * np.sum(a["w"] ** 2, axis=1)
        if min_contacts > 0:
            touching = a["fn"] > 0
            degree = np.bincount(np.concatenate([a["pi"][touching], a["pj"][touching]]), minlength=len(mass))
            per_grain = per_grain[degree >= min_contacts]
        return 0.5 * float(np.sum(per_grain))

    def residuals(self):
        """Equilibrium residuals (:func:`qsgran.dem.equilibrium.residuals`)."""
        a = self.a
        spin = a["torque"][:, 2:] if self.d == 2 else a["torque"]
        return residuals(a["force"][:, :self.d] + a["body"][:, :self.d], spin, a["fn"], self.kinetic_energy(2),
                         self.stress, self.control, 2.0 * float(a["radii"].mean()))

    def contacts_and_forces(self):
        """Force-carrying pairs (h > 0) as :class:`Contacts` and :class:`Forces`."""
        d, a = self.d, self.a
        touching = a["fn"] > 0
        ij = np.stack([a["pi"][touching], a["pj"][touching]], axis=1)
        image = np.rint(a["image"][touching, :d]).astype(np.int64)
        branch = a["rprev"][touching, :d].copy()
        length = np.linalg.norm(branch, axis=1)
        radii = a["radii"]
        contacts = Contacts(ij, image, branch, branch / length[:, None],
                            radii[ij[:, 0]] + radii[ij[:, 1]] - length)
        return contacts, Forces(a["fn"][touching], a["ft_total"][touching, :d])

    # ----------------------------------------------------------- persistence
    def state_dict(self):
        """The ``/dem`` group: every array and scalar needed to resume."""
        attrs = {"step": self.step, "time": self.time, "dt": self.dt, "dense": self.dense, "p_avg": self.p_avg,
                 "d": self.d,
                 "skin": self.skin, "dt_fraction": self.dt_fraction, "n_contacts": self.n_contacts,
                 "kn_max": self.kn_max, "bulk_sum": self.bulk_sum, "law": self.law.to_dict(),
                 "control": self.control.to_dict(), **self.criterion.to_dict()}
        return {**{k: self.a[k] for k in STATE_ARRAYS}, "attrs": attrs}

    def save(self, path, attrs=None):
        """Write packing, contacts, forces and the DEM state (atomic)."""
        contacts, forces = self.contacts_and_forces()
        extra = {"law": self.law.to_dict(), **self.criterion.to_dict(), **self.residuals().to_dict(),
                 "pressure": self.pressure, "dem_step": self.step}
        io.save(path, self.packing, contacts, forces, dem=self.state_dict(), attrs={**extra, **(attrs or {})})

    @classmethod
    def from_record(cls, record):
        """Resume from a :class:`qsgran.io.Record` holding a ``/dem`` group."""
        if record.dem is None:
            raise InputError("file: holds no DEM state (/dem group); prepare it with `qsgran prepare`")
        dem, at = record.dem, record.dem["attrs"]
        law = law_from_dict(at["law"])
        criterion = Criterion(**{k: float(at[f"equilibrium.{k}"]) for k in ("force", "torque", "stress", "kinetic")})
        self = cls.__new__(cls)
        self._inertia = None
        self.d, self.law, self.skin, self.dt_fraction = int(at["d"]), law, float(at["skin"]), float(at["dt_fraction"])
        self.control, self.criterion = CellControl.from_dict(at["control"]), criterion
        self.a = {k: np.array(dem[k]) for k in STATE_ARRAYS}
        self.step, self.time, self.dt = int(at["step"]), float(at["time"]), float(at["dt"])
        self.dense, self.p_avg = float(at["dense"]), float(at["p_avg"])
        self.n_contacts, self.kn_max, self.bulk_sum = int(at["n_contacts"]), float(at["kn_max"]), float(at["bulk_sum"])
        return self
