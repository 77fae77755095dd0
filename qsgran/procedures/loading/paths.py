"""Loading paths as values (shared/architecture.md P3): each yields its legs, a cell control and an end.

Compression is positive; P is the pressure of the starting state (its isotropic
control, P = 1 in reduced units), the loading axis is e_a (the last axis by
default: z in 3D, y in 2D), and the deviator q = sigma_a - sigma_l with
sigma_l the mean lateral stress (sigma_1 - sigma_3 in a 3D triaxial test).
The inertia number I = e_dot sqrt(m / (a P)) (GDR MiDi, EPJE 14, 341, 2004) sets
the imposed strain rate e_dot = I sqrt(P) (reduced units a = m = 1) and caps the
servo (:class:`qsgran.dem.control.CellControl`).

Two kinds of leg:

* :class:`StrainLeg`: the axial strain rate imposed, a record every ``spacing``
  of axial strain eps_a, until its :class:`End` (a strain or an axial stress);
  the state is *not* claimed to be in equilibrium (it is sheared at I > 0);
* :class:`EquilibriumLeg`: a stress target, run until the equilibrium criterion
  (:mod:`qsgran.dem.equilibrium`), one record at its end.

Paths (Agnolin & Roux, PRE 76, 061302-061304, 2007, "AR I-III"):

* :class:`Triaxial`: sigma_l = P and zero shear stresses (full control), eps_a
  raised at I to ``strain`` (biaxial in 2D);
* :class:`Oedometric`: every strain rate imposed, the lateral ones zero; eps_a
  raised at I until sigma_a >= ``axial_stress`` P, then lowered until
  sigma_a <= P; K0 = sigma_l / sigma_a along the way;
* :class:`IsotropicCycle`: sigma = p I at each level p of ``levels`` (units of P)
  up, then down to P, each to equilibrium (AR II);
* :class:`Stepwise`: sigma_a = P + k dq P for k = 1..``increments``, each to
  equilibrium, with sigma_l = P (AR III's stress increments, dq from 0.1 down to
  1e-3) or, ``lateral="strain"``, the lateral strains held at zero: the
  stress-controlled, quasistatic version of the oedometric path.

A loose packing (state D) on the oedometric path can collapse: past an axial
stress sigma_a* its contact network has no equilibrium left near its current
configuration, and it compacts to a denser state. Stress-controlled (Stepwise,
``lateral="strain"``) the collapse is one increment whose strain jumps (100
disks of state D: sigma_a* = 2.5-2.6 P, eps_a 0.39 % -> 3.6 %, Phi 0.794 ->
0.820); strain-controlled (Oedometric) the imposed strain cannot follow the
jump, so the grains lose their contacts (p -> 0, a gas) until the imposed
compaction has closed the collapsed volume, then the stress rises again
(docs/loading.md).
"""
from dataclasses import asdict, dataclass

import numpy as np

from ...checks import positive
from ...dem.control import CellControl
from ...errors import InputError

SERVO_PERIODS = 1.0  # n_c of the triaxial servo (isotropic default 4); 0.25 chatters between the caps in 3D (measured)
SERVO_CAP = 10.0  # bound on the servoed strain rates of the triaxial, in units of the axial rate
LATERAL = ("stress", "strain")  # Stepwise: sigma_l = P, or the lateral strains zero
CYCLE_LEVELS = (2.0, 5.0, 10.0, 20.0, 50.0, 100.0)  # 10 kPa -> 1 MPa from a state prepared at 10 kPa


@dataclass(frozen=True)
class End:
    """End of a strain leg: ``quantity`` ("eps_a" or "sigma_a") has passed ``bound`` in the ``sense`` (+1 or -1)."""

    quantity: str
    bound: float
    sense: int

    def reached(self, row):
        """True once the record ``row`` (a dict with ``quantity``) is at or beyond the bound."""
        return self.sense * (row[self.quantity] - self.bound) >= 0.0


@dataclass(frozen=True)
class StrainLeg:
    """The axial strain rate imposed; records every ``spacing`` of |eps_a| until ``end``."""

    control: CellControl
    rate: float  # the imposed axial strain rate e_dot_aa (signed, compression positive)
    spacing: float
    end: End


@dataclass(frozen=True)
class EquilibriumLeg:
    """A stress target reached to the equilibrium criterion; one record at its end."""

    control: CellControl


