#!/usr/bin/env python
"""Whole runs with and without device loops of steps (``Solver.device_runs``), side by side.

``Solver.advance`` can run pairs of steps in a device loop (``capture_while``): two host launches for a run
instead of one a step, for a capture of four steps per region size. Whether that pays depends on the host's
share of a step and on the run's length, so this times the paper's cases end to end (``run_contact``: set-up
excluded, capture included, as a user's run), loops off and on alternately, medians of ``--repeats``; the
results are compared bit for bit. ``--min-steps`` is ``solver.RUN_MIN_STEPS`` for the run (0: loops wherever
they fit; the solver's default captures a loop only where 512 steps remain at a size).

    python benchmarks/bench_device_runs.py --device cpu --min-steps 0
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

CASES = [("sphere", "clamped", 10, 5.0), ("sphere", "clamped", 20, 5.0), ("sphere", "clamped", 40, 5.0),
         ("cone", "halfspace", 10, 5.0), ("cone", "halfspace", 40, 5.0), ("sphere", "clamped", 40, 20.0)]


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--device", default="cpu", help="cpu or cuda")
    p.add_argument("--repeats", type=int, default=7)
    p.add_argument("--min-steps", type=int, default=None, help="RUN_MIN_STEPS for these runs (default: the solver's)")
    a = p.parse_args(argv)
    import numpy as np

    import warpplate.solver as solver_module
    from warpplate.scenes import paper_case, run_contact
    from warpplate.solver import Solver

    if a.min_steps is not None:
        solver_module.RUN_MIN_STEPS = a.min_steps
    print(f"device {a.device}; RUN_MIN_STEPS = {solver_module.RUN_MIN_STEPS}; wall of run_contact, median of "
          f"{a.repeats}, loops off / on alternately")
    print("| case | cells/H | t_end | steps | loops off | loops on | off / on | same history |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- |")
    for case, bottom, cells, t_end in CASES:
        problem = paper_case(case, bottom, cells_per_h=cells, t_end=t_end, device=a.device)
        times, forces = {False: [], True: []}, {}
        for _ in range(a.repeats):
            for loops in (False, True):
                s = Solver(problem)
                s.device_runs = loops
                t0 = time.perf_counter()
                run = run_contact(problem, solver=s)[0]
                times[loops].append(time.perf_counter() - t0)
                forces[loops] = run.force
        off, on = statistics.median(times[False]), statistics.median(times[True])
        same = np.array_equal(forces[False], forces[True])
        print(f"| {case} {bottom} | {cells} | {t_end} | {s.n_steps} | {off * 1e3:.1f} ms | {on * 1e3:.1f} ms | "
              f"{off / on:.2f} | {same} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
