"""Cost growth with N (issue 16): DEM time per step, and the network solves, with peak memory.

Sizes 500, 2000, 4000, 8000, 16000, 32000 (and 64000 for the DEM), on DEM states A and D made
by bench/assembling.py / bench/finite_size.py (glass, 10 kPa, mu = 0.3, seed 0):
prepared states at N = 500 and 4000, and above or between those their periodic
replicas (qsgran.replication: an equilibrated state repeated R_a times per cell vector
is an equilibrated state of N prod(R) grains with the same contacts per grain, so the
measured cost is that of a DEM state of that size, though not a new sample).

Each measurement runs in its own process (peak memory = its VmHWM, minus the resident
size before the timed call, /proc/self/status), single-threaded BLAS:
- dem: max(200, 10^6 / N) steps after 50 of warm-up, under the state's own control
  (time per step, contact-updates per second; its memory is the peak above the
  resident size after the imports, numba's loading of the compiled kernels and the
  state's arrays included, and the arrays of the state alone);
- counts: qsgran.network.count (rank, h, k; frictional);
- tensor: qsgran.moduli.elastic_tensor;
- min_norm, load_factor: qsgran.rigid.solve(.., "min-norm") and load_factor along a
  deviatoric increment, on the admissible set of the state's own stress (mu = 0.3).
The exponent of each cost is the least-squares slope of log(time) against log(N) over
the sizes measured, of the wall and of the CPU time, and of the CPU time from N = 4000 up. Resumable: finished entries of bench/results/scaling.json are kept.
Writes bench/results/scaling.json and bench/figures/scaling.png.

Usage: python bench/scaling.py [--tasks dem counts tensor min_norm load_factor] [--states A D] [--sizes ...]
"""
import argparse
import json
import os
import subprocess
import sys
import time

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")  # before numpy is imported

import numpy as np

import report  # bench/report.py, beside this script

HERE = os.path.dirname(os.path.abspath(__file__))
WORK = os.path.join(HERE, "work")
# N -> (size of the prepared state, replicas per cell vector)
SOURCES = {500: (500, (1, 1, 1)), 2000: (500, (2, 2, 1)), 4000: (4000, (1, 1, 1)), 8000: (4000, (2, 1, 1)),
           16000: (4000, (2, 2, 1)), 32000: (4000, (2, 2, 2)), 64000: (4000, (4, 2, 2))}
MAX_N = {"dem": 64000, "counts": 32000, "tensor": 32000, "min_norm": 32000, "load_factor": 32000}
TASKS = tuple(MAX_N)
LARGE = 4000  # the asymptotic exponent is fitted from this size up


def memory_kb(field):
    """A field of /proc/self/status in kB (VmRSS: resident now, VmHWM: peak)."""
    with open("/proc/self/status") as handle:
        return next(int(line.split()[1]) for line in handle if line.startswith(field))


def load_state(workdir, state, n):
    """The DEM state of N grains: the prepared file of SOURCES[N] repeated; (Simulation of it, contacts, forces)."""
    from qsgran import io
    from qsgran.dem import Simulation
    from qsgran.replication import replicate
    size, reps = SOURCES[n]
    path = os.path.join(workdir, f"{state}_n{size}_seed0.h5")
    if not os.path.exists(path):
        raise SystemExit(f"scaling: {path} is missing; prepare it with bench/assembling.py or bench/finite_size.py")
    source = Simulation.from_record(io.load(path))
    contacts, forces = source.contacts_and_forces()
    if n == size:
        return source, contacts, forces
    packing, contacts, forces = replicate(source.packing, reps, contacts, forces)
    return Simulation(packing, source.law, control=source.control), contacts, forces