def _check_axis(axis, d):
    if not -d <= int(axis) < d:
        raise InputError(f"axis: expected an axis index in [0, {d - 1}], got {axis}")
    return int(axis) % d


def _check_inertia(inertia):
    if not np.isfinite(inertia) or inertia <= 0:
        raise InputError(f"inertia (I): must be a finite number > 0, got {inertia}; e.g. 1e-5")
    return float(inertia)


def _check_spacing(spacing):
    if not np.isfinite(spacing) or spacing <= 0:
        raise InputError(f"spacing: the axial strain between records must be > 0, got {spacing}; e.g. 1e-3")
    return float(spacing)


class _Path:
    """What the paths share: validation of the common fields, the attributes of the file."""

    def __post_init__(self):
        object.__setattr__(self, "inertia", _check_inertia(self.inertia))

    def to_dict(self):
        """The path as plain attributes (``kind`` and its fields)."""
        return {"kind": self.kind, **{k: (list(v) if isinstance(v, tuple) else v) for k, v in asdict(self).items()}}


@dataclass(frozen=True)
class Triaxial(_Path):
    """Triaxial (3D) or biaxial (2D) compression at constant lateral stress P to the axial strain ``strain``.

    The stress-controlled components follow a first-order servo (:mod:`qsgran.dem.control`) whose lag
    grows as the rate it must follow times its relaxation time: ``servo_periods`` (n_c) sets that time
    and ``servo_cap`` the bound of their strain rates in units of the axial one (a dilatant packing's
    lateral strain rate exceeds the axial rate, so it must be > 1). ``components`` "all" (default) also
    controls the shear stresses to 0; "diagonal" imposes zero shear strain rates (an orthorhombic cell).
    The driver adds an integral action on the servo's reference (:mod:`qsgran.procedures.loading.driver`).
    """

    strain: float = 0.05
    inertia: float = 1e-5
    spacing: float = 1e-3
    axis: int = -1
    servo_periods: float = SERVO_PERIODS
    servo_cap: float = SERVO_CAP
    components: str = "all"
    kind = "triaxial"

    def __post_init__(self):
        super().__post_init__()
        if not np.isfinite(self.strain) or self.strain <= 0:
            raise InputError(f"strain: the axial strain target eps_a must be > 0, got {self.strain}; e.g. 0.05")
        _check_spacing(self.spacing)
        positive(self.servo_periods, "servo_periods")
        if not positive(self.servo_cap, "servo_cap") > 1:
            raise InputError(f"servo_cap: the lateral strain-rate cap must exceed the axial rate (> 1), "
                             f"got {self.servo_cap}")

    def legs(self, pressure, d):
        """One strain leg at e_dot = I sqrt(P)."""
        axis = _check_axis(self.axis, d)
        rate = self.inertia * np.sqrt(pressure)
        control = CellControl.triaxial(pressure, rate, d, axis=axis, components=self.components,
                                       inertia=self.servo_cap * self.inertia, servo_periods=self.servo_periods)
        return [StrainLeg(control, rate, self.spacing, End("eps_a", self.strain, +1))]


@dataclass(frozen=True)
class Oedometric(_Path):
    """Oedometric compression to sigma_a = ``axial_stress`` P and back to sigma_a = P (lateral strains zero).

    Every strain rate is imposed (no servo). A loose state can lose its stress on the way (a collapse of its
    contact network, module docstring); ``Stepwise(lateral="strain")`` is the same path under stress control.
    """

    axial_stress: float = 10.0
    inertia: float = 1e-5
    spacing: float = 1e-4
    axis: int = -1
    kind = "oedometric"

    def __post_init__(self):
        super().__post_init__()
        if not np.isfinite(self.axial_stress) or self.axial_stress <= 1:
            raise InputError(f"axial_stress: the oedometric target sigma_a / P must be > 1, got {self.axial_stress}")
        _check_spacing(self.spacing)

    def legs(self, pressure, d):
        """Loading at +I sqrt(P), then unloading at -I sqrt(P): the inertia number at the current mean pressure
        p stays below I while p >= P."""
        axis = _check_axis(self.axis, d)
        legs = []
        for sense, bound in ((+1, self.axial_stress * pressure), (-1, pressure)):
            rate = np.zeros((d, d))
            rate[axis, axis] = sense * self.inertia * np.sqrt(pressure)
            control = CellControl.strained(rate, pressure, inertia=self.inertia)
            legs.append(StrainLeg(control, rate[axis, axis], self.spacing, End("sigma_a", bound, sense)))
        return legs


