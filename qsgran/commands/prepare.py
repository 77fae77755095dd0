"""``qsgran prepare``: assemble a packing by the seed's procedure A, B, C or D, or deposit one under gravity.

``--procedure pluviation`` releases the grains at H_p* above the free surface with
the flow rate Q*; ``drop`` at H_p* above the bottom plane (the fixed-height drop).
Their result file holds the deposit at rest (packing, contacts, forces, DEM state),
and the command reports the bulk state (Phi, z, K0, fabric about the vertical) and
the Phi(z), K0(z) profiles in slabs of one diameter.
"""
import time

import numpy as np

from ..analysis import connectivity
from ..io.output import Output
from ..params import Material, Params
from ..procedures.deposition import Bed, Rain, bulk_state, deposit_profile, rain_deposit
from ..procedures.isotropic import STRESS_CONTROLS, Recipe, prepare
from .options import COUNT, SEED, add_threads, refuse, use_threads

DEPOSITIONS = ("pluviation", "drop")
NAME = "prepare"
HELP = "assemble a packing by DEM: isotropic procedures A, B, C, D of the seed, or pluviation and drop under gravity"


def add_arguments(parser):
    """Procedure, size, material and run options."""
    parser.add_argument("--procedure", choices=("A", "B", "C", "D", "A'", *DEPOSITIONS), default="A",
                        help="assembling procedure (default A; A' agitates the gas long before A's compression; "
                             "pluviation and drop deposit under gravity)")
    parser.add_argument("--dim", type=int, default=3, help="2 (disks) or 3 (spheres)")
    parser.add_argument("-n", type=COUNT, default=1000, help="number of grains")
    parser.add_argument("--seed", type=SEED, default=0, help="random seed of the initial gas")
    parser.add_argument("-o", "--output", required=True, help="output HDF5 file (also the checkpoint)")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace an existing output file, once the run has its result")
    parser.add_argument("--pressure", type=float, default=10e3,
                        help="confining pressure P in Pa (default 10e3, 10 kPa)")
    parser.add_argument("--young", type=float, default=70e9, help="Young's modulus E in Pa (default 70e9, glass)")
    parser.add_argument("--poisson", type=float, default=0.3, help="Poisson ratio nu (default 0.3)")
    parser.add_argument("--density", type=float, default=2500.0, help="grain density in kg/m^3 (default 2500, glass)")
    parser.add_argument("--kappa", type=float,
                        help="stiffness number kappa, dimensionless (default: from --young, --poisson and --pressure)")
    parser.add_argument("--law", choices=("hertz", "linear"), default="hertz", help="normal contact law")
    parser.add_argument("--mu", type=float, default=0.3, help="final friction coefficient (default 0.3)")
    parser.add_argument("--mu0", type=float,
                        help="friction while compressing (default per procedure: A 0, B 0.02, C 0; not for D)")
    parser.add_argument("--zeta", type=float, default=0.98, help="normal viscous damping level, in [0, 1)")
    parser.add_argument("--inertia", type=float, default=1e-4, help="bound on the inertia number I, dimensionless")
    parser.add_argument("--polydispersity", type=float, help="a_max/a_min (default 1 in 3D, 1.4 in 2D)")
    parser.add_argument("--dilation", type=float, default=1.005,
                        help="lambda of procedure C, the dilation factor of the coordinates")
    parser.add_argument("--phi-agitation", type=float, default=0.58,
                        help="A': solid fraction of the agitation (the seed: 0.5 to 0.6)")
    parser.add_argument("--agitation-time", type=float,
                        help="A', C: duration of the undamped agitation in sqrt(m/(aP)) (default A' 500, C 20)")
    parser.add_argument("--stress-control", choices=STRESS_CONTROLS, default="full",
                        help="A-D: control all stress components of the cell to P I (full, default) or the normal "
                             "ones only (diagonal; the shear strain rates zero)")
    parser.add_argument("--steps", type=COUNT, default=5_000_000,
                        help="step budget of each compression stage (time steps)")
    parser.add_argument("--checkpoint-every", type=COUNT, default=100_000,
                        help="steps between checkpoints (>= 1; the output is also written at each stage's end)")
    parser.add_argument("--resume", help="checkpoint to resume from (written by an interrupted prepare with the "
                        "same options; default: a new gas)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    add_deposition_arguments(parser)
    add_threads(parser)


def check_combination(args):
    """Refuse options that the chosen procedure or --kappa would ignore."""
    if args.kappa is not None:
        refuse(args, ("pressure", "young", "density"), "with --kappa (the stiffness number replaces the material "
               "and the pressure)")
    if args.procedure in DEPOSITIONS:
        refuse(args, ("mu0", "dilation", "phi_agitation", "agitation_time", "stress_control", "checkpoint_every",
                      "resume"),
               f"with --procedure {args.procedure}")
        return
    refuse(args, ("hp_star", "q_star", "width", "wall"), f"with --procedure {args.procedure} (deposition only)")
    if args.procedure != "C":
        refuse(args, ("dilation",), f"with --procedure {args.procedure} (procedure C only)")
    if args.procedure != "A'":
        refuse(args, ("phi_agitation",), f"with --procedure {args.procedure} (procedure A' only)")
    if args.procedure not in ("A'", "C"):
        refuse(args, ("agitation_time",), f"with --procedure {args.procedure} (procedures A' and C only)")
    if args.procedure == "D":
        refuse(args, ("mu0",), "with --procedure D (it compresses with mu)")


def params_from_args(args):
    """Dimensionless parameters from the material and pressure, or from --kappa."""
    common = {"mu": args.mu, "zeta": args.zeta, "inertia": args.inertia, "law": args.law, "d": args.dim,
              "nu": args.poisson}
    if args.kappa is not None:
        return Params(kappa=args.kappa, **common)
    material = Material(young=args.young, nu=args.poisson, density=args.density)
    common.pop("nu")
    return Params.from_material(material, args.pressure, **common)


def table(sim):
    """Phi, z, z*, x0, x2, pressure and equilibrium residuals of a prepared state."""
    contacts, forces = sim.contacts_and_forces()
    conn = connectivity(sim.packing, contacts, forces, frictional=sim.law.mu > 0)
    res = sim.residuals()
    return {"phi": sim.solid_fraction, "n_grains": sim.packing.n, "n_contacts": len(contacts), "z": conn.z,
            "z_star": conn.z_star, "x0": conn.x0, "x2": conn.x2, "pressure": sim.pressure,
            "mu": sim.law.mu, "steps": sim.step, **res.to_dict(), **sim.criterion.to_dict()}


def run(args):
    """Prepare the packing; the result holds its table and run statistics."""
    check_combination(args)
    use_threads(args)
    params = params_from_args(args)
    with Output(args.output, overwrite=args.overwrite, resume=args.resume) as out:
        if args.procedure in DEPOSITIONS:
            result = deposit(args, params, out.working)
            out.commit()
            return result
        recipe = Recipe(args.procedure, params, mu0=args.mu0, polydispersity=args.polydispersity,
                        dilation=args.dilation, stress_control=args.stress_control,
                        phi_agitation=args.phi_agitation, agitation_time=args.agitation_time)
        wall = time.perf_counter()
        sim, reports = prepare(recipe, args.n, args.seed, args.steps, output=out.working,
                               checkpoint_every=args.checkpoint_every, progress=not args.quiet, resume=args.resume)
        out.commit()
    return {"file": args.output, "procedure": args.procedure, "d": args.dim, "seed": args.seed,
            "kappa": params.kappa, "stress_control": args.stress_control, "wall_time": time.perf_counter() - wall,
            "threads": sim.threads,
            **table(sim),
            "stages": [{k: r[k] for k in ("steps", "wall_time", "equilibrium")} for r in reports]}


def format_text(result):
    """The state's table."""
    if result["procedure"] in DEPOSITIONS:
        return format_deposit(result)
    return "\n".join([f"{result['file']}: procedure {result['procedure']}, d = {result['d']}, "
                      f"N = {result['n_grains']}, seed {result['seed']}, kappa = {result['kappa']:.4g}, "
                      f"{result['steps']} steps in {result['wall_time']:.1f} s",
                      format_table(result)])


def format_table(t):
    """Human-readable table of :func:`table` output."""
    return "\n".join([
        f"  Phi = {t['phi']:.4f}   z = {t['z']:.3f}   z* = {t['z_star']:.3f}   x0 = {100 * t['x0']:.2f} %   "
        f"x2 = {100 * t['x2']:.2f} %   P/P_target = {t['pressure']:.6f}   contacts = {t['n_contacts']}",
        f"  equilibrium residuals: force {t['residual.force']:.1e} (< {t['equilibrium.force']:g} <F_N>), "
        f"torque {t['residual.torque']:.1e} (< {t['equilibrium.torque']:g} <F_N> a), "
        f"stress {t['residual.stress']:.1e} (< {t['equilibrium.stress']:g} P; every component "
        f"{t['residual.stress_tensor']:.1e}), "
        f"kinetic {t['residual.kinetic']:.1e} (< {t['equilibrium.kinetic']:g} P a^d)"])


def add_deposition_arguments(parser):
    """Options of the deposition procedures (added to ``qsgran prepare``)."""
    parser.add_argument("--Hp-star", dest="hp_star", type=float, default=4.0,
                        help="pluviation/drop: fall height H_p/a (above the surface, or the bottom for drop)")
    parser.add_argument("--Q-star", dest="q_star", type=float, default=0.05,
                        help="pluviation/drop: reduced flow rate Q/(rho_p sqrt(a g))")
    parser.add_argument("--width", type=float, default=6.0, help="pluviation/drop: lateral period in diameters")
    parser.add_argument("--wall", choices=("rough", "smooth"), default="rough",
                        help="pluviation/drop: bottom wall, a frozen grain layer or a frictionless plane")


def deposit(args, params, output):
    """Deposit by rain, save the state at rest in ``output``, and return its bulk state and profiles."""
    bed = Bed(params, width=args.width, polydispersity=args.polydispersity, wall=args.wall)
    rain = Rain(bed, hp_star=args.hp_star, q_star=args.q_star, fixed_height=args.procedure == "drop")
    sim, report = rain_deposit(rain, args.n, args.seed, args.steps, progress=not args.quiet)
    sim.save(output, {"seed": int(args.seed), **rain.to_dict()})
    return {"file": args.output, "procedure": args.procedure, "d": params.d, "seed": args.seed, "n_grains": args.n,
            "frozen": int(np.count_nonzero(sim.frozen)), "kappa": params.kappa, "Hp_star": args.hp_star,
            "Q_star": args.q_star, **report,
            "bulk": bulk_state(sim, bed), "profile": deposit_profile(sim, bed).to_dict()}


def format_deposit(result):
    """Bulk state and the profile, one slab a line."""
    b = result["bulk"]
    fabric = "  ".join(f"{k} = {b[k]:.3f}" for k in ("b2", "b4", "a2", "a4") if k in b)
    lines = [f"{result['file']}: {result['procedure']}, d = {result['d']}, N = {result['n_grains']}, "
             f"H_p* = {result['Hp_star']:g}, Q* = {result['Q_star']:g} (measured {result['Q_star_measured']:.3g}), "
             f"kappa = {result['kappa']:.4g}, {result['steps']} steps in {result['wall_time']:.1f} s",
             f"  bulk [{b['bottom']:.1f}, {b['top']:.1f}] a (surface {b['surface']:.2f} a): Phi = {b['phi']:.4f}  "
             f"z = {b['z']:.3f}  K0 = {b['k0']:.3f}  {fabric}",
             "  height    Phi      z       K0"]
    p = result["profile"]
    for height, phi, z, k0 in zip(p["z_centre"], p["phi"], p["coordination"], p["k0"]):
        lines.append(f"  {height:6.2f}  {_fmt(phi, 6, 4)}  {_fmt(z, 6, 3)}  {_fmt(k0, 6, 3)}")
    return "\n".join(lines)


def _fmt(value, width, digits):
    return f"{value:{width}.{digits}f}" if value is not None else " " * (width - 1) + "-"
