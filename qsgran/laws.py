"""Contact laws: a value composed of normal, tangential, friction and damping parts.

Each part is a small frozen dataclass with stateless, vectorised kernels. A law is
saved as its registry names plus parameters (:meth:`ContactLaw.to_dict`) and
rebuilt with :func:`from_dict` or :func:`from_name`.

Evaluation order per contact and step (the DEM kernels implement the same order,
and tests compare them with :func:`update_tangential`):

1. normal elastic force F_N^e(h) and stiffness K_N(h);
2. normal viscous force -alpha_N V_N with alpha_N = 2 zeta sqrt(m* K_N) (seed,
   "viscous dissipation"), and F_N = max(0, F_N^e + F_N^v);
3. tangential stiffness K_T(h); if K_T decreased since the last step, the elastic
   F_T is rescaled by K_T(new)/K_T(old) (Agnolin & Roux 2007 I; Elata & Berryman
   1996), so that unloading never creates energy;
4. F_T += K_T du_T (objective rotation of F_T is done by the DEM);
5. Coulomb projection onto the disk |F_T| <= mu F_N^e (elastic part only, the
   seed's choice; or the total normal force);
6. tangential viscous force -alpha_T V_T added after the projection.

Cohesive laws (optional parts :class:`Adhesion` and :class:`RollingResistance`;
Gilabert, Roux & Castellanos, PRE 75, 011303, 2007; the seed's "model cohesive
powders"): the contact is created at h > 0 and holds while h >= 0; the normal
force is N = N_e(h) - F0 plus the viscous part, never below -F0
(:func:`adhesive_normal_force`); the Coulomb disk of step 5 is bounded by the
elastic part, |F_T| <= mu N_e, so a contact at N = 0 (N_e = F0) still resists
sliding; the elastic rolling torque is incremented by -k_r times the relative
rolling rotation and capped at |Gamma| <= mu_r N_e (:func:`update_rolling`).

References
----------
J.-N. Roux, lecture notes "Generation, compression, quasistatic deformation of
model granular materials" (shared/seed); I. Agnolin & J.-N. Roux, PRE 76, 061302
(2007); K. L. Johnson, Contact Mechanics (CUP, 1985), sections 4.2 and 7.2.
"""
from dataclasses import asdict, dataclass, field, replace

import numpy as np

from .checks import positive
from .contact_steps import adhesive_contact, adhesive_normal_force, drive_path, update_rolling, update_tangential
from .errors import InputError

__all__ = ["Adhesion", "ContactLaw", "Coulomb", "HertzNormal", "LinearNormal", "LinearTangential", "MindlinTangential",
           "RollingResistance", "ViscousDamping", "adhesive_contact", "adhesive_normal_force", "drive_path",
           "from_dict", "from_name", "reduced_diameter", "reduced_mass", "update_rolling", "update_tangential"]


def reduced_diameter(radius_i, radius_j):
    """Hertz diameter a* = 2 a_i a_j / (a_i + a_j) = 4 R_i R_j / (R_i + R_j)."""
    return 4.0 * radius_i * radius_j / (radius_i + radius_j)


def reduced_mass(m_i, m_j):
    """m* = m_i m_j / (m_i + m_j)."""
    return m_i * m_j / (m_i + m_j)


@dataclass(frozen=True)
class LinearNormal:
    """Linear normal elasticity F_N = K_N h with constant K_N."""

    kn: float
    name = "linear"

    def __post_init__(self):
        positive(self.kn, "kn")

    def force(self, h, a_star):
        """Elastic normal force K_N h (h > 0 in contact)."""
        return self.kn * np.maximum(h, 0.0) + 0.0 * a_star

    def stiffness(self, h, a_star):
        """K_N, independent of h."""
        return np.full(np.broadcast(h, a_star).shape, self.kn)