@dataclass(frozen=True)
class IsotropicCycle(_Path):
    """Isotropic pressure cycle: sigma = p P I at each of ``levels`` (increasing, > 1), then back down to P.

    ``quench``: as for :class:`Stepwise`.
    """

    levels: tuple = CYCLE_LEVELS
    inertia: float = 1e-4
    quench: bool = False
    kind = "cycle"

    def __post_init__(self):
        super().__post_init__()
        levels = tuple(float(positive(level, "levels")) for level in self.levels)
        if not levels or levels[0] <= 1.0 or any(b <= a for a, b in zip(levels, levels[1:])):
            raise InputError(f"levels: pressures in units of P must increase from above 1, got {levels}; "
                             "e.g. 2,5,10,20,50,100")
        object.__setattr__(self, "levels", levels)
        object.__setattr__(self, "quench", bool(self.quench))

    def legs(self, pressure, d):
        """One equilibrium leg per level, up the ladder and down to 1."""
        ladder = list(self.levels) + list(reversed(self.levels[:-1])) + [1.0]
        return [EquilibriumLeg(CellControl.isotropic(level * pressure, d, components="all", inertia=self.inertia))
                for level in ladder]


@dataclass(frozen=True)
class Stepwise(_Path):
    """Axial stress increments dq P, ``increments`` of them, each to equilibrium.

    ``lateral`` "stress" (default): sigma_l = P and zero shear stresses (full control), the triaxial
    stress path of AR III; "strain": the lateral strains and the shear strain rates held at zero, only
    sigma_a controlled (the oedometric path, stress-controlled: a collapse shows as one strain jump).

    ``quench`` (default False): at every test of the criterion that fails, the grains with fewer than
    d force-carrying contacts are stopped (:meth:`qsgran.dem.Simulation.quench_stalled`): their
    motion is a zero mode of the network, undamped but by collisions, which a tight kinetic criterion
    would otherwise wait for (state D); the equilibrium reached is one of the same network.
    """

    dq: float = 0.01
    increments: int = 10
    inertia: float = 1e-4
    axis: int = -1
    lateral: str = "stress"
    quench: bool = False
    kind = "stepwise"

    def __post_init__(self):
        super().__post_init__()
        if not np.isfinite(self.dq) or self.dq == 0:
            raise InputError(f"dq: the deviator increment dq / P must be a non-zero number, got {self.dq}; e.g. 0.01")
        if int(self.increments) < 1:
            raise InputError(f"increments: need at least 1 stress increment, got {self.increments}")
        if self.lateral not in LATERAL:
            raise InputError(f"lateral: expected one of {LATERAL} (sigma_l = P, or zero lateral strains), "
                             f"got {self.lateral!r}")
        object.__setattr__(self, "increments", int(self.increments))
        object.__setattr__(self, "quench", bool(self.quench))

    def legs(self, pressure, d):
        """Leg k: sigma_a = (1 + k dq) P with sigma_l = P (all components stressed), or with the lateral
        and shear strain rates zero (only sigma_a stressed)."""
        axis = _check_axis(self.axis, d)
        if 1.0 + self.increments * self.dq <= 0:
            raise InputError(f"dq, increments: the axial stress (1 + {self.increments} x {self.dq}) P would be "
                             "tensile; lower the number of increments")
        stressed = np.ones((d, d), bool)
        if self.lateral == "strain":
            stressed = np.zeros((d, d), bool)
            stressed[axis, axis] = True
        legs = []
        for k in range(1, self.increments + 1):
            target = pressure * np.eye(d)
            target[axis, axis] += k * self.dq * pressure
            legs.append(EquilibriumLeg(CellControl(stressed, np.where(stressed, target, 0.0), np.zeros((d, d)),
                                                   pressure=pressure, inertia=self.inertia)))
        return legs


PATHS = {cls.kind: cls for cls in (Triaxial, Oedometric, IsotropicCycle, Stepwise)}


def path_from_dict(spec):
    """Rebuild a path from :meth:`to_dict` output (e.g. a file's ``load.path`` attribute)."""
    spec = dict(spec)
    kind = spec.pop("kind", None)
    if kind not in PATHS:
        raise InputError(f"path: expected one of {sorted(PATHS)}, got {kind!r}")
    if "levels" in spec:
        spec["levels"] = tuple(spec["levels"])
    return PATHS[kind](**spec)
