#!/usr/bin/env python
"""What an absorbing layer (Problem.absorbing) costs and moves: the paper's sphere impact on a half-space through
separation (tens of H/c1), causality-sized domain against domains ended by a damping layer, side by side in one
run, with the discretisation error (the same causality-sized run at twice the resolution) for scale.

    python benchmarks/absorbing_layer.py --cells 10 --t-end 30
"""

from __future__ import annotations

import argparse
import dataclasses
import os
import sys
import time

import numpy as np


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cells", type=int, default=10)
    ap.add_argument("--t-end", type=float, default=30.0)
    ap.add_argument("--layers", nargs="+", default=["5:2", "5:4", "7:4", "5:8", "9:8"],
                    help="extent:width pairs (H)")
    ap.add_argument("--reflections", type=float, nargs="+", default=[1e-3, 1e-1, 3e-1],
                    help="AbsorbingLayer.reflection values (each layer with each)")
    args = ap.parse_args(argv)
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
    from warpplate.problem import AbsorbingLayer
    from warpplate.scenes import paper_case, run_contact
    from warpplate.solver import Solver

    def run(p):
        s = Solver(p)
        t0 = time.process_time()
        r, _ = run_contact(p, solver=s, stop_at_separation=True)
        return r, time.process_time() - t0, s.grid

    base = paper_case("sphere", "halfspace", cells_per_h=args.cells, t_end=args.t_end, device="cpu")
    run(base)  # warm-up
    ref, t_ref, g_ref = run(base)
    fine, _, _ = run(paper_case("sphere", "halfspace", cells_per_h=2 * args.cells, t_end=args.t_end, device="cpu"))
    scale = np.abs(ref.force).max()
    disc = np.abs(ref.force - np.interp(ref.time, fine.time, fine.force)).max() / scale
    print(f"sphere impact on a half-space, {args.cells} cells/H, to separation (t_end {args.t_end}); CPU process time")
    print(f"causality-sized: grid {g_ref.nx} x {g_ref.ny}, separation at c1 t/H = {ref.time[-1]:.3f}, rebound "
          f"{ref.rebound_velocity:.4f}, {t_ref:.2f} s; discretisation error (vs {2 * args.cells} cells/H): max |dF| / "
          f"max |F| = {disc:.2e}")
    head = f"{'extent':>6} {'width':>5} {'grid':>9} {'cost':>6} | {'max dF/|F|':>10} {'/ discr.':>8} | {'separation':>10} {'rebound':>8}"
    print(head)
    print("-" * len(head))
    for reflection in args.reflections:
        print(f"reflection {reflection:g}")
        for item in args.layers:
            ext, wid = (float(v) for v in item.split(":"))
            p = dataclasses.replace(base, absorbing=AbsorbingLayer(extent=ext, width=wid, reflection=reflection))
            run(p)  # warm-up: compile the layer's kernels, capture its graphs
            r, t, g = run(p)
            n = min(len(r.time), len(ref.time))
            d = np.abs(r.force[:n] - ref.force[:n]).max() / scale
            print(f"{ext:>6.1f} {wid:>5.1f} {g.nx:>4}x{g.ny:<4} {t / t_ref:>6.3f} | {d:>10.2e} {d / disc:>8.1f} | "
                  f"{r.time[-1]:>10.3f} {r.rebound_velocity:>8.4f}", flush=True)
    print("cost: process time / the causality-sized run's; dF over the common steps")
    return 0


if __name__ == "__main__":
    sys.exit(main())