@dataclass(frozen=True)
class HertzNormal:
    """Hertz law F_N = (E~/3) sqrt(a*) h^(3/2), K_N = (E~/2) sqrt(a* h).

    Parameters
    ----------
    e_tilde : float
        E~ = E / (1 - nu^2) (seed, "normal elasticity"). In reduced units
        (a = 1, P = 1) E~ = kappa^(3/2).

    Examples
    --------
    >>> law = HertzNormal(3.0)
    >>> float(law.force(1.0, 1.0)), float(law.stiffness(1.0, 1.0))
    (1.0, 1.5)
    """

    e_tilde: float
    name = "hertz"

    def __post_init__(self):
        positive(self.e_tilde, "e_tilde")

    def force(self, h, a_star):
        """F_N = (E~/3) sqrt(a*) h^(3/2) for h > 0, else 0."""
        hp = np.maximum(h, 0.0)
        return self.e_tilde / 3.0 * np.sqrt(a_star) * hp * np.sqrt(hp)

    def stiffness(self, h, a_star):
        """K_N = dF_N/dh = (E~/2) sqrt(a* h)."""
        return self.e_tilde / 2.0 * np.sqrt(a_star * np.maximum(h, 0.0))


@dataclass(frozen=True)
class LinearTangential:
    """Constant tangential stiffness K_T."""

    kt: float
    name = "linear"

    def __post_init__(self):
        positive(self.kt, "kt", allow_zero=True)

    def stiffness(self, kn):
        """K_T, independent of the normal stiffness."""
        return np.full(np.shape(kn), self.kt)


@dataclass(frozen=True)
class MindlinTangential:
    """Mindlin no-slip stiffness K_T = 2(1 - nu)/(2 - nu) K_N(h).

    The initial slope of the Cattaneo-Mindlin curve (Johnson 1985, eq. 7.39 with
    K_N = 2 E* b), used for every tangential displacement (the seed's
    simplification: K_T independent of du_T).
    """

    nu: float
    name = "mindlin"

    def __post_init__(self):
        if not (-1.0 < float(self.nu) < 0.5):
            raise InputError(f"nu: Poisson's ratio must lie in (-1, 0.5), got {self.nu}")

    @property
    def ratio(self):
        """K_T / K_N = 2(1 - nu)/(2 - nu)."""
        return 2.0 * (1.0 - self.nu) / (2.0 - self.nu)

    def stiffness(self, kn):
        """K_T = ratio * K_N."""
        return self.ratio * np.asarray(kn)


@dataclass(frozen=True)
class Coulomb:
    """Coulomb friction |F_T| <= mu F_N.

    Parameters
    ----------
    mu : float
        Friction coefficient, >= 0 (``inf`` for no sliding).
    on : {"elastic", "total"}
        Which normal force bounds F_T: the elastic part (default, the seed's
        choice) or the total including the viscous force.
    """

    mu: float
    on: str = "elastic"

    def __post_init__(self):
        positive(self.mu, "mu", allow_zero=True, allow_inf=True)
        if self.on not in ("elastic", "total"):
            raise InputError(f"on: the Coulomb condition applies to 'elastic' or 'total', got {self.on!r}")


@dataclass(frozen=True)
class ViscousDamping:
    """Viscous forces -alpha_N V_N and -alpha_T V_T.

    alpha_N = 2 zeta sqrt(m* K_N), alpha_T = 2 zeta_t sqrt(m* K_T); with the linear
    law the damped oscillator returns to zero overlap with the velocity ratio
    exp(-pi zeta / sqrt(1 - zeta^2)) (seed, "viscous dissipation";
    :meth:`restitution_linear`), but a contact whose normal force may not pull
    ends earlier, when F_N = 0 (:meth:`restitution_linear_clamped`, the DEM's
    value). With Hertz contacts the restitution does not depend on the impact
    velocity.
    """

    zeta: float = 0.0
    zeta_t: float = 0.0

    def __post_init__(self):
        positive(self.zeta, "zeta", allow_zero=True)
        positive(self.zeta_t, "zeta_t", allow_zero=True)

    def restitution_linear(self):
        """Velocity ratio of the linear damped oscillator at its return to zero overlap (zeta < 1), else 0."""
        if self.zeta >= 1.0:
            return 0.0
        return float(np.exp(-np.pi * self.zeta / np.sqrt(1.0 - self.zeta ** 2)))

    def restitution_linear_clamped(self):
        """Normal restitution of the linear law when the contact ends at F_N = 0 (zeta < 1).

        The overlap x = (v0/w) exp(-beta t) sin(w t), beta = zeta w0,
        w = w0 sqrt(1 - zeta^2); the force m (w0^2 x + 2 beta x') vanishes at
        w t_e = pi - atan2(2 beta w, w0^2 - 2 beta^2), before x = 0, and
        e = exp(-beta t_e) ((beta/w) sin(w t_e) - cos(w t_e)) (T. Schwager and
        T. Poeschel, PRE 78, 051304, 2008). It exceeds :meth:`restitution_linear`.
        """
        if self.zeta >= 1.0:
            return 0.0
        beta, w = self.zeta, np.sqrt(1.0 - self.zeta ** 2)  # units of w0
        phase = np.pi - np.arctan2(2.0 * beta * w, 1.0 - 2.0 * beta ** 2)
        return float(np.exp(-beta * phase / w) * (beta / w * np.sin(phase) - np.cos(phase)))