def task_call(task, sim, contacts, forces):
    """The timed call of a task (module docstring), returning a dict of its results."""
    from qsgran.moduli import elastic_tensor
    from qsgran.network import count
    from qsgran.rigid import admissible_set, load_factor, load_vector, solve
    if task == "dem":
        sim.run(50)
        steps = max(200, 10**6 // sim.packing.n)
        return lambda: {"steps": steps, "contact_updates": sim.run(steps)["contact_updates"]}
    if task == "counts":
        return lambda: {"h": int(count(sim.packing, contacts, forces, frictional=True, method="sparse").h)}
    if task == "tensor":
        return lambda: {"bulk": elastic_tensor(sim.packing, contacts, sim.law, forces).bulk}
    sigma = np.einsum("ca,cb->ab", forces.vectors(contacts), contacts.branch) / sim.packing.cell.volume
    problem = admissible_set(sim.packing, contacts, 0.3, stress=0.5 * (sigma + sigma.T))
    if task == "min_norm":
        return lambda: {"objective": float(solve(problem, "min-norm").objective)}
    p = np.trace(sigma) / 3
    direction = load_vector(problem.dofs, sim.packing, stress=np.diag([p, -p / 2, -p / 2]))
    return lambda: {"objective": float(load_factor(problem, direction).objective)}


def array_megabytes(obj, seen=None):
    """Megabytes of the numpy arrays reachable through an object's attributes (the DEM state's data)."""
    seen = set() if seen is None else seen
    if id(obj) in seen:
        return 0.0
    seen.add(id(obj))
    if isinstance(obj, np.ndarray):
        return obj.nbytes / 1e6
    children = vars(obj).values() if hasattr(obj, "__dict__") else obj if isinstance(obj, (list, tuple)) else ()
    return sum(array_megabytes(child, seen) for child in children)


def measure(task, state, n, workdir):
    """One measurement in this process: wall, CPU, peak memory above the resident size before the call."""
    import qsgran.moduli, qsgran.network, qsgran.rigid  # noqa: F401  (the imports out of the baseline)
    imported = memory_kb("VmRSS")
    sim, contacts, forces = load_state(workdir, state, n)
    call = task_call(task, sim, contacts, forces)
    before = imported if task == "dem" else memory_kb("VmRSS")
    wall, cpu = time.perf_counter(), time.process_time()
    out = call()
    wall, cpu = time.perf_counter() - wall, time.process_time() - cpu
    return {"task": task, "state": state, "n": n, "n_contacts": len(contacts), "wall_s": wall, "cpu_s": cpu,
            "rss_before_mb": before / 1e3, "peak_mb": memory_kb("VmHWM") / 1e3,
            "task_memory_mb": (memory_kb("VmHWM") - before) / 1e3, "load_average_1min": os.getloadavg()[0],
            **({"state_arrays_mb": array_megabytes(sim)} if task == "dem" else {}), **out}


def per_call(entry, clock="wall_s"):
    """Wall (or CPU, ``clock="cpu_s"``) time of a solve, or of 1000 DEM steps."""
    return entry[clock] * 1000 / entry["steps"] if entry["task"] == "dem" else entry[clock]


def exponent(entries, smallest=LARGE):
    """Least-squares slopes of log(time per call) against log(N), wall and CPU, over every size and over
    N >= ``smallest`` (where the costs are asymptotic), with the sizes used (on a shared machine the CPU
    time is the steadier of the two)."""
    done = sorted((e["n"], per_call(e), per_call(e, "cpu_s")) for e in entries if "wall_s" in e)
    if len(done) < 2:
        return None
    n = np.log([d[0] for d in done])
    large = np.array([d[0] >= smallest for d in done])
    out = {"exponent": float(np.polyfit(n, np.log([d[1] for d in done]), 1)[0]),
           "exponent_cpu": float(np.polyfit(n, np.log([d[2] for d in done]), 1)[0]), "sizes": [d[0] for d in done]}
    if large.sum() >= 2:
        out["exponent_cpu_large"] = float(np.polyfit(n[large], np.log([d[2] for d in done])[large], 1)[0])
    return out


def figure(entries):
    """CPU time of each task against N, log-log, one line per task and state, with the N and N^1.5 slopes."""
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(6.0, 4.4))
    for task, color in zip(TASKS, plt.cm.tab10.colors):
        for state, style in (("A", "o-"), ("D", "s--")):
            mine = sorted((e["n"], per_call(e, "cpu_s")) for e in entries if e["task"] == task
                          and e["state"] == state and "wall_s" in e)
            if mine:
                ax.loglog(*zip(*mine), style, color=color, ms=3, label=f"{task} {state}")
    n = np.array([500.0, 64000.0])
    for power, style in ((1.0, "k:"), (1.5, "k-.")):
        ax.loglog(n, 0.5 * (n / 500.0) ** power, style, lw=0.8, label=f"N^{power:g}")
    ax.set_xlabel("N")
    ax.set_ylabel("CPU time (s; DEM: per 1000 steps)")
    ax.legend(fontsize=6, ncol=2)
    report.save_figure(fig, "scaling")


def run_all(args, result):
    """Each (task, state, N) not yet in ``result`` in a child process, saving after each."""
    done = {(e["task"], e["state"], e["n"]) for e in result["entries"]}
    for task in args.tasks:
        for state in args.states:
            for n in [n for n in args.sizes if n <= MAX_N[task] and (task, state, n) not in done]:
                cmd = [sys.executable, __file__, "--measure", task, state, str(n), "--workdir", args.workdir]
                try:
                    child = subprocess.run(cmd, capture_output=True, text=True, timeout=args.timeout)
                    entry = (json.loads(child.stdout.strip().splitlines()[-1]) if child.returncode == 0 else
                             {"task": task, "state": state, "n": n, "error": child.stderr.strip()[-500:]})
                except subprocess.TimeoutExpired:
                    entry = {"task": task, "state": state, "n": n, "error": f"over {args.timeout} s"}
                print(json.dumps(entry), flush=True)
                result["entries"].append(entry)
                report.write(result, "scaling", path=args.output, echo=False)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--tasks", nargs="+", default=list(TASKS), choices=TASKS)
    parser.add_argument("--states", nargs="+", default=["A", "D"], choices=("A", "B", "C", "D"))
    parser.add_argument("--sizes", type=int, nargs="+", default=sorted(SOURCES), choices=sorted(SOURCES))
    parser.add_argument("--workdir", default=WORK)
    parser.add_argument("--timeout", type=float, default=1800.0, help="per measurement, s")
    parser.add_argument("--output", default=os.path.join(HERE, "results", "scaling.json"))
    parser.add_argument("--collect", action="store_true", help="measure nothing: the exponents and the figure "
                        "of the entries already in the output")
    parser.add_argument("--measure", nargs=3, metavar=("TASK", "STATE", "N"), help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.measure:
        task, state, n = args.measure
        print(json.dumps(measure(task, state, int(n), args.workdir)))
        return
    result = json.load(open(args.output)) if os.path.exists(args.output) else {"entries": []}
    if not args.collect:
        result["entries"] = [e for e in result["entries"] if "error" not in e]  # a failed entry is retried
        run_all(args, result)
    measured = sorted({(e["task"], e["state"]) for e in result["entries"]})   # this run's and earlier ones'
    result["exponents"] = {f"{t} {s}": exponent([e for e in result["entries"] if e["task"] == t and e["state"] == s])
                           for t, s in measured}
    figure(result["entries"])
    report.write(result, "scaling", path=args.output)


if __name__ == "__main__":
    main()
