"""Running a loading path on a DEM simulation: legs, records, checkpoints and resume.

The driver advances the :class:`qsgran.dem.Simulation` leg after leg
(:mod:`qsgran.procedures.loading.paths`). A strain leg is advanced in runs that end
at multiples of :data:`CHUNK` steps or at the step where eps_a reaches the next
record (n = ceil(remaining strain / (|e_dot| dt)) steps, repeated until it is
reached); an equilibrium leg tests the criterion at multiples of :data:`CHECK`
steps (as :meth:`Simulation.run` does). The runs are thus planned from the state
alone, and a run resumed from a checkpoint (written at the end of any run, every
``checkpoint_every`` steps, and at the end of each leg) continues the same
trajectory bit for bit: the DEM itself does not depend on how a run is split
(:mod:`qsgran.dem.engine`). Record 0 is the starting state.

The checkpoint is the load file itself (:mod:`qsgran.io.curve`): its root
attributes ``load.*`` name the leg in progress, whether its control is already in
force, the next record's strain and the leg's first step.
"""
import math
import sys
import time
from dataclasses import replace

import numpy as np

from ... import io
from ...errors import ConvergenceError, InputError
from ...io.curve import StoredState, read_curve, write_load_file
from ...io.resume import check_resume
from ...dem.engine import Simulation
from .measure import SCALARS, TENSORS, hencky_strain, record_row, stress_mismatch
from .paths import EquilibriumLeg

CHUNK = 1000  # strain legs end their runs at multiples of this step number
CHECK = 200  # equilibrium legs test the criterion at multiples of this step number
INTEGRAL_GAIN = 0.5  # fraction of the mismatch added to the servo's reference at each integral update
PROGRESS_EVERY = 5.0  # seconds between progress lines


class Stopped(Exception):
    """Raised inside a run when the requested number of records exists (``until``)."""


