"""``qsgran info FILE``: summary of a qsgran HDF5 file."""
from .. import io

NAME = "info"
HELP = "print a summary of a qsgran HDF5 file"


def add_arguments(parser):
    """Arguments: the file."""
    parser.add_argument("file", help="qsgran HDF5 file")


def run(args):
    """Load the file and summarise its contents."""
    record = io.load(args.file)
    p = record.packing
    out = {"file": args.file, "schema": record.attrs.get("schema"), "d": p.d, "n_grains": p.n,
           "n_contacts": len(record.contacts), "has_forces": record.forces is not None,
           "has_dem_state": record.dem is not None, "phi": p.solid_fraction, "volume": p.cell.volume,
           "cell": p.cell.H.tolist(), "diameter_min": float(p.diameters.min()),
           "diameter_max": float(p.diameters.max())}
    out["attrs"] = {k: v for k, v in record.attrs.items() if k != "schema"}
    return out


def format_text(result):
    """Human-readable summary."""
    lines = [f"{result['file']}  ({result['schema']})",
             f"  d = {result['d']}, N = {result['n_grains']}, contacts = {result['n_contacts']}, "
             f"Phi = {result['phi']:.4f}",
             f"  diameters in [{result['diameter_min']:.4g}, {result['diameter_max']:.4g}], "
             f"forces: {'yes' if result['has_forces'] else 'no'}, "
             f"DEM state: {'yes' if result['has_dem_state'] else 'no'}"]
    lines += [f"  {k} = {v}" for k, v in sorted(result["attrs"].items())]
    return "\n".join(lines)
