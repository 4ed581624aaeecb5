#!/usr/bin/env python
"""Where a whole run's wall time goes: one of the paper's contact cases (``scenes.run_contact``, as
``speed_vs_error.py`` times it: the Solver made before the clock starts) run under ``cProfile``, its time split
into the graph captures (``Solver._capture``), the graph launches, the host's reads of the device log
(``Solver.sync``), the blow-up checks (``Simulation._check``), the writers, and the rest of the host's loop;
beside the same run's steps as the device takes them (the run's step count times the captured step's time,
``Solver.advance`` of many steps on a warm solver). Each ``--graph-steps`` choice is run side by side in one
invocation (median of ``--repeats`` wall times, unprofiled; then one profiled run).

    python benchmarks/run_profile.py --device cuda --case sphere --cells 20 40 80 --graph-steps auto one
"""

from __future__ import annotations

import argparse
import cProfile
import os
import platform
import pstats
import statistics
import sys
import time

PARTS = (  # (column, (file name ending, function name)): the cumulative time of that function
    ("capture", ("warpplate/solver.py", "_capture")),
    ("launch", ("", "capture_launch")),
    ("sync", ("warpplate/solver.py", "sync")),
    ("check", ("warpplate/simulation.py", "_check")),
    ("write", ("warpplate/simulation.py", "write")),
)


def make(case: str, bottom: str, cells: int, t_end: float, device: str, precision: str, graph_steps: str):
    from warpplate.scenes import paper_case
    from warpplate.solver import GRAPH_STEPS, Solver

    problem = paper_case(case, bottom, cells_per_h=cells, t_end=t_end, device=device, precision=precision)
    solver = Solver(problem)
    solver.steps_per_graph = {"auto": solver.steps_per_graph, "many": GRAPH_STEPS, "one": (1,)}[graph_steps]
    return problem, solver


def timed_run(args, cells: int, graph_steps: str, profile: cProfile.Profile | None = None):
    """(wall s, summary, solver, capture s): the run, and the wall time inside ``Solver._capture`` (timed
    around each call, so unprofiled runs say it too)."""
    from warpplate.scenes import run_contact

    problem, solver = make(args.case, args.bottom, cells, args.t_end, args.device, args.precision, graph_steps)
    captures = []
    capture = solver._capture

    def timed_capture(*a, **k):
        t = time.perf_counter()
        try:
            return capture(*a, **k)
        finally:
            captures.append(time.perf_counter() - t)

    solver._capture = timed_capture
    t0 = time.perf_counter()
    if profile is not None:
        profile.enable()
    _, summary = run_contact(problem, solver=solver, profile_times=(args.t_end,))
    if profile is not None:
        profile.disable()
    return time.perf_counter() - t0, summary, solver, sum(captures)


def parts_of(profile: cProfile.Profile) -> dict[str, float]:
    """Cumulative seconds of each PARTS entry (summed over the functions that match, e.g. every writer's
    ``write``)."""
    stats = pstats.Stats(profile).stats
    return {column: sum(cum for (path, _, func), (_, _, _, cum, _) in stats.items()
                        if func == name and path.replace(os.sep, "/").endswith(ending))
            for column, (ending, name) in PARTS}


def device_steps(args, cells: int, steps: int) -> float:
    """Seconds the device takes for ``steps`` steps of the case as graphs of many steps replay them (a warm
    solver, the graphs captured before the clock starts; every step over the whole grid, the active region off,
    so that no capture falls in the timed block: an upper bound where the run's region grows): what the run
    would cost with no host overhead."""
    import warp as wp

    _, solver = make(args.case, args.bottom, cells, args.t_end, args.device, args.precision, "many")
    solver.use_active_region = False
    block = min(256, max(32, steps // 4))
    solver.advance(block)  # (captures; the contact starts)
    solver.sync()
    wp.synchronize_device(solver.device)
    t0 = time.perf_counter()
    solver.advance(block)
    wp.synchronize_device(solver.device)
    per_step = (time.perf_counter() - t0) / block
    return per_step * steps


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", default="sphere", choices=("sphere", "cone", "wedge"))
    ap.add_argument("--bottom", default="clamped", choices=("clamped", "free", "halfspace"))
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--cells", type=int, nargs="+", default=[20, 40])
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--precision", default="float64", choices=("float32", "float64"))
    ap.add_argument("--graph-steps", nargs="+", default=["auto"], choices=("auto", "many", "one"),
                    help="Solver.steps_per_graph: the solver's default, GRAPH_STEPS, or one step a graph")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
    import numpy as np
    import warp as wp

    from warpplate.device import select_device

    dev = select_device(args.device)
    print(f"run profile: {args.case} on a {args.bottom} plate to c1 t/H = {args.t_end}, {args.precision}")
    print(f"device {dev.alias} ({dev.name if dev.is_cuda else platform.processor() or 'CPU'}), {os.cpu_count()} "
          f"cores here; warp {wp.__version__}, numpy {np.__version__}, python {platform.python_version()}; "
          f"wall = median of {args.repeats} unprofiled runs")
    cols = [c for c, _ in PARTS]
    print(f"{'cells/H':>7} {'graphs':>6} {'points':>7} {'steps':>6} {'wall ms':>8} {'us/step':>8} {'captures':>8} "
          f"{'device ms':>9} | "
          + " ".join(f"{c + ' ms':>10}" for c in cols) + f" {'rest ms':>8}  (profiled run)")
    for cells in args.cells:
        for graph_steps in args.graph_steps:
            timed_run(args, cells, graph_steps)  # warm-up: modules loaded
            walls, caps = [], []
            for _ in range(args.repeats):
                wall, summary, solver, cap = timed_run(args, cells, graph_steps)
                walls.append(wall)
                caps.append(cap)
            prof = cProfile.Profile()
            pwall, _, _, _ = timed_run(args, cells, graph_steps, prof)
            parts = parts_of(prof)
            wall = statistics.median(walls)
            dev_s = device_steps(args, cells, summary.steps) if dev.is_cuda else float("nan")
            rest = pwall - sum(parts[c] for c in cols if c != "launch")
            print(f"{cells:>7} {graph_steps:>6} {solver.grid.points:>7} {summary.steps:>6} {1e3 * wall:>8.2f} "
                  f"{1e6 * wall / summary.steps:>8.1f} {1e3 * statistics.median(caps):>8.2f} {1e3 * dev_s:>9.2f} | "
                  + " ".join(f"{1e3 * parts[c]:>10.2f}" for c in cols) + f" {1e3 * rest:>8.2f}  ({1e3 * pwall:.2f})")
            if cells == args.cells[-1] and graph_steps == args.graph_steps[-1]:
                top = pstats.Stats(prof)
                top.sort_stats("tottime")
                print("\nthe last profiled run, its 12 costliest functions by own time:")
                top.print_stats(12)
    print("captures: the wall ms of the unprofiled runs inside Solver._capture (median); "
          "device ms: the run's steps as the device takes them (Solver.advance on a warm solver, graphs of many "
          "steps): the run's wall time with no host overhead; capture..write: cumulative time in the profiled "
          "run (launch: the graph launches, part of the loop); rest = profiled wall - capture - sync - check - "
          "write (the host's loop, the launches, the contact's set-up); profiling slows the host's Python")


if __name__ == "__main__":
    main()