class PathRun:
    """A loading path in progress on a simulation (use :func:`run_path`)."""

    def __init__(self, sim, path, steps, output=None, checkpoint_every=None, progress=False, states_every=1,
                 attrs=None, pressure=None, until=None):
        self.sim, self.path, self.steps, self.output = sim, path, int(steps), output
        self.checkpoint_every, self.progress, self.states_every = checkpoint_every, progress, int(states_every)
        self.pressure = float(sim.control.pressure if pressure is None else pressure)
        self.until, self.previous = until, None
        self.legs = path.legs(self.pressure, sim.d)
        self.axis = int(getattr(path, "axis", -1)) % sim.d
        self.attrs = dict(attrs or {})
        self.H0, self.curve, self.pending = sim.packing.cell.H.copy(), {k: [] for k in SCALARS + TENSORS}, {}
        self.leg, self.started, self.target, self.leg_step = 0, False, np.nan, sim.step
        self.last_save, self.printed, self.wall = sim.step, 0.0, time.perf_counter()
        self.totals = {"steps": 0, "pair_updates": 0, "contact_updates": 0}

    # ------------------------------------------------------------ the file
    def run_attrs(self):
        """Root attributes of the load file: the path, its progress and the source's description."""
        return {**self.attrs, "load.path": self.path.to_dict(), "load.states_every": self.states_every,
                "load.pressure": self.pressure, "load.axis": self.axis, "load.H0": self.H0.tolist(),
                "load.leg": self.leg, "load.started": self.started, "load.target": self.target,
                "load.leg_step": self.leg_step, "load.records": len(self.curve["step"]),
                "load.finished": self.leg >= len(self.legs)}

    def save(self):
        """Write the load file (root state, curve, new records); a no-op without an output."""
        if self.output is None:
            return
        curve = {k: np.asarray(v, dtype=bool if k in ("equilibrium", "stored") else float)
                 for k, v in self.curve.items()}
        write_load_file(self.output, self.sim, self.run_attrs(), curve, self.pending,
                        previous=self.previous or self.output)
        self.pending, self.last_save, self.previous = {}, self.sim.step, None

    def resume_from(self, attrs, curve, path):
        """Take over the progress recorded in the checkpoint ``path`` (root attributes and curve; its stored
        records are copied into the output at the first save)."""
        self.previous = path
        self.H0 = np.asarray(attrs["load.H0"], dtype=float)
        self.leg, self.started = int(attrs["load.leg"]), bool(attrs["load.started"])
        self.target, self.leg_step = float(attrs["load.target"]), int(attrs["load.leg_step"])
        self.curve = {k: list(curve[k]) for k in SCALARS + TENSORS}
        self.last_save = self.sim.step

    # ------------------------------------------------------------ records
    def record(self, equilibrium, moduli=False):
        """Append a row to the curve; keep the state if it is a chosen record."""
        row = record_row(self.sim, self.H0, self.axis, equilibrium, self.reference(), moduli=moduli)
        k = len(self.curve["step"])
        row["stored"] = k % self.states_every == 0
        for key in SCALARS + TENSORS:
            self.curve[key].append(row[key])
        if row["stored"]:
            self.pending[k] = StoredState(self.sim, {"load.record": k})
        return row

    def reference(self):
        """The control whose targets the path imposes (the servo's own reference carries the integral offset)."""
        return self.legs[self.leg].control if self.started else self.sim.control

    def store_last(self):
        """Make sure the last record's state is stored (it is the state the path ends in)."""
        k = len(self.curve["step"]) - 1
        if not self.curve["stored"][k]:
            self.curve["stored"][k] = True
            self.pending[k] = StoredState(self.sim, {"load.record": k})

    # ------------------------------------------------------------ advancing
    def advance(self, n):
        """Run n steps; check the leg's budget, checkpoint when due, print progress."""
        report = self.sim.run(n)
        for key in self.totals:
            self.totals[key] += report[key]
        if self.sim.step - self.leg_step > self.steps:
            self.save()
            where = f"; last checkpoint {self.output}, resume it with a larger --steps" if self.output else ""
            raise ConvergenceError(f"steps: leg {self.leg + 1} of the {self.path.kind} path not finished after "
                                   f"{self.steps} steps (step {self.sim.step}, residuals force "
                                   f"{report['residual.force']:.2e}, stress {report['residual.stress']:.2e}){where}")
        if self.checkpoint_every and self.sim.step - self.last_save >= self.checkpoint_every:
            self.save()
        self.report_progress()
        return report

    def eps_a(self):
        """Axial Hencky strain of the cell since the start of the path."""
        return float(hencky_strain(self.sim.packing.cell.H, self.H0)[self.axis, self.axis])

    def next_target(self, leg, eps):
        """The strain of the next record: one spacing on, not beyond a strain end."""
        sense = 1.0 if leg.rate > 0 else -1.0
        target = eps + sense * leg.spacing
        if leg.end.quantity == "eps_a" and sense * (target - leg.end.bound) > 0:
            target = leg.end.bound
        return target

    def strain_leg(self, leg):
        """Impose the axial rate; record every spacing of eps_a until the leg's end."""
        if not self.started:
            self.sim.control, self.started, self.leg_step = leg.control, True, self.sim.step
            self.target = self.next_target(leg, self.eps_a())
        sense, speed = math.copysign(1.0, leg.rate), abs(leg.rate)
        while True:
            remaining = sense * (self.target - self.eps_a())
            if remaining <= 1e-9 * leg.spacing:
                row = self.record(equilibrium=False)
                if leg.end.reached(row):
                    return
                self.target = self.next_target(leg, row["eps_a"])
                self.stop_if_due()
                continue
            n = max(1, math.ceil(remaining / (speed * self.sim.dt)))
            self.advance(min(n, CHUNK - self.sim.step % CHUNK))
            if self.sim.step % CHUNK == 0:
                self.integrate(leg)

    def integrate(self, leg):
        """Integral action on the stress-controlled components of a strain leg: the servo's reference moves by
        :data:`INTEGRAL_GAIN` times the mismatch sigma_target - sigma, every :data:`CHUNK` steps.

        A proportional servo following a steady strain rate e_dot lags by sigma_lag = e_dot P / g
        (:mod:`qsgran.dem.control`: 0.3 P measured on 100 disks at I = 1e-3, n_c = 1); the reference offset
        removes that steady lag. Components whose strain rate is at the cap are left out (the integrator would
        wind up while the servo saturates, e.g. when a small sample at its peak deviator flows in a shear
        mode). The offset is stored with the control (the checkpoint resumes it).
        """
        control = self.sim.control
        # anti-windup: a component whose strain rate is at the cap is not integrated
        free = leg.control.stressed & (np.abs(self.sim.strain_rate) < (1.0 - 1e-9) * control.caps()[0])
        if not np.any(free):
            return
        stress = 0.5 * (self.sim.stress + self.sim.stress.T)
        target = control.target + INTEGRAL_GAIN * np.where(free, leg.control.target - stress, 0.0)
        self.sim.control = replace(control, target=target)

    def equilibrium_leg(self, leg, moduli):
        """Set the stress target and run to the equilibrium criterion; one record."""
        if not self.started:
            self.sim.control, self.started, self.leg_step = leg.control, True, self.sim.step
        while not self.advance(CHECK - self.sim.step % CHECK)["equilibrium"]:
            if self.path.quench:
                self.sim.quench_stalled()
        self.record(equilibrium=True, moduli=moduli)

    def stop_if_due(self):
        """Save and stop once ``until`` records exist."""
        if self.until is not None and len(self.curve["step"]) >= self.until:
            self.save()
            raise Stopped

    def run(self):
        """Run the remaining legs (or stop once ``until`` records exist); returns the run's totals."""
        if not self.curve["step"]:
            self.record(equilibrium=self.sim.is_dense and self.sim.residuals().met(self.sim.criterion),
                        moduli=self.path.kind == "cycle")
        try:
            self.stop_if_due()
            while self.leg < len(self.legs):
                leg = self.legs[self.leg]
                if isinstance(leg, EquilibriumLeg):
                    self.equilibrium_leg(leg, moduli=self.path.kind == "cycle")
                else:
                    self.strain_leg(leg)
                self.leg, self.started, self.target = self.leg + 1, False, np.nan
                if self.leg == len(self.legs):
                    self.store_last()
                self.save()
                self.stop_if_due()
        except Stopped:
            pass
        return {**self.totals, "wall_time": time.perf_counter() - self.wall, "records": len(self.curve["step"]),
                "finished": self.leg >= len(self.legs)}

    def report_progress(self):
        """One line on stderr at most every :data:`PROGRESS_EVERY` seconds."""
        now = time.perf_counter()
        if not self.progress or now - self.printed < PROGRESS_EVERY:
            return
        self.printed = now
        sim, res = self.sim, self.sim.residuals()
        sigma = sim.stress
        mismatch = stress_mismatch(sigma, self.reference())
        p = float(np.trace(sigma)) / sim.d
        q = sigma[self.axis, self.axis] - (np.trace(sigma) - sigma[self.axis, self.axis]) / (sim.d - 1)
        ratio = f"{q / p:.4f}" if p > 0 else "-"  # p = 0 when the grains have lost every contact (a collapse)
        print(f"load {self.path.kind}: leg {self.leg + 1}/{len(self.legs)}  record {len(self.curve['step'])}  "
              f"step {sim.step:9d}  eps_a {self.eps_a():.3e}  p/P {p / self.pressure:.4f}  q/p {ratio}  "
              f"Phi {sim.solid_fraction:.4f}  z {2 * sim.n_contacts / sim.packing.n:.3f}  unbalanced {res.force:.1e}  "
              f"stress mismatch {mismatch:.1e}", file=sys.stderr, flush=True)


