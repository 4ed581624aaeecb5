"""The exact self-similar wedge and cone half-space solutions against the FD solver (docs/verification.md).

    python benchmarks/self_similar.py                    # exact values, quadrature convergence, superposition check
    python benchmarks/self_similar.py --cells 20 40 80 160   # and the FD half-space presets at these resolutions
    python benchmarks/self_similar.py --no-superposition --fast-cells 20 40 80   # faster drives, alpha -> c_R

Everything exact comes from warpplate.self_similar (numpy only); the FD runs are
``run_contact(paper_case(case, "halfspace", cells_per_h=n, t_end=5, device="cpu"))``, nothing tuned.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from warpplate import self_similar as ss


def exact_block(nodes_list=(4, 6, 8, 12, 16)) -> None:
    print("Exact solution (warpplate.self_similar), k2 = (c2/c1)^2, speeds in c1")
    for case in ("wedge", "cone"):
        s = ss.paper_preset(case)
        unit = "t" if s.force_power == 1 else "t^2"
        print(f"  {case:5s} k2 = {s.k2:.6f} V = {s.speed:.6f} tan theta = {s.tan_theta}: alpha = {s.alpha:.8f} "
              f"= {s.alpha / s.c2:.6f} c2, C_F = {s.force_coefficient:.8f} (F = C_F {unit}), "
              f"s(eta) = -{s.amplitude:.6f} arccosh(1/|eta|), S0/S = V/(alpha tan theta) = "
              f"{s.geometric_edge_speed / s.alpha:.6f}, c_R = {s.rayleigh_speed / s.c2:.6f} c2")
    print("Quadrature convergence (Gauss nodes per unit panel in asinh u): alpha")
    for case in ("wedge", "cone"):
        ref = ss.paper_preset(case, nodes=32).alpha
        row = "  ".join(f"{n}: {ss.paper_preset(case, nodes=n).alpha - ref:+.1e}" for n in nodes_list)
        print(f"  {case:5s} alpha(32 nodes) = {ref:.15f}; alpha(n) - alpha(32): {row}")


def superposition_block(nodes_list=(12, 24, 48)) -> None:
    print("Superposition of Lamb/Pekeris Heaviside responses (warpplate.analytic) at t = 1: (w - f)/V, "
          "f = V - |x| tan theta")
    s = ss.paper_preset("wedge")
    xe = np.array([0.0, 0.25, 0.5, 0.75, 0.95, 1.05, 1.5, 2.0])
    for n in nodes_list:
        t0 = time.perf_counter()
        w = ss.superposed_displacement(s, xe * s.alpha, nodes=n, arc_nodes=n)
        d = (w - (s.speed - xe * s.alpha * s.tan_theta)) / s.speed
        print(f"  wedge nodes {n:2d} ({time.perf_counter() - t0:.1f} s): " +
              "  ".join(f"x/a={e:.2f}: {v:+.2e}" for e, v in zip(xe, d)))
    c = ss.paper_preset("cone")
    for n in nodes_list:
        w = ss.superposed_displacement(c, nodes=n, arc_nodes=n)[0]
        print(f"  cone  nodes {n:2d}: r = 0: (w - V)/V = {(w - c.speed) / c.speed:+.2e}")


def fd_block(cells_list, t_end: float) -> None:
    from warpplate.scenes import paper_case, run_contact

    print(f"FD half-space presets against the exact solution (CPU, float64, c1 t/H up to {t_end})")
    print("  F/t^n: mean and max |rel. error| over steps with t >= t_end/2; alpha_fit = sum(S t)/sum(t^2) over "
          "t >= 1; max|S - alpha t| over t >= 1 in cells h; profile: max |sigma - s|/A over 0.25 <= eta <= 0.9 "
          "at t_end")
    for case in ("wedge", "cone"):
        ex = ss.paper_preset(case)
        n = ex.force_power
        for cells in cells_list:
            t0 = time.perf_counter()
            run, _ = run_contact(paper_case(case, "halfspace", cells_per_h=cells, t_end=t_end, device="cpu"),
                                 profile_times=(t_end,))
            wall = time.perf_counter() - t0
            t, F, S = run.time, run.force, run.contact_radius
            late = t >= 0.5 * t_end
            rel = F[late] / t[late] ** n / ex.force_coefficient - 1.0
            sel = t >= 1.0
            a_fit = np.sum(S[sel] * t[sel]) / np.sum(t[sel] ** 2)
            dev = np.abs(S[sel] - ex.alpha * t[sel]).max() * cells
            eta = run.x / (ex.alpha * t_end)
            m = (eta >= 0.25) & (eta <= 0.9)
            prof = np.abs(run.profile_at(t_end)["sigma_yy"][m] - ex.contact_stress(eta[m])).max() / ex.amplitude
            print(f"  {case:5s} {cells:4d} cells/H: F/t^{n} mean {F[late].dot(t[late] ** -n) / late.sum():.7f} "
                  f"(exact {ex.force_coefficient:.7f}, {np.mean(rel):+.4%}), max {np.abs(rel).max():.3%}; "
                  f"alpha_fit {a_fit:.5f} ({a_fit / ex.alpha - 1:+.3%}), S(t_end)/t_end {S[-1] / t[-1]:.5f}, "
                  f"max|S - alpha t| {dev:.2f} h; profile {prof:.4f}; {wall:.1f} s")


def fast_block(cells_list, t_end: float = 3.0) -> None:
    """Faster drives than the paper's: V chosen so that alpha = 0.7 c2 and 0.85 c2 (where S0/S < 1)."""
    import math

    from warpplate.problem import Drive, Indenter, Material, Numerics, Plate, Problem
    from warpplate.scenes import run_contact

    print(f"Faster drives (half-space, tan theta = 0.1, c1 t/H to {t_end}): F/t^n mean over t >= t_end/2, "
          "alpha_fit over t >= 1")
    for geom, mat, shape in (("plane", Material.from_speed_ratio(0.3), "wedge"),
                             ("axisymmetric", Material(poisson=0.25), "cone")):
        c2 = math.sqrt(mat.k2)
        for a_c2 in (0.7, 0.85):
            v = ss.penetration_speed(a_c2 * c2, geom, k2=mat.k2, tan_theta=0.1)
            ex = ss.solve(geom, k2=mat.k2, speed=v, tan_theta=0.1)
            n = ex.force_power
            for cells in cells_list:
                p = Problem(material=mat, plate=Plate(bottom="halfspace"), geometry=geom, t_end=t_end,
                            observe=1.3 * max(ex.alpha, v / 0.1) * t_end, indenter=Indenter(shape, tan_theta=0.1),
                            drive=Drive(velocity=v), numerics=Numerics(cells_per_h=cells, device="cpu"))
                run, _ = run_contact(p)
                t, F, S = run.time, run.force, run.contact_radius
                late, sel = t >= 0.5 * t_end, t >= 1.0
                fm = np.mean(F[late] / t[late] ** n)
                a_fit = np.sum(S[sel] * t[sel]) / np.sum(t[sel] ** 2)
                print(f"  {shape:5s} V/c2 = {v / c2:.4f} (exact alpha = {a_c2} c2, S0/S = "
                      f"{ex.geometric_edge_speed / ex.alpha:.4f}) {cells:3d} cells/H: F/t^{n} {fm:.6f} (exact "
                      f"{ex.force_coefficient:.6f}, {fm / ex.force_coefficient - 1:+.3%}), "
                      f"alpha_fit {a_fit / c2:.4f} c2 "
                      f"({a_fit / ex.alpha - 1:+.2%})")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--cells", type=int, nargs="*", default=[], help="FD resolutions (cells/H) to compare")
    ap.add_argument("--t-end", type=float, default=5.0)
    ap.add_argument("--fast-cells", type=int, nargs="*", default=[],
                    help="also run faster drives (alpha = 0.7, 0.85 c2) at these cells/H")
    ap.add_argument("--no-superposition", action="store_true")
    args = ap.parse_args()
    exact_block()
    if not args.no_superposition:
        superposition_block()
    if args.cells:
        fd_block(args.cells, args.t_end)
    if args.fast_cells:
        fast_block(args.fast_cells)


if __name__ == "__main__":
    main()