@dataclass(frozen=True)
class Adhesion:
    """Adhesion with maximum tensile force F0: N = N_e(h) - F0 (elastic part N_e).

    Parameters
    ----------
    f0 : float
        F0 >= 0, the pull-off force (reduced units: force of a unit-diameter
        grain scale). A pair at zero deflection pulls with -F0; pulled harder it
        separates (Gilabert, Roux & Castellanos, PRE 75, 011303, 2007).
    """

    f0: float

    def __post_init__(self):
        positive(self.f0, "f0 (adhesion F0, the maximum tensile force)", allow_zero=True)


@dataclass(frozen=True)
class RollingResistance:
    """Elastic-plastic rolling torque: stiffness k_r, limit |Gamma| <= mu_r N_e.

    Parameters
    ----------
    mu_r : float
        Rolling-resistance length mu_r >= 0 (of the order of the distance between
        asperities, the seed).
    kr : float
        Rolling stiffness k_r >= 0, torque per radian of relative rolling rotation.
    """

    mu_r: float
    kr: float

    def __post_init__(self):
        positive(self.mu_r, "mu_r (rolling-resistance length)", allow_zero=True)
        positive(self.kr, "kr (rolling stiffness)", allow_zero=True)


NORMAL = {"linear": LinearNormal, "hertz": HertzNormal}
TANGENTIAL = {"linear": LinearTangential, "mindlin": MindlinTangential}


@dataclass(frozen=True)
class ContactLaw:
    """Normal x tangential x friction x damping, plus the rescale option.

    Parameters
    ----------
    normal : LinearNormal or HertzNormal
    tangential : LinearTangential or MindlinTangential
    friction : Coulomb
    damping : ViscousDamping
    rescale : bool
        Rescale the elastic F_T by K_T(new)/K_T(old) when K_T decreases
        (default on, the seed's energy fix).
    adhesion : Adhesion, optional
        Maximum tensile force F0 (none: cohesionless, N >= 0).
    rolling : RollingResistance, optional
        Rolling stiffness and limit (none: grains roll freely).
    """

    normal: object
    tangential: object
    friction: Coulomb = field(default_factory=lambda: Coulomb(0.0))
    damping: ViscousDamping = field(default_factory=ViscousDamping)
    rescale: bool = True
    adhesion: Adhesion | None = None
    rolling: RollingResistance | None = None

    def __post_init__(self):
        if type(self.normal) not in NORMAL.values():
            raise InputError(f"normal: expected one of {sorted(NORMAL)}, got {self.normal!r}")
        if type(self.tangential) not in TANGENTIAL.values():
            raise InputError(f"tangential: expected one of {sorted(TANGENTIAL)}, got {self.tangential!r}")
        if self.adhesion is not None and not isinstance(self.adhesion, Adhesion):
            raise InputError(f"adhesion: expected qsgran.laws.Adhesion(f0) or None, got {self.adhesion!r}")
        if self.rolling is not None and not isinstance(self.rolling, RollingResistance):
            raise InputError(f"rolling: expected qsgran.laws.RollingResistance(mu_r, kr) or None, "
                             f"got {self.rolling!r}")

    @property
    def name(self):
        """Registry name, e.g. ``"hertz-mindlin"``."""
        return f"{self.normal.name}-{self.tangential.name}"

    @property
    def mu(self):
        """Friction coefficient."""
        return self.friction.mu

    def stiffnesses(self, h, a_star):
        """Contact stiffnesses (K_N, K_T) at deflection h."""
        kn = self.normal.stiffness(h, a_star)
        return kn, self.tangential.stiffness(kn)

    def with_friction(self, mu):
        """The same law with another friction coefficient."""
        return replace(self, friction=Coulomb(mu, self.friction.on))

    def to_dict(self):
        """Plain dict (names and parameters) for storage in HDF5 attributes."""
        return {"normal": self.normal.name, **{f"normal.{k}": v for k, v in asdict(self.normal).items()},
                "tangential": self.tangential.name,
                **{f"tangential.{k}": v for k, v in asdict(self.tangential).items()},
                "mu": float(self.friction.mu), "coulomb_on": self.friction.on,
                "zeta": float(self.damping.zeta), "zeta_t": float(self.damping.zeta_t),
                "rescale": bool(self.rescale),
                **({} if self.adhesion is None else {"adhesion.f0": float(self.adhesion.f0)}),
                **({} if self.rolling is None else {"rolling.mu_r": float(self.rolling.mu_r),
                                                    "rolling.kr": float(self.rolling.kr)})}


