"""Numerical stability on hard cases (issue 6): measurements with the real solver, printed as tables.

    python benchmarks/hard_cases.py --case incompressible          # 1a, 1b: energy and face sweeps, nu -> 1/2
    python benchmarks/hard_cases.py --case lamb --cells 20 40      # 1c: Lamb's problem at nu = 0.45, 0.49
    python benchmarks/hard_cases.py --case long --cells 8          # 2: long runs to c1 t/H = 100, random data
    python benchmarks/hard_cases.py --case impact --cells 10       # 3: sphere impact through separation
    python benchmarks/hard_cases.py --case thickness               # 4: H/R0 = 0.02 .. 10
    python benchmarks/hard_cases.py --case fast --cells 20         # 4: V/c1 = 0.1, 0.2, 0.3
    python benchmarks/hard_cases.py --case exact-sphere --cells 20 # 4: exact sphere vs paraboloid, S -> R0
    python benchmarks/hard_cases.py --case precision --cells 20    # 5: float32 vs float64
    python benchmarks/hard_cases.py --case dt                      # 6: stability limit by experiment
    python benchmarks/hard_cases.py --case all

Everything runs on the CPU in float64 unless stated (``--device`` to change). Units as in the README (H = 1,
c1 = 1, lambda + 2 mu = 1). docs/stability.md has the tables this printed and what they mean.
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time

import numpy as np

from warpplate.grid import Grid
from warpplate.problem import Drive, Indenter, Material, Numerics, Plate, Problem
from warpplate.scenes import lamb_problem, paper_case, run_contact, run_lamb
from warpplate.solver import Solver, face_relaxation, stable_time_step

DEVICE = "cpu"


# ---------------------------------------------------------------------------------------------------------------
# helpers
# ---------------------------------------------------------------------------------------------------------------
def plate(geometry, bottom, nu=0.25, cells=12, t_end=60.0, nx=25, cfl=0.9, dt=None, max_sweeps=None,
          precision="float64", face_solve="direct"):
    """A plate solver (top traction-free) on a short lateral extent (nx nodes; far edge fixed); ``max_sweeps``
    given: the faces swept (face_solve = "sweeps") with that limit."""
    if max_sweeps is not None:
        face_solve = "sweeps"
    p = Problem(material=Material(poisson=nu), plate=Plate(bottom=bottom), geometry=geometry, t_end=t_end,
                observe=1.0, numerics=Numerics(cells_per_h=cells, cfl=cfl, dt=dt, device=DEVICE,
                                               boundary_max_sweeps=max_sweeps, precision=precision,
                                               face_solve=face_solve))
    g = Grid.for_problem(p)
    return Solver(p, dataclasses.replace(g, nx=nx) if nx else g)


def gaussian_pulse(grid, xc=0.0, yc=0.5, sigma=0.1, amp=1e-3):
    x, y = grid.x[None, :], grid.y[:, None]
    g = np.exp(-((x - xc) ** 2 + (y - yc) ** 2) / (2 * sigma**2))
    return amp * (x - xc) * g, amp * g


def max_abs(s):
    u, w = s.displacement()
    return max(np.abs(u).max(), np.abs(w).max())


def free_run(s, every=5):
    """Step s to its end; returns dict: energy drift (rel. to the energy after step 1), sweeps mean/max, the
    times and max|u| samples."""
    s.step()
    ref = s.energy()["total"]
    sweeps = [s.last_sweeps]
    drift, times, amps = 0.0, [], []
    for n in range(1, s.n_steps):
        s.step()
        sweeps.append(s.last_sweeps)
        if n % every == 0:
            drift = max(drift, abs(s.energy()["total"] / ref - 1.0))
            times.append(s.state.time)
            amps.append(max_abs(s))
    return dict(drift=drift, sweeps_mean=float(np.mean(sweeps)), sweeps_max=int(max(sweeps)),
                times=np.array(times), amps=np.array(amps), steps=s.state.step, energy=ref)


def growth_rate(times, amps):
    """Slope of log max|u| against t (least squares over the second half: transients left out), per H/c1."""
    sel = times >= 0.5 * times[-1]
    return float(np.polyfit(times[sel], np.log(amps[sel]), 1)[0])


def table(header, rows):
    widths = [max(len(str(h)), *(len(str(r[i])) for r in rows)) for i, h in enumerate(header)]
    print("| " + " | ".join(str(h).ljust(w) for h, w in zip(header, widths)) + " |")
    print("| " + " | ".join("-" * w for w in widths) + " |")
    for r in rows:
        print("| " + " | ".join(str(c).ljust(w) for c, w in zip(r, widths)) + " |")
    print(flush=True)


# ---------------------------------------------------------------------------------------------------------------
# 1. nearly incompressible plates
# ---------------------------------------------------------------------------------------------------------------
def case_incompressible(args):
    """1a/1b: free vibration from a smooth pulse; energy drift and the face sweeps per step, nu -> 1/2.
    max_sweeps is raised to 100000 so the sweeps needed are measured, then compared with the default 500."""
    rows = []
    for nu in args.nu or (0.25, 0.45, 0.49, 0.499):
        k2 = Material(poisson=nu).k2
        for geometry in args.geometry:
            for bottom in ("free", "clamped"):
                for nx_h in args.widths:
                    t0 = time.perf_counter()
                    s = plate(geometry, bottom, nu, cells=args.cells[0], t_end=args.t_end,
                              nx=nx_h * args.cells[0] + 1, max_sweeps=100000)
                    s.set_initial(*gaussian_pulse(s.grid))
                    r = free_run(s)
                    rows.append((nu, f"{k2:.4g}", f"{face_relaxation(k2):.4f}", geometry, bottom,
                                 f"{nx_h} H ({s.grid.nx})", r["steps"], f"{r['drift']:.1e}",
                                 f"{r['sweeps_mean']:.1f}", r["sweeps_max"],
                                 "yes" if r["sweeps_max"] <= 500 else "NO",
                                 f"{time.perf_counter() - t0:.1f}"))
                    print(rows[-1], flush=True)
    table(("nu", "k2", "omega", "geometry", "bottom", "width (nx)", "steps", "energy drift", "sweeps mean",
           "sweeps max", "<= 500", "wall s"), rows)


def case_lamb(args):
    """1c: Lamb's problem (half-space, smooth disc/strip load a = 0.5 H, rise 0.5 H/c1, to c1 t/H = 2) against
    the exact solution at nu = 0.45, 0.49, with the sweeps per step."""
    rows = []
    for nu in args.nu or (0.25, 0.45, 0.49):
        k2 = Material(poisson=nu).k2
        for geometry in args.geometry:
            for cells in args.cells:
                t0 = time.perf_counter()
                p = lamb_problem(geometry, poisson=nu, cells_per_h=cells, device=DEVICE)
                p = dataclasses.replace(p, numerics=dataclasses.replace(p.numerics, face_solve="sweeps",
                                                                          boundary_max_sweeps=100000))
                cmp, summ = run_lamb(p)
                # the shortest shear wavelength the load makes: c2 x rise time (0.5 H/c1)
                lam_s = math.sqrt(k2) * 0.5
                rows.append((nu, geometry, cells, f"{lam_s * cells:.1f}", f"{cmp.error():.3e}",
                             f"{cmp.error(exclude_rayleigh=0.3):.3e}", f"{summ.sweeps_mean:.1f}",
                             summ.sweeps_max, f"{time.perf_counter() - t0:.1f}"))
                print(rows[-1], flush=True)
    table(("nu", "geometry", "cells/H", "cells per c2*t_rise", "error", "error w/o Rayleigh", "sweeps mean",
           "sweeps max", "wall s"), rows)


# ---------------------------------------------------------------------------------------------------------------
# 2. long runs
# ---------------------------------------------------------------------------------------------------------------
def case_long(args):
    """2: clamped and free plates from a small random disturbance to c1 t/H = 100: energy drift and the
    growth rate of log max|u| (fitted over the second half). ``near axis``: the random field times
    exp(-r^2 / (2 (0.15 H)^2)), axisymmetric."""
    rows = []
    cells = args.cells[0]
    for nu in args.nu or (0.25, 0.49):
        for geometry, where in (("plane", "everywhere"), ("axisymmetric", "everywhere"),
                                ("axisymmetric", "near axis")):
            if geometry not in args.geometry:
                continue
            for bottom in ("clamped", "free"):
                t0 = time.perf_counter()
                s = plate(geometry, bottom, nu, cells=cells, t_end=args.t_end, nx=args.widths[0] * cells + 1,
                          max_sweeps=100000)
                rng = np.random.default_rng(6)
                u0, w0 = (1e-6 * rng.standard_normal(s.grid.shape) for _ in range(2))
                if where == "near axis":
                    env = np.exp(-(s.grid.x[None, :] ** 2 + 0 * s.grid.y[:, None]) / (2 * 0.15**2))
                    u0, w0 = u0 * env, w0 * env
                s.set_initial(u0, w0)
                a0 = max_abs(s)
                r = free_run(s)
                rate = growth_rate(r["times"], r["amps"])
                rows.append((nu, geometry, where, bottom, cells, s.grid.nx, r["steps"], f"{r['drift']:.1e}",
                             f"{rate:+.1e}", f"{r['amps'].max() / a0:.2f}", f"{r['amps'][-1] / a0:.2f}",
                             r["sweeps_max"], f"{time.perf_counter() - t0:.1f}"))
                print(rows[-1], flush=True)
    table(("nu", "geometry", "disturbance", "bottom", "cells/H", "nx", "steps", "energy drift",
           "d log|u|max / dt", "max|u| / start (max)", "(end)", "sweeps max", "wall s"), rows)


# ---------------------------------------------------------------------------------------------------------------
# 3. impact through separation; 4. thin/thick, fast, exact sphere; 5. precision
# ---------------------------------------------------------------------------------------------------------------
def impact(problem, stop_at_separation=True):
    """run_contact with the total energy (plate + (1/2) m v^2) recorded after every step."""
    s = Solver(problem)
    energy = []
    advance = s.advance

    def advance_and_record(steps):  # one step at a time, each followed by its energy
        for _ in range(steps):
            if s.stopped:
                break
            advance(1)
            energy.append(s.energy()["total"])

    s.advance = advance_and_record  # this instance only
    t0 = time.perf_counter()
    run, summ = run_contact(problem, solver=s, stop_at_separation=stop_at_separation)
    wall = time.perf_counter() - t0
    m = problem.drive.mass
    total = np.array(energy) + (0.5 * m * run.velocity**2 if m else 0.0)
    return run, summ, total, wall


def impact_row(label, problem, run, total, wall):
    m, V = problem.drive.mass, problem.drive.velocity
    e0 = 0.5 * m * V * V
    gone = np.nonzero(run.outcome == "separated")[0]
    duration = f"{run.time[gone[0]]:.3f}" if gone.size else f"> {run.time[-1]:.3g}"
    reb = run.rebound_velocity
    touched = run.contact_radius > 0
    accepted_tension = int(np.sum(run.tension[touched] > 0))
    kmax = int(np.argmin(run.force))
    return (label, problem.numerics.cells_per_h, len(run.time), duration,
            f"{-run.force.min():.4g}", f"{run.time[kmax]:.3g}", f"{run.contact_radius.max():.3g}",
            f"{run.penetration.max():.4g}", f"{reb / V:+.4f}" if reb is not None else "-",
            f"{run.max_tension[0]:.3e} (r {run.max_tension[1]:.2f}, t {run.max_tension[2]:.2f})",
            f"{np.abs(total / e0 - 1).max():.1e}", f"{1 - (total[-1] - 0.5 * m * run.velocity[-1] ** 2) / e0:.3f}",
            int(run.trials.max()), int(np.sum(run.outcome == "chatter")), accepted_tension,
            f"{wall:.1f}")


IMPACT_HEADER = ("case", "cells/H", "steps", "contact duration", "max |F|", "t(Fmax)", "max S", "max p",
                 "rebound v/V", "max tensile sigma_rr", "max |E/E0 - 1|", "sphere share of E0 at end",
                 "trials max", "chatter", "tension>0", "wall s")


def case_impact(args):
    """3: the paper's sphere (paraboloid R0 = 5, m = R0^3, V = 0.05, nu = 1/4) through separation."""
    rows = []
    for cells in args.cells:
        for bottom in ("halfspace", "clamped", "free"):
            p = paper_case("sphere", bottom, cells_per_h=cells, t_end=args.t_end, device=DEVICE,
                           observe=args.observe)
            run, summ, total, wall = impact(p)
            rows.append(impact_row(bottom, p, run, total, wall))
            print(rows[-1], flush=True)
    table(IMPACT_HEADER, rows)


