"""``qsgran demo``: the embedded default job, a small state-A packing and its table."""
import os
import tempfile
import time

from ..dem.procedures import Recipe, prepare
from ..params import Material, Params
from .prepare import format_table, table

NAME = "demo"
HELP = "prepare a small state-A sphere packing (glass, 10 kPa, mu = 0.3) and print its table"


def add_arguments(parser):
    """Size, seed and where to keep the packing."""
    parser.add_argument("-n", type=int, default=250, help="number of spheres (default 250)")
    parser.add_argument("--seed", type=int, default=0, help="random seed")
    parser.add_argument("-o", "--output", help="keep the packing in this HDF5 file")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")


def run(args):
    """Procedure A at the seed's parameters (kappa ~ 39000, I <= 1e-4)."""
    params = Params.from_material(Material(), 10e3, mu=0.3, d=3)
    wall = time.perf_counter()
    with tempfile.TemporaryDirectory() as folder:
        output = args.output or os.path.join(folder, "demo_A.h5")
        sim, _ = prepare(Recipe("A", params), args.n, args.seed, 5_000_000, output=output, progress=not args.quiet)
    return {"procedure": "A", "n": args.n, "seed": args.seed, "kappa": params.kappa, "file": args.output,
            "wall_time": time.perf_counter() - wall, "table": table(sim)}


def format_text(result):
    """The table of the state."""
    head = (f"qsgran demo: state A, N = {result['n']} spheres, kappa = {result['kappa']:.0f}, mu = 0.3, "
            f"seed {result['seed']}, prepared in {result['wall_time']:.1f} s ({result['table']['steps']} steps)")
    tail = f"\n  saved to {result['file']}" if result["file"] else ""
    return head + "\n" + format_table(result["table"]) + tail