def start_simulation(record, source):
    """The simulation stored in a file's ``/dem`` group, refused if there is none."""
    if record.dem is None:
        raise InputError(f"{source}: holds no DEM state (/dem group); prepare it with `qsgran prepare`, "
                         "or select a stored record FILE:records/K of a load file")
    return Simulation.from_record(record)


# root attributes of a source file that describe its state, not its origin: the load file writes its own
STATE_KEYS = ("schema", "code_version", "length_unit", "law", "pressure", "dem_step", "stage", "equilibrium")


def source_attrs(attrs):
    """The attributes of the source file that describe its origin (procedure, parameters, seed...)."""
    return {k: v for k, v in attrs.items()
            if k not in STATE_KEYS and not k.startswith(("residual.", "equilibrium.", "load."))}


def run_path(path, sim=None, source=None, steps=20_000_000, output=None, checkpoint_every=None, progress=False,
             resume=None, states_every=1, until=None):
    """Run a loading path on a simulation or on the state of a file, or resume it from its checkpoint.

    Parameters
    ----------
    path : Triaxial, Oedometric, IsotropicCycle or Stepwise
    sim : qsgran.dem.Simulation, optional
        The starting state (else read from ``source``); P is its control's pressure.
    source : str, optional
        A file with a DEM state (``FILE`` or ``FILE:records/K``).
    steps : int
        Step budget of each leg.
    output : str, optional
        The load file (:mod:`qsgran.io.curve`), also the checkpoint.
    checkpoint_every : int, optional
        Steps between checkpoints (they are also written at the end of each leg).
    resume : str, optional
        A checkpoint written by an interrupted run of the same path.
    states_every : int
        Store the state of every ``states_every``-th record (and the last).
    until : int, optional
        Stop once this many records exist (the output then resumes there).

    Returns
    -------
    run : PathRun
        Its ``curve`` (lists per column) and ``sim``.
    totals : dict
        Steps, pair and contact updates, wall time, records, finished.
    """
    if int(states_every) < 1:
        raise InputError(f"states_every: must be >= 1, got {states_every}")
    requested = {"load.path": path.to_dict(), "load.states_every": int(states_every)}
    options = {"output": output, "checkpoint_every": checkpoint_every, "progress": progress,
               "states_every": states_every, "until": until}
    if resume is not None:
        record = io.load(resume)
        if "load.leg" not in record.attrs:
            raise InputError(f"--resume: {resume} is not a checkpoint of `qsgran load` (no load.* attributes)")
        check_resume(resume, record.attrs, requested)
        attrs = {**source_attrs(record.attrs), **{k: record.attrs[k] for k in ("load.source",) if k in record.attrs}}
        run = PathRun(start_simulation(record, resume), path, steps, attrs=attrs,
                      pressure=float(record.attrs["load.pressure"]), **options)
        run.resume_from(record.attrs, read_curve(resume)[0], resume)
    else:
        attrs = {}
        if sim is None:
            record = io.load(source)
            sim, attrs = start_simulation(record, source), {**source_attrs(record.attrs), "load.source": str(source)}
        run = PathRun(sim, path, steps, attrs=attrs, **options)
    return run, run.run()