# sphere impacts over H/R0 = 0.02 .. 10: (R0, V, m, cells/H, t_end, observe). The mass makes the contact
# radius a few tenths of R0 (m = R0^3, the paper's density, except R0 = 50 where the plate, not the
# half-space, sets the stiffness: m = 40 gives p_max ~ 0.1 H on the clamped plate, a ~ 3 H).
THICKNESS = {
    50.0: (0.05, 40.0, 10, 12.0, 8.0),
    5.0: (0.05, 125.0, 10, 30.0, 4.5),
    0.5: (0.05, 0.125, 60, 3.5, 0.5),
    0.1: (0.05, 0.001, 200, 0.8, 0.1),
}


def case_thickness(args):
    rows = []
    for R in args.radii or THICKNESS:
        V, m, cells, t_end, observe = THICKNESS[R]
        cells = args.cells_override or cells
        for bottom in args.bottoms:
            p = Problem(material=Material(poisson=0.25), plate=Plate(bottom=bottom), geometry="axisymmetric",
                        t_end=t_end, observe=observe, indenter=Indenter("paraboloid", radius=R),
                        drive=Drive(velocity=V, mass=m), numerics=Numerics(cells_per_h=cells, device=DEVICE))
            try:
                run, summ, total, wall = impact(p)
            except Exception as e:  # report, do not hide
                rows.append((f"H/R0 {1 / R:g} {bottom}", cells, "FAILED", type(e).__name__, str(e)[:80]))
                print(rows[-1], flush=True)
                continue
            row = impact_row(f"H/R0 {1 / R:g} {bottom}", p, run, total, wall)
            rows.append(row + (f"{run.contact_radius.max() * cells:.0f}",))
            print(rows[-1], flush=True)
    table(IMPACT_HEADER + ("cells in max S",), rows)


