#!/usr/bin/env python
"""Speed against error: the paper's sphere impact (clamped plate, to c1 t/H = T) at a ladder of resolutions,
each against a converged fine-grid reference run in the same invocation; or (``--exact``) the cone or wedge on a
half-space against the exact self-similar solution (``warpplate.self_similar``).

Errors (relative): the peak contact force max |F|, the contact radius S at the time of the peak force of the
reference, the largest tensile sigma_rr on the face over the run (its value), and the force history
(max over t of |F - F_ref| / max |F_ref|, the reference interpolated to each run's times). Wall time is the
median of ``--repeats`` runs of the whole simulation, as a user's run takes it: the graph captures included
(each run has a new Solver), the Solver's set-up and the kernels' loading not (made before the clock starts;
a warm-up run first).

    python benchmarks/speed_vs_error.py --device cpu --cells 10 14 20 28 40 --reference 80
    python benchmarks/speed_vs_error.py --device cuda --cells 10 14 20 28 40 56 --reference 112 --plot docs/figures/speed_vs_error.png
    python benchmarks/speed_vs_error.py --case cone --bottom halfspace --exact --cells 10 14 20 28 40 56 80

Errors against the exact solution: the force history max_t |F - F_exact| / max |F_exact|, the force at t_end,
the contact radius at t_end (|S - alpha t| / (alpha t); S is node-quantised, so this falls like h), and the
contact stress profile at t_end (max |sigma - s| / A over 0.1 a <= x <= 0.9 a, A the stress scale of the
solution, which is log-singular at x = 0).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time

import numpy as np


def run(case: str, bottom: str, cells: int, t_end: float, device: str, precision: str):
    from warpplate.scenes import paper_case, run_contact
    from warpplate.solver import Solver

    problem = paper_case(case, bottom, cells_per_h=cells, t_end=t_end, device=device, precision=precision)
    solver = Solver(problem)
    t0 = time.perf_counter()
    result, _ = run_contact(problem, solver=solver, profile_times=(t_end,))
    return result, time.perf_counter() - t0, solver.grid.points


def errors(r, ref) -> dict:
    k = int(np.argmax(np.abs(ref.force)))
    t_peak = ref.time[k]
    f_ref = np.interp(r.time, ref.time, ref.force)
    s_at = np.interp(t_peak, r.time, r.contact_radius)
    return {
        "peak force": abs(np.abs(r.force).max() / np.abs(ref.force).max() - 1.0),
        "force history": float(np.abs(r.force - f_ref).max() / np.abs(ref.force).max()),
        "radius at peak": abs(s_at / ref.contact_radius[k] - 1.0),
        "peak tension": abs(r.max_tension[0] / ref.max_tension[0] - 1.0),
    }


def exact_errors(r, sol) -> dict:
    t = r.time
    f = sol.force(t)
    last = r.profile_at(t[-1])["sigma_yy"] if r.profiles else None
    out = {
        "force history": float(np.abs(r.force - f).max() / np.abs(f).max()),
        "force at t_end": abs(r.force[-1] / f[-1] - 1.0),
        "radius at t_end": abs(r.contact_radius[-1] / sol.contact_radius(t[-1]) - 1.0),
    }
    if last is not None:
        x = r.x
        a = sol.contact_radius(t[-1])
        inside = (x >= 0.1 * a) & (x <= 0.9 * a)  # away from the log singularity at the axis and the edge
        exact = sol.stress(x[inside], t[-1])
        out["stress profile"] = float(np.abs(last[inside] - exact).max() / sol.amplitude)
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--case", default="sphere", choices=("sphere", "cone", "wedge"))
    ap.add_argument("--bottom", default="clamped", choices=("clamped", "free", "halfspace"))
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--cells", type=int, nargs="+", default=[10, 14, 20, 28, 40])
    ap.add_argument("--reference", type=int, default=80)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--precision", default="float64", choices=("float32", "float64"))
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--plot", default=None, help="write a PNG of error against wall time (needs matplotlib)")
    ap.add_argument("--exact", action="store_true", help="against the exact self-similar half-space solution "
                    "(cone or wedge, --bottom halfspace)")
    args = ap.parse_args(argv)
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
    import warp as wp

    from warpplate.device import select_device

    dev = select_device(args.device)
    print(f"speed against error: {args.case} on a {args.bottom} plate to c1 t/H = {args.t_end}, {args.precision}")
    print(f"device {dev.alias} ({dev.name if dev.is_cuda else platform.processor() or 'CPU'}), {os.cpu_count()} "
          f"cores here; warp {wp.__version__}, numpy {np.__version__}; wall = median of {args.repeats} runs")
    if args.exact:
        from warpplate.self_similar import paper_preset

        if args.case == "sphere" or args.bottom != "halfspace":
            ap.error("--exact needs --case cone or wedge and --bottom halfspace")
        sol = paper_preset(args.case)
        print(f"reference: the exact self-similar solution, alpha = {sol.alpha:.6f}, F = {sol.force(1.0):.7g} "
              f"t^{sol.force_power}")
    else:
        ref, ref_wall, ref_pts = run(args.case, args.bottom, args.reference, args.t_end, args.device, "float64")
        print(f"reference: {args.reference} cells/H (float64), {ref_pts} points, {len(ref.time)} steps, "
              f"{ref_wall:.2f} s; max |F| = {np.abs(ref.force).max():.6g}, peak tension {ref.max_tension[0]:.5g}")
    rows = []
    for cells in args.cells:
        run(args.case, args.bottom, cells, args.t_end, args.device, args.precision)  # warm-up
        walls = []
        for _ in range(args.repeats):
            r, wall, pts = run(args.case, args.bottom, cells, args.t_end, args.device, args.precision)
            walls.append(wall)
        e = exact_errors(r, sol) if args.exact else errors(r, ref)
        rows.append((cells, pts, len(r.time), statistics.median(walls), e))
    names = list(rows[0][4])
    head = f"{'cells/H':>7} {'points':>8} {'steps':>6} {'wall s':>8} | " + " | ".join(f"{n:>14}" for n in names)
    print(head)
    print("-" * len(head))
    for cells, pts, steps, wall, e in rows:
        print(f"{cells:>7} {pts:>8} {steps:>6} {wall:>8.3f} | " + " | ".join(f"{e[n]:>14.2e}" for n in names))
    for n in names:
        es = [r[4][n] for r in rows]
        orders = [np.log(es[k] / es[k + 1]) / np.log(rows[k + 1][0] / rows[k][0]) if es[k + 1] > 0 else np.nan
                  for k in range(len(es) - 1)]
        print(f"observed order, {n}: " + ", ".join(f"{o:.2f}" for o in orders))
    if args.plot:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, ax = plt.subplots(figsize=(6, 4.2))
        walls = [r[3] for r in rows]
        for n in names:
            ax.loglog(walls, [max(r[4][n], 1e-16) for r in rows], "o-", label=n)
        first = names[0]
        for r in rows:
            ax.annotate(f"{r[0]}", (r[3], r[4][first]), textcoords="offset points", xytext=(3, 3), fontsize=7)
        ax.set_xlabel(f"wall time per run [s] ({dev.alias})")
        ax.set_ylabel("relative error vs " + ("the exact solution" if args.exact else "reference"))
        ax.set_title(f"{args.case}, {args.bottom}, c1 t/H = {args.t_end}: error against time (labels: cells/H)",
                     fontsize=9)
        ax.grid(True, which="both", alpha=0.3)
        ax.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(args.plot, dpi=130)
        print(f"wrote {args.plot}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