def from_dict(spec):
    """Rebuild a law from :meth:`ContactLaw.to_dict` output."""
    try:
        normal = NORMAL[spec["normal"]](**{k[7:]: float(v) for k, v in spec.items() if k.startswith("normal.")})
        tangential = TANGENTIAL[spec["tangential"]](
            **{k[11:]: float(v) for k, v in spec.items() if k.startswith("tangential.")})
        adhesion = Adhesion(float(spec["adhesion.f0"])) if "adhesion.f0" in spec else None
        rolling = (RollingResistance(float(spec["rolling.mu_r"]), float(spec["rolling.kr"]))
                   if "rolling.mu_r" in spec else None)
        return ContactLaw(normal, tangential, Coulomb(float(spec["mu"]), str(spec.get("coulomb_on", "elastic"))),
                          ViscousDamping(float(spec.get("zeta", 0.0)), float(spec.get("zeta_t", 0.0))),
                          bool(spec.get("rescale", True)), adhesion, rolling)
    except (KeyError, TypeError) as exc:
        raise InputError(f"law: incomplete or unknown law description ({exc})") from None


def from_name(name, *, kn=None, e_tilde=None, nu=0.3, kt_over_kn=None, mu=0.0, zeta=0.0, zeta_t=0.0,
              coulomb_on="elastic", rescale=True):
    """Build a law from its registry name ``"<normal>-<tangential>"``.

    Examples
    --------
    >>> from_name("hertz-mindlin", e_tilde=1e6, nu=0.3, mu=0.3).name
    'hertz-mindlin'
    """
    try:
        normal_name, tangential_name = name.split("-")
    except ValueError:
        raise InputError(f"law: expected '<normal>-<tangential>', e.g. 'hertz-mindlin', got {name!r}") from None
    if normal_name == "hertz":
        normal = HertzNormal(positive(e_tilde, "e_tilde"))
    elif normal_name == "linear":
        normal = LinearNormal(positive(kn, "kn"))
    else:
        raise InputError(f"law: unknown normal part {normal_name!r}; choose from {sorted(NORMAL)}")
    if tangential_name == "mindlin":
        tangential = MindlinTangential(nu)
    elif tangential_name == "linear":
        if normal_name != "linear":
            raise InputError("law: a linear tangential part needs a linear normal part (K_T = ratio K_N constant)")
        ratio = MindlinTangential(nu).ratio if kt_over_kn is None else positive(kt_over_kn, "kt_over_kn",
                                                                                  allow_zero=True)
        tangential = LinearTangential(ratio * normal.kn)
    else:
        raise InputError(f"law: unknown tangential part {tangential_name!r}; choose from {sorted(TANGENTIAL)}")
    return ContactLaw(normal, tangential, Coulomb(mu, coulomb_on), ViscousDamping(zeta, zeta_t), rescale)