def case_fast(args):
    """4: fast impacts of the paper's sphere on a half-space, V/c1 = 0.1, 0.2, 0.3 (the edge of the
    intersection S0 = sqrt(2 R0 p) moves faster than c1 until t = R0 V / 2), to c1 t/H = t_end (not to
    separation)."""
    rows = []
    for V in (0.05, 0.1, 0.2, 0.3):
        for cells in args.cells:
            base = paper_case("sphere", "halfspace", cells_per_h=cells, t_end=args.t_end, device=DEVICE)
            p = dataclasses.replace(base, drive=Drive(velocity=V, mass=base.drive.mass),
                                    observe=1.3 * math.sqrt(2 * 5.0 * V * args.t_end))
            run, summ, total, wall = impact(p, stop_at_separation=False)
            ds = np.diff(run.contact_radius)
            jumps = int(np.max(np.rint(ds * cells)))
            shrink = int(np.sum(ds < 0))
            rows.append((V, cells, f"{5.0 * V / 2:.3f}", len(run.time), int(run.trials.max()),
                         f"{run.trials.mean():.2f}", int(np.sum(run.outcome == "chatter")),
                         int(np.sum(run.tension[run.contact_radius > 0] > 0)), jumps, shrink,
                         f"{np.abs(total / (0.5 * p.drive.mass * V * V) - 1).max():.1e}",
                         f"{-run.force.min():.4g}", f"{wall:.1f}"))
            print(rows[-1], flush=True)
    table(("V/c1", "cells/H", "supersonic until t", "steps", "trials max", "trials mean", "chatter",
           "tension>0", "largest edge jump (nodes/step)", "steps where S shrinks", "max |E/E0 - 1|",
           "max |F|", "wall s"), rows)


