#!/usr/bin/env python
"""The saving of updating only the active region (Solver.active_region), side by side with the full update in one
run: for each scene, the fraction of point updates done (sum over steps of the region's area / the grid's), the
process CPU time of the run (all threads; median of --repeats, a warm-up run first), and the largest difference of the force history.

    python benchmarks/bench_active_region.py --cells 40 80 --repeats 3
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import numpy as np


def run(problem, active: bool):
    from warpplate.scenes import run_contact
    from warpplate.solver import Solver

    s = Solver(problem)
    s.use_active_region = active
    area = sum(np.prod(s.active_region(n)) for n in range(s.n_steps)) / (s.n_steps * s.grid.points)
    t0 = time.process_time()
    result, _ = run_contact(problem, solver=s)
    return result, time.process_time() - t0, area, s


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cells", type=int, nargs="+", default=[40, 80])
    ap.add_argument("--scenes", nargs="+", default=["sphere:halfspace", "sphere:clamped", "cone:halfspace"])
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--repeats", type=int, default=3)
    args = ap.parse_args(argv)
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
    import warp as wp

    from warpplate.device import select_device
    from warpplate.scenes import paper_case

    dev = select_device(args.device)
    print(f"active region vs full update, to c1 t/H = {args.t_end}; device {dev.alias} "
          f"({dev.name if dev.is_cuda else 'CPU'}), warp {wp.__version__}; process CPU time: median of {args.repeats}")
    head = (f"{'scene':>16} {'cells/H':>7} {'grid':>10} {'steps':>6} | {'updates':>8} | {'full s':>8} {'active s':>8} "
            f"{'speed-up':>8} | {'max dF/|F|':>10}")
    print(head)
    print("-" * len(head))
    for scene in args.scenes:
        case, bottom = scene.split(":")
        for cells in args.cells:
            p = paper_case(case, bottom, cells_per_h=cells, t_end=args.t_end, device=args.device)
            walls = {}
            for active in (False, True):
                run(p, active)  # warm-up (compilation, graph capture)
                times = []
                for _ in range(args.repeats):
                    res, wall, area, s = run(p, active)
                    times.append(wall)
                walls[active] = (statistics.median(times), res, area, s)
            full, act = walls[False], walls[True]
            dF = np.abs(act[1].force - full[1].force).max() / np.abs(full[1].force).max()
            g = act[3].grid
            print(f"{scene:>16} {cells:>7} {g.nx:>4}x{g.ny:<5} {act[3].n_steps:>6} | {100 * act[2]:>7.1f}% | "
                  f"{full[0]:>8.3f} {act[0]:>8.3f} {full[0] / act[0]:>8.2f} | {dF:>10.1e}", flush=True)
    print("updates: point updates of the active-region run / the full run's (the face sweeps shrink likewise)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
