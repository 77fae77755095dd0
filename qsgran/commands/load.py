"""``qsgran load FILE --path PATH -o OUT.h5``: a quasistatic deformation path from a prepared DEM state.

Paths (:mod:`qsgran.procedures.loading.paths`): ``triaxial`` (constant lateral
stress P, the axial strain raised at the inertia number I to ``--strain``),
``oedometric`` (lateral strains zero, sigma_a raised to ``--axial-stress`` P and
back), ``cycle`` (isotropic pressure levels ``--levels`` up and back, each to
equilibrium, with the moduli B, G of the network), ``stepwise`` (deviator steps
``--dq`` P, each to equilibrium). OUT.h5 holds the curve and the states at the
chosen records (:mod:`qsgran.io.curve`); every command reads one of them as
``OUT.h5:records/K``. The run is checkpointed in OUT.h5 and resumes with
``--resume OUT.h5``.
"""
import os

import numpy as np

from ..errors import InputError
from ..io.output import Output, check_folder
from ..procedures.loading import IsotropicCycle, Oedometric, Stepwise, Triaxial, run_path
from ..procedures.loading.paths import CYCLE_LEVELS, LATERAL, PATHS
from .options import COUNT, refuse

NAME = "load"
HELP = "deform a DEM state along a quasistatic path: triaxial, oedometric, isotropic cycle, stress steps"
OPTIONS = {"triaxial": ("strain", "spacing"), "oedometric": ("axial_stress", "spacing"), "cycle": ("levels", "quench"),
           "stepwise": ("dq", "increments", "lateral", "quench")}
INERTIA = {"triaxial": 1e-5, "oedometric": 1e-5, "cycle": 1e-4, "stepwise": 1e-4}  # default I of each path


def _levels(text):
    try:
        return tuple(float(v) for v in text.split(","))
    except ValueError:
        raise InputError(f"--levels: expected comma-separated numbers such as 2,5,10, got {text!r}") from None