def case_exact_sphere(args):
    """4: exact sphere against paraboloid (R0 = 1) pressed at constant speed V = 0.05 into a half-space to
    p = 0.8 R0 (t_end = 16), where the geometric contact radius sqrt(R0^2 - (R0 - p)^2) -> 0.98 R0."""
    rows, runs = [], {}
    R, V, t_end = 1.0, 0.05, args.t_end
    for shape in ("paraboloid", "sphere"):
        for cells in args.cells:
            p = Problem(material=Material(poisson=0.25), plate=Plate(bottom=args.bottoms[0]),
                        geometry="axisymmetric", t_end=t_end, observe=1.25 * max(R, math.sqrt(2 * R * V * t_end)),
                        indenter=Indenter(shape, radius=R), drive=Drive(velocity=V),
                        numerics=Numerics(cells_per_h=cells, device=DEVICE))
            t0 = time.perf_counter()
            run, summ = run_contact(p)
            runs[shape, cells] = run
            rows.append((shape, cells, len(run.time), int(run.trials.max()), f"{run.trials.mean():.2f}",
                         int(np.sum(run.outcome == "chatter")),
                         int(np.sum(run.tension[run.contact_radius > 0] > 0)),
                         f"{run.contact_radius.max():.3f}", f"{-run.force.min():.4g}",
                         f"{summ.sweeps_max}", f"{time.perf_counter() - t0:.1f}"))
            print(rows[-1], flush=True)
    table(("shape", "cells/H", "steps", "trials max", "trials mean", "chatter", "tension>0", "max S / R0",
           "max |F|", "sweeps max", "wall s"), rows)
    for cells in args.cells:
        a, b = runs["paraboloid", cells], runs["sphere", cells]
        print(f"cells {cells}: F_sphere / F_paraboloid at p/R0 =", ", ".join(
            f"{q}: {b.force[np.argmin(np.abs(b.penetration - q * R))] / a.force[np.argmin(np.abs(a.penetration - q * R))]:.3f}"
            for q in (0.1, 0.2, 0.4, 0.6, 0.8)))
        print(f"cells {cells}: S_sphere, S_paraboloid at p/R0 =", ", ".join(
            f"{q}: {b.contact_radius[np.argmin(np.abs(b.penetration - q * R))]:.3f}, "
            f"{a.contact_radius[np.argmin(np.abs(a.penetration - q * R))]:.3f}" for q in (0.2, 0.4, 0.6, 0.8)))


