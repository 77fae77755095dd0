"""``contact-fem``: FE Hertz, Cattaneo-Mindlin and loading-path checks of qsgran's contact laws.

Subcommands ``hertz``, ``mindlin`` and ``path`` print a table (or, with ``--json``,
one JSON object on stdout) and, with ``--plots DIR``, write PNG figures to DIR
(no plots by default). Bad input exits with status 2 and a one-line reason on stderr.
"""
import argparse
import json
import sys

import numpy as np

from qsgran.checks import positive
from qsgran.errors import QsgranError

from . import analytic
from .cattaneo import mindlin_contact
from .crosscheck import compare, standard_paths
from .hertz import hertz_contact
from .model import body_model, check_nu
from .path import no_slip_force


def _parser():
    parser = argparse.ArgumentParser(prog="contact-fem", description=__doc__.splitlines()[0])
    sub = parser.add_subparsers(dest="command", required=True)
    hertz = sub.add_parser("hertz", help="frictionless normal contact of two identical spheres")
    hertz.add_argument("--nu", type=float, required=True, help="Poisson's ratio, in (-1, 0.5)")
    hertz.add_argument("--E", type=float, default=70e9, help="Young modulus in Pa (default 70e9)")
    hertz.add_argument("--radius", type=float, default=1e-3, help="sphere radius a/2 in m (default 1e-3)")
    hertz.add_argument("--deflection", type=float, default=1e-6, help="pair deflection h in m (default 1e-6)")
    mindlin = sub.add_parser("mindlin", help="tangential loading with partial slip at constant F_N")
    mindlin.add_argument("--nu", type=float, required=True, help="Poisson's ratio, in (-1, 0.5)")
    mindlin.add_argument("--mu", type=float, required=True, help="friction coefficient, > 0")
    mindlin.add_argument("--ratio", type=float, required=True, help="F_T/(mu F_N), in [0, 1)")
    path = sub.add_parser("path", help="combined normal/tangential paths: FE against qsgran's law")
    path.add_argument("--nu", type=float, required=True, help="Poisson's ratio, in (-1, 0.5)")
    path.add_argument("--mu", type=float, default=np.inf, help="friction coefficient (default inf: no slip)")
    for p in (hertz, mindlin, path):
        p.add_argument("--n-b", type=int, default=10, help="P2 elements across the contact radius (default 10)")
        p.add_argument("--json", action="store_true", help="print one JSON object instead of a table")
        p.add_argument("--plots", metavar="DIR", default=None, help="write PNG plots to DIR (default: none)")
    return parser


def run_hertz(args):
    """Result dict of ``contact-fem hertz`` and a plotting callback."""
    res = hertz_contact(args.nu, args.E, args.radius, args.deflection, args.n_b)

    def plot(ax):
        r = np.linspace(0, 1.2 * res.contact_radius, 200)
        b, p0 = analytic.hertz_contact_radius(res.radius, res.deflection), analytic.hertz_p0(
            res.E, res.nu, res.radius, res.deflection)
        ax.plot(res.r / b, res.p / p0, "o", label="FE (P1 recovery)")
        ax.plot(r / b, analytic.hertz_pressure(r, b, p0) / p0, "-", label="Hertz")
        ax.set(xlabel="r / b", ylabel="p / p0", xlim=(0, 1.3))
        ax.legend()
    return res.to_dict(), {"hertz_pressure.png": plot}


def run_mindlin(args):
    """Result dict of ``contact-fem mindlin`` and plotting callbacks."""
    res = mindlin_contact(args.nu, args.mu, args.ratio, args.n_b)
    c = float(analytic.stick_radius(res.ratio))

    def traction(ax):
        r = np.linspace(0, 1.0, 300)
        ax.plot(res.r, res.traction, "o", label="FE q/(mu p0)")
        ax.plot(r, analytic.mindlin_traction(r, 1.0, c, 1.0, 1.0), "-", label="Cattaneo-Mindlin")
        ax.plot(res.r, res.pressure, "s", mfc="none", label="FE p/p0")
        ax.set(xlabel="r / b", xlim=(0, 1.3))
        ax.legend()

    def loop(ax):
        q = np.linspace(-res.ratio, res.ratio, 200)
        ax.plot(res.loop_delta, res.loop_force, "o", ms=3, label="FE")
        ax.plot(analytic.masing_displacement(q[::-1], res.ratio), q[::-1], "-", label="Mindlin-Deresiewicz")
        ax.plot(-analytic.masing_displacement(-q, res.ratio), q, "-", color="C1")
        ax.set(xlabel="delta K_T0 / (mu F_N)", ylabel="F_T / (mu F_N)")
        ax.legend()
    return res.to_dict(), {"mindlin_traction.png": traction, "mindlin_loop.png": loop}


def run_path(args):
    """Result dict of ``contact-fem path`` and a plotting callback."""
    nu = check_nu(args.nu)
    positive(args.mu, "mu", allow_inf=True)
    model = body_model(nu, args.n_b)
    rows = compare(model, args.mu)
    nt, prop = rows["normal_then_tangential"]["ft_fe"], rows["proportional"]["ft_fe"]
    h1 = standard_paths()["normal_then_tangential"][0][-1]
    result = {"nu": nu, "mu": None if np.isinf(args.mu) else float(args.mu),
              "units": "E = 1, sphere radius 1, pair deflection h and tangential displacement delta",
              "proportional_over_normal_then_tangential": prop / nt,
              "no_slip_closed_form": no_slip_force(nu, h1, 1.0, "proportional")
              / no_slip_force(nu, h1, 1.0, "normal_then_tangential"),
              "paths": rows}

    def plot(ax):
        from .crosscheck import law_path
        from .path import fe_path
        for k, name in enumerate(("normal_then_tangential", "proportional", "tangential_cycle", "rectangle")):
            h, d, _ = standard_paths()[name]
            ax.plot(d, fe_path(model, h, d, args.mu).ft, "-", color=f"C{k}", label=f"{name} FE")
            ax.plot(d, law_path(nu, args.mu, h, d)[1], "--", color=f"C{k}", label="law")
        ax.set(xlabel="delta", ylabel="F_T")
        ax.legend(fontsize=7)
    return result, {"path_forces.png": plot}


def _table(result):
    lines = []
    for key, value in result.items():
        if isinstance(value, dict):
            lines.append(f"{key}:")
            for name, row in value.items():
                lines.append(f"  {name}: " + ", ".join(f"{k}={v:.5g}" for k, v in row.items()))
        elif isinstance(value, float):
            lines.append(f"{key:>32s}  {value:.6g}")
        else:
            lines.append(f"{key:>32s}  {value}")
    return "\n".join(lines)


def _write_plots(directory, plots):
    import os

    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    os.makedirs(directory, exist_ok=True)
    for name, draw in plots.items():
        fig, ax = plt.subplots(figsize=(5, 3.5))
        draw(ax)
        fig.tight_layout()
        fig.savefig(os.path.join(directory, name), dpi=120)
        plt.close(fig)


def main(argv=None):
    """Entry point of the ``contact-fem`` console script; returns the exit status."""
    args = _parser().parse_args(argv)
    runner = {"hertz": run_hertz, "mindlin": run_mindlin, "path": run_path}[args.command]
    try:
        result, plots = runner(args)
        if args.plots:
            _write_plots(args.plots, plots)
    except QsgranError as exc:
        print(f"contact-fem {args.command}: {exc}", file=sys.stderr)
        return 2
    print(json.dumps(result) if args.json else _table(result))
    return 0


if __name__ == "__main__":
    sys.exit(main())