def add_arguments(parser):
    """FILE, the path and its parameters, the run options."""
    parser.add_argument("file", help="qsgran HDF5 file with a DEM state (/dem), or FILE:records/K of a load file")
    parser.add_argument("--path", required=True, choices=sorted(PATHS), help="the loading path")
    parser.add_argument("-o", "--output", required=True, help="output HDF5 file (the curve, records; the checkpoint)")
    parser.add_argument("--inertia", type=float, help="inertia number I of the imposed strain rate, and the servo "
                        "cap (default: 1e-5 for triaxial and oedometric, 1e-4 for cycle and stepwise)")
    parser.add_argument("--strain", type=float, default=0.05, help="triaxial: target axial strain eps_a")
    parser.add_argument("--spacing", type=float, help="triaxial, oedometric: axial strain between records "
                        "(default 1e-3 triaxial, 1e-4 oedometric)")
    parser.add_argument("--axial-stress", type=float, default=10.0,
                        help="oedometric: the axial stress sigma_a / P where loading turns to unloading")
    parser.add_argument("--levels", type=str, default=",".join(f"{v:g}" for v in CYCLE_LEVELS),
                        help="cycle: pressures in units of P, increasing from above 1 (down again to 1 after)")
    parser.add_argument("--dq", type=float, default=0.01, help="stepwise: deviator increment dq / P")
    parser.add_argument("--increments", type=COUNT, default=10, help="stepwise: number of increments")
    parser.add_argument("--lateral", choices=LATERAL, default="stress",
                        help="stepwise: the lateral stresses held at P (stress, default: a triaxial step) or the "
                             "lateral strains at zero (strain: an oedometric step under stress control)")
    parser.add_argument("--quench", action="store_true",
                        help="cycle, stepwise: stop the grains with fewer than d contacts (rattlers, pivoting "
                             "2-contact spheres) whenever the equilibrium test fails (a tight criterion on state D)")
    parser.add_argument("--axis", choices=("x", "y", "z"), help="loading axis (default: z in 3D, y in 2D)")
    parser.add_argument("--states-every", type=COUNT, help="store the state of every K-th record (and the "
                        "last; default 10 for triaxial and oedometric, 1 for cycle and stepwise)")
    parser.add_argument("--steps", type=COUNT, default=20_000_000, help="step budget of each leg of the path")
    parser.add_argument("--checkpoint-every", type=COUNT, default=100_000,
                        help="steps between checkpoints (the output is also written at each leg's end)")
    parser.add_argument("--resume", help="checkpoint to resume from (OUT.h5 of an interrupted run of the same path; default: start from FILE)")
    parser.add_argument("--overwrite", action="store_true",
                        help="replace an existing output file, once the run has its result")
    parser.add_argument("--plots", metavar="DIR", help="write PNG plots of the curve into DIR (default: no plots)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def path_from_args(args, d):
    """The path value of the command line (:data:`qsgran.procedures.loading.PATHS`)."""
    others = [dest for kind, dests in OPTIONS.items() if kind != args.path for dest in dests
              if dest not in OPTIONS[args.path]]
    refuse(args, others, f"with --path {args.path}")
    inertia = INERTIA[args.path] if args.inertia is None else args.inertia
    axis = d - 1 if args.axis is None else "xyz".index(args.axis)
    if axis >= d:
        raise InputError(f"--axis: a {d}D packing has axes {'xyz'[:d]}, got {args.axis}")
    if args.path == "triaxial":
        return Triaxial(strain=args.strain, inertia=inertia, spacing=args.spacing or 1e-3, axis=axis)
    if args.path == "oedometric":
        return Oedometric(axial_stress=args.axial_stress, inertia=inertia, spacing=args.spacing or 1e-4, axis=axis)
    if args.path == "cycle":
        refuse(args, ("axis",), "with --path cycle (isotropic)")
        return IsotropicCycle(levels=_levels(args.levels), inertia=inertia, quench=args.quench)
    return Stepwise(dq=args.dq, increments=args.increments, inertia=inertia, axis=axis, lateral=args.lateral,
                    quench=args.quench)


def run(args):
    """Check everything, run the path into the output, write the plots."""
    from .. import io

    if args.spacing is not None and not args.spacing > 0:
        raise InputError(f"--spacing: the axial strain between records must be > 0, got {args.spacing}")
    if args.plots:
        check_folder(args.plots, "--plots")
    record = io.load(args.resume or args.file)
    if record.dem is None:
        raise InputError(f"{args.file}: holds no DEM state (/dem group); prepare it with `qsgran prepare`, or "
                         "select a stored record FILE:records/K of a load file")
    path = path_from_args(args, record.packing.d)
    states_every = args.states_every or (10 if args.path in ("triaxial", "oedometric") else 1)
    with Output(args.output, overwrite=args.overwrite, resume=args.resume) as out:
        run_, totals = run_path(path, source=None if args.resume else args.file, steps=args.steps,
                                output=out.working, checkpoint_every=args.checkpoint_every,
                                progress=not args.quiet, resume=args.resume, states_every=states_every)
        out.commit()
    result = summary(args, run_, totals)
    if args.plots:
        from ..io.plots import plot_load_curve  # matplotlib imported on demand, as commands/render.py

        os.makedirs(args.plots, exist_ok=True)
        result["plots"] = plot_load_curve(run_.curve, path.kind, args.plots)
    return result


def summary(args, run_, totals):
    """The curve's ends and the run's statistics."""
    c = run_.curve
    last = {k: c[k][-1] for k in ("eps_a", "eps_v", "q_over_p", "p", "k0", "phi", "z_star", "x0")}
    stored = [int(k) for k, s in enumerate(c["stored"]) if s]
    return {"file": args.output, "source": args.file, "path": run_.path.to_dict(), "d": run_.sim.d,
            "n_grains": run_.sim.packing.n, "records": len(c["step"]), "stored": stored, "last": last,
            "max_q_over_p": float(np.nanmax(c["q_over_p"])), **totals,
            "curve": {k: np.asarray(c[k]).tolist() for k in ("eps_a", "eps_v", "q_over_p", "p", "k0", "phi",
                                                               "z_star", "equilibrium")}}


def format_text(result):
    """A table of the curve, one record a line."""
    c = result["curve"]
    lines = [f"{result['file']}: {result['path']['kind']} from {result['source']}, d = {result['d']}, "
             f"N = {result['n_grains']}, {result['records']} records ({len(result['stored'])} states stored: "
             f"{result['file']}:records/K), {result['steps']} steps in {result['wall_time']:.1f} s",
             "  record   eps_a      eps_v      q/p      p        K0      Phi     z*    equilibrium"]
    for k in range(len(c["eps_a"])):
        lines.append(f"  {k:6d}  {c['eps_a'][k]:9.2e}  {c['eps_v'][k]:+9.2e}  {c['q_over_p'][k]:7.4f}  "
                     f"{c['p'][k]:7.4f}  {c['k0'][k]:6.3f}  {c['phi'][k]:.4f}  {c['z_star'][k]:5.3f}  "
                     f"{'yes' if c['equilibrium'][k] else 'no'}")
    return "\n".join(lines)