def case_precision(args):
    """5: float32 against float64, the paper's sphere impact (clamped, and half-space) through separation."""
    rows = []
    for cells in args.cells:
        for bottom in args.bottoms:
            res = {}
            for prec in ("float64", "float32"):
                p = paper_case("sphere", bottom, cells_per_h=cells, t_end=args.t_end, device=DEVICE,
                               precision=prec)
                res[prec] = impact(p)
            (r64, s64, e64, w64), (r32, s32, e32, w32) = res["float64"], res["float32"]
            n = min(len(r64.time), len(r32.time))
            fs = np.abs(r64.force).max()
            dF = np.abs(r64.force[:n] - r32.force[:n]).max() / fs
            dS = np.abs(r64.contact_radius[:n] - r32.contact_radius[:n]).max() * cells
            nS = int(np.sum(r64.contact_radius[:n] != r32.contact_radius[:n]))
            v64, v32 = r64.rebound_velocity, r32.rebound_velocity
            m, V = r64.problem.drive.mass, r64.problem.drive.velocity
            e0 = 0.5 * m * V * V
            rows.append((bottom, cells, len(r64.time), len(r32.time), f"{dF:.1e}", f"{dS:.0f} ({nS} steps)",
                         f"{v64 / V:.5f}" if v64 else "-", f"{v32 / V:.5f}" if v32 else "-",
                         f"{abs(v32 - v64) / V:.1e}" if (v32 and v64) else "-",
                         f"{np.abs(e64 / e0 - 1).max():.1e}", f"{np.abs(e32 / e0 - 1).max():.1e}",
                         f"{s64.sweeps_mean:.1f} / {s32.sweeps_mean:.1f}", f"{w64:.1f} / {w32:.1f}"))
            print(rows[-1], flush=True)
    table(("bottom", "cells/H", "steps f64", "steps f32", "max |dF| / max|F|", "max |dS| (cells)",
           "rebound f64", "rebound f32", "|dv|/V", "energy err f64", "energy err f32", "sweeps/step f64/f32",
           "wall s f64/f32"), rows)


# ---------------------------------------------------------------------------------------------------------------
# 6. the time step
# ---------------------------------------------------------------------------------------------------------------
def case_dt(args):
    """6: random initial data at dt = factor x dt_limit (forced after construction, bypassing the refusal):
    growth of max|u| over ``--steps`` steps. 'unstable' = growth > 100."""
    rows = []
    factors = args.factors
    for nu in args.nu or (0.25, 0.49):
        k2 = Material(poisson=nu).k2
        for geometry in args.geometry:
            for bottom in args.bottoms:
                s = plate(geometry, bottom, nu, cells=args.cells[0], t_end=1.0, nx=2 * args.cells[0] + 1,
                          max_sweeps=100000)
                limit, vn = s.dt_limit, stable_time_step(s.grid.h, k2)
                growth = []
                for f in factors:
                    rng = np.random.default_rng(2024)
                    s.set_initial(rng.standard_normal(s.grid.shape), rng.standard_normal(s.grid.shape))
                    s.dt = f * limit
                    s._dt2 = s.dtype(s.dt**2)
                    a0 = max_abs(s)
                    g = 1.0
                    for n in range(args.steps):
                        s.step()
                        if n % 20 == 19:
                            g = max_abs(s) / a0
                            if not np.isfinite(g) or g > 1e12:
                                break
                    growth.append(g)
                stable = [f for f, g in zip(factors, growth) if np.isfinite(g) and g < 100]
                first_bad = next((f for f, g in zip(factors, growth) if not (np.isfinite(g) and g < 100)), None)
                rows.append((nu, geometry, bottom, f"{limit / vn:.5f}",
                             " ".join(f"{f:g}:{g:.1e}" for f, g in zip(factors, growth)),
                             f"{max(stable):g}" if stable else "none", f"{first_bad:g}" if first_bad else "> all"))
                print(rows[-1], flush=True)
    table(("nu", "geometry", "bottom", "dt_limit / von Neumann", "factor: growth of max|u|",
           "largest stable factor", "first unstable"), rows)


CASES = {"incompressible": case_incompressible, "lamb": case_lamb, "long": case_long, "impact": case_impact,
         "thickness": case_thickness, "fast": case_fast, "exact-sphere": case_exact_sphere,
         "precision": case_precision, "dt": case_dt}
DEFAULTS = {  # per-case defaults of --cells, --t-end
    "incompressible": ([12], 60.0), "lamb": ([20, 40], None), "long": ([8], 100.0), "impact": ([10], 40.0),
    "thickness": ([None], None), "fast": ([20], 2.0), "exact-sphere": ([20], 16.0),
    "precision": ([20], 35.0), "dt": ([12], None),
}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--case", nargs="+", default=["all"], choices=["all", *CASES])
    ap.add_argument("--cells", nargs="+", type=int, help="cells per H (per case default)")
    ap.add_argument("--t-end", type=float, help="c1 t/H (per case default)")
    ap.add_argument("--nu", nargs="+", type=float, help="Poisson's ratios (per case default)")
    ap.add_argument("--geometry", nargs="+", default=["plane", "axisymmetric"])
    ap.add_argument("--bottoms", nargs="+", default=["clamped", "free"])
    ap.add_argument("--widths", nargs="+", type=int, default=[2], help="lateral extent in H (plates)")
    ap.add_argument("--radii", nargs="+", type=float, help="thickness: R0/H values (of 50, 5, 0.5, 0.1)")
    ap.add_argument("--cells-override", type=int, help="thickness: one resolution for every R0")
    ap.add_argument("--observe", type=float, help="impact: observed region (default: paper_case's)")
    ap.add_argument("--factors", nargs="+", type=float, default=[1.0, 1.002, 1.005, 1.01, 1.02, 1.03])
    ap.add_argument("--steps", type=int, default=400, help="dt: steps per factor")
    ap.add_argument("--device", default="cpu")
    args = ap.parse_args(argv)
    global DEVICE
    DEVICE = args.device
    names = list(CASES) if "all" in args.case else args.case
    cells, t_end = args.cells, args.t_end
    for name in names:
        args.cells = cells or DEFAULTS[name][0]
        args.t_end = t_end or DEFAULTS[name][1]
        print(f"== {name} (cells {args.cells}, t_end {args.t_end})", flush=True)
        t0 = time.perf_counter()
        CASES[name](args)
        print(f"-- {name}: {time.perf_counter() - t0:.1f} s\n", flush=True)


if __name__ == "__main__":
    main()
