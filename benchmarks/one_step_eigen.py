"""Eigenvalues of the scheme's one-step operator on small grids (issue 6, stability).

    python benchmarks/one_step_eigen.py                       # 12 x 10 nodes, nu = 0.25 and 0.49, all four plates
    python benchmarks/one_step_eigen.py --nx 24 --cells 15    # a larger grid (24 x 16)
    python benchmarks/one_step_eigen.py --case axis --nu 0.25 0.4 0.43 0.44 0.45 0.46 0.47 0.49
                                        # dt_limit of a wide grid against the axis mode of deep grids
    python benchmarks/one_step_eigen.py --case direct --nu 0.25 0.44 0.45 0.47
                                        # real grids at 40 cells/H, cfl = 1, random data: does max|u| grow?

The full three-level scheme is linear in the state (u^n, u^{n-1}) when the top face is traction-free and no
indenter touches it: one ``Solver.step()`` is the interior update followed by the red-black Gauss-Seidel solve of
the massless face rows. The face rows at level n are therefore functions of the interior at level n, and the
state is the interior (non-face, non-Dirichlet) degrees of freedom x at two levels; u on the axis / mirror column
(always 0) is left out too. The operator

    T: (x^n, x^{n-1}) -> (x^{n+1}, x^n)

is built column by column: the unit vector is written into ``solver.state`` (u, w at level n and u_prev, w_prev at
level n-1, faces then solved to ``boundary_tol`` = 1e-14 with ``Solver.solve_surfaces``), ``Solver.step()`` is
applied and the interior of the new level is read back with ``Solver.displacement()``. Everything is float64 on
the CPU, at dt = the solver's own ``dt_limit`` (``Numerics(dt=dt_limit)``).

From the columns with x^{n-1} = 0 the semi-discrete operator A = M^-1 K (faces condensed) follows,
x^{n+1} = 2 x^n - x^{n-1} - dt^2 A x^n, so K = M A (M = ``Solver.node_mass()`` on the DOFs) is checked for
symmetry and definiteness, and the one-step operator at any other step (1.01 x dt_limit, which ``Numerics``
refuses) is built from it as [[2 I - dt^2 A, -I], [I, 0]].

Printed per case: DOFs; dt_limit over the von Neumann limit h / sqrt(1 + k2); dt^2 lambda_max (the leapfrog is
stable iff <= 4); spectral radius - 1 and min |z| - 1 of T built from the steps; the same from K at 1.01 x
dt_limit and the number of growing modes there; the asymmetry max|K - K^T| / max|K| and lambda_min / lambda_max
of M^-1 K; lambda_max h^2 against the interior bound 4 (1 + k2); and where the mode of the largest omega lives:
the fraction of its mass-weighted energy sum m |phi|^2 in the axis / mirror column i = 0, in columns 0-1, in
row 1 (under the top face), in the row next to the bottom, in the corner (i <= 1, j <= 2), the participation
ratio (1 / (N sum e_k^2): 1 for a mode spread evenly over N nodes) and the face amplitude relative to the
largest interior amplitude. docs/stability.md section 7 has the tables this printed.

``--case axis``: the solver's spectral dt_limit comes from a power iteration on a patch of at most 24 x 16 nodes.
The axisymmetric axis mode is localized in the columns i = 0, 1 but spread along the axis, so its eigenvalue
keeps growing with the number of rows; and the power iteration may not find it. For each nu this prints the
dt_limit / vN of a 30 x 30 grid (patch 24 x 16; the lateral width is what real grids have), lambda_max h^2 of
A on narrow (8 columns: the axis mode does not depend on the width) grids of 16, 41, 321 rows, dt_limit^2
lambda_max (> 4: unstable at dt_limit) and the largest cfl that is stable.
``--case direct``: the real solver on the real grid of a Problem (axisymmetric, 40 cells/H, t_end 3, cfl = 1,
i.e. dt <= dt_limit, accepted by the public API), from i.i.d. random displacements: max|u| growth after ~126 steps
and where the largest value sits.
"""

from __future__ import annotations

import argparse
import ctypes
import dataclasses
import glob
import math
import os
import time

import numpy as np

from warpplate.grid import Grid
from warpplate.problem import Material, Numerics, Plate, Problem
from warpplate.solver import Solver, stable_time_step

DEVICE = "cpu"
TOL = 1e-14  # face solve tolerance: tight, so that T is linear to ~1e-14


def single_threaded_blas() -> None:
    """Run numpy's OpenBLAS on one thread: on the 2 shared cores its threads fight Warp's and a 260 x 260 eigvals
    takes 1.3 s instead of 0.03 s. Best effort (numpy's bundled scipy-openblas); nothing happens without it."""
    for path in glob.glob(os.path.join(os.path.dirname(np.__file__), os.pardir, "numpy.libs", "*openblas*.so*")):
        try:
            lib = ctypes.CDLL(path)
        except OSError:
            continue
        for name in ("scipy_openblas_set_num_threads64_", "scipy_openblas_set_num_threads", "openblas_set_num_threads"):
            fn = getattr(lib, name, None)
            if fn is not None:
                fn(1)
                return


def plate_problem(geometry, bottom, nu, cells, dt=None, tol=TOL):
    """The plate of the operator: faces swept to ``tol`` (None: solved directly, exact)."""
    sweeps = dict(face_solve="sweeps", boundary_tol=tol, boundary_max_sweeps=100000) if tol is not None else {}
    return Problem(material=Material(poisson=nu), plate=Plate(bottom=bottom), geometry=geometry, t_end=1.0,
                   observe=0.5, numerics=Numerics(cells_per_h=cells, cfl=1.0, dt=dt, device=DEVICE, **sweeps))


@dataclasses.dataclass
class Operator:
    """The one-step operator of one case and what it was built from."""

    geometry: str
    bottom: str
    nu: float
    solver: Solver
    T: np.ndarray  # (2n, 2n): (x^n, x^{n-1}) -> (x^{n+1}, x^n), from Solver.step
    A: np.ndarray  # (n, n): M^-1 K with the faces condensed
    mass: np.ndarray  # (n,): lumped mass of each DOF
    idx_u: np.ndarray  # flat node indices of the u DOFs
    idx_w: np.ndarray  # flat node indices of the w DOFs
    seconds: float

    @property
    def n(self) -> int:
        return self.mass.size

    @property
    def dt(self) -> float:
        return self.solver.dt

    @property
    def k2(self) -> float:
        return self.solver.problem.material.k2

    def fields(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u, w) on the grid of a DOF vector (zero on faces and Dirichlet nodes)."""
        ny, nx = self.solver.grid.shape
        u, w = np.zeros(ny * nx), np.zeros(ny * nx)
        u[self.idx_u] = x[: self.idx_u.size]
        w[self.idx_w] = x[self.idx_u.size:]
        return u.reshape(ny, nx), w.reshape(ny, nx)

    def dofs(self, u: np.ndarray, w: np.ndarray) -> np.ndarray:
        return np.concatenate([u.ravel()[self.idx_u], w.ravel()[self.idx_w]])

    def with_faces(self, x: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(u, w) of the DOF vector x with the face rows solved (traction-free)."""
        s = self.solver
        u, w = self.fields(x)
        s.state.u.assign(u)
        s.state.w.assign(w)
        s.solve_surfaces(s.state.u, s.state.w)
        return s.state.u.numpy().astype(np.float64), s.state.w.numpy().astype(np.float64)

    def apply_step(self, xn: np.ndarray, xp: np.ndarray) -> np.ndarray:
        """x^{n+1} from one Solver.step() of the state (x^n, x^{n-1}), each level's faces solved first."""
        s, st = self.solver, self.solver.state
        for (a, b), x in (((st.u, st.w), xn), ((st.u_prev, st.w_prev), xp)):
            u, w = self.fields(x)
            a.assign(u)
            b.assign(w)
            s.solve_surfaces(a, b)
        s.step()
        return self.dofs(*s.displacement())

    def stiffness(self) -> np.ndarray:
        """K = M A (symmetric positive definite for an energy-conserving scheme)."""
        return self.mass[:, None] * self.A

    def symmetrized(self) -> np.ndarray:
        """M^(1/2) A M^(-1/2): similar to A, symmetric when K is."""
        sq = np.sqrt(self.mass)
        return sq[:, None] * self.A / sq[None, :]

    def step_matrix(self, factor: float) -> np.ndarray:
        """The one-step operator at dt = factor x dt_limit, from A."""
        n = self.n
        T = np.zeros((2 * n, 2 * n))
        T[:n, :n] = 2.0 * np.eye(n) - (factor * self.dt) ** 2 * self.A
        T[:n, n:] = -np.eye(n)
        T[n:, :n] = np.eye(n)
        return T


def build_operator(geometry: str, bottom: str, nu: float, nx: int = 12, cells: int = 9, tol: float = TOL,
                   limit_tol: float | None = None, ny: int | None = None, full: bool = True) -> Operator:
    """The one-step operator at dt = dt_limit on an nx x (cells + 1) plate (top traction-free, far edge fixed),
    column by column from Solver.step. ``limit_tol``: face tolerance of the solver that reports dt_limit (None:
    the default 1e-12; its power iteration is the slow part at nu -> 1/2, and 1e-8 gives the same limit to
    1e-14 relative). ``ny``: rows instead of cells + 1 (a body deeper than H at the same h, as a half-space
    grid is). ``full=False``: only the x^n columns are stepped (enough for A); the x^{n-1} block is set to -I."""
    t0 = time.perf_counter()
    g = dataclasses.replace(Grid.for_problem(plate_problem(geometry, bottom, nu, cells)), nx=nx)
    if ny is not None:
        g = dataclasses.replace(g, ny=ny)
    # the solver's own limit (the spectral estimate is cached per grid and material, so the tight-tolerance
    # solver below reports the same dt_limit and accepts it as its dt)
    limit = Solver(plate_problem(geometry, bottom, nu, cells, tol=limit_tol), g).dt_limit
    s = Solver(plate_problem(geometry, bottom, nu, cells, dt=limit, tol=tol), g)
    assert s.dt == limit == s.dt_limit
    s.from_rest = False  # the state is written directly: update the whole grid (no active region)
    ny = g.ny
    faces = np.zeros(g.shape, dtype=bool)
    faces[0] = True
    if bottom == "free":
        faces[ny - 1] = True
    moving = ~s.fixed_mask() & ~faces
    moving_u = moving.copy()
    moving_u[:, 0] = False  # u = 0 on the axis / mirror
    idx_u, idx_w = np.flatnonzero(moving_u), np.flatnonzero(moving)
    mass_nodes = s.node_mass().ravel()
    mass = np.concatenate([mass_nodes[idx_u], mass_nodes[idx_w]])
    assert np.all(mass > 0)
    n = mass.size
    op = Operator(geometry, bottom, nu, s, np.zeros((2 * n, 2 * n)), np.zeros((n, n)), mass, idx_u, idx_w, 0.0)
    zero = np.zeros(n)
    for k in range(n):
        e = np.zeros(n)
        e[k] = 1.0
        op.T[:n, k] = op.apply_step(e, zero)
        op.T[:n, n + k] = op.apply_step(zero, e) if full else -e
        op.T[n + k, k] = 1.0
    op.A = (2.0 * np.eye(n) - op.T[:n, :n]) / s.dt**2
    op.seconds = time.perf_counter() - t0
    return op


def linearity_error(op: Operator, seed: int = 7) -> float:
    """max |step(x) - T x| / max |x| for a random state x (the tolerance-based face solve is linear to ~1e-14)."""
    rng = np.random.default_rng(seed)
    xn, xp = rng.standard_normal(op.n), rng.standard_normal(op.n)
    direct = op.apply_step(xn, xp)
    return float(np.abs(direct - op.T[: op.n] @ np.concatenate([xn, xp])).max() / max(np.abs(xn).max(),
                                                                                    np.abs(xp).max()))


def mode_location(op: Operator, phi: np.ndarray) -> dict:
    """Where a mode (DOF vector) lives: fractions of its mass-weighted energy m |phi|^2 by region."""
    g = op.solver.grid
    ny, nx = g.shape
    mu, mw = op.fields(op.mass)
    pu, pw = op.fields(phi)
    e = mu * pu**2 + mw * pw**2
    e = e / e.sum()
    j, i = np.unravel_index(np.argmax(e), e.shape)
    nodes = np.count_nonzero(op.fields(np.ones(op.n))[1])  # nodes that carry mass
    bottom_row = ny - 2  # next to the clamped row or to the free bottom face
    uf, wf = op.with_faces(phi)
    interior = max(np.abs(pu).max(), np.abs(pw).max())
    face_rows = [0] + ([ny - 1] if op.bottom == "free" else [])
    face = max(np.abs(uf[face_rows]).max(), np.abs(wf[face_rows]).max())
    return {
        "axis": float(e[:, 0].sum()), "cols01": float(e[:, :2].sum()), "row1": float(e[1].sum()),
        "bottom": float(e[bottom_row].sum()), "corner": float(e[1:3, :2].sum()),
        "participation": float(1.0 / (nodes * np.sum(e**2))), "peak": (int(j), int(i)),
        "face_amp": float(face / interior),
    }


def analyse(op: Operator, factors=(1.0, 1.01)) -> dict:
    single_threaded_blas()
    K = op.stiffness()
    asym = float(np.abs(K - K.T).max() / np.abs(K).max())
    S = op.symmetrized()
    lam, vec = np.linalg.eigh(0.5 * (S + S.T))
    phi = vec[:, -1] / np.sqrt(op.mass)  # the mode of lambda_max (omega_max) as displacements
    z = np.abs(np.linalg.eigvals(op.T))
    h = op.solver.grid.h
    n = op.n
    out = {
        "case": f"{op.geometry}-{op.bottom}", "nu": op.nu, "n": n, "ny": op.solver.grid.ny,
        "nx": op.solver.grid.nx, "h": h,
        "limit_ratio": op.dt / stable_time_step(h, op.k2),
        "dt2_lmax": float(op.dt**2 * lam[-1]),
        "rho_m1": float(z.max() - 1.0), "min_m1": float(z.min() - 1.0),
        "asym": asym, "lmin": float(lam[0]), "lmax": float(lam[-1]),
        "lmax_h2_bound": float(lam[-1] * h * h / (4.0 * (1.0 + op.k2))),
        # x^{n-1} enters the new level as exactly -x^{n-1} (the face solve of the new level forgets its guess)
        "prev_block": float(np.abs(op.T[:n, n:] + np.eye(n)).max()),
        "linearity": linearity_error(op),
        "seconds": op.seconds,
    }
    for f in factors:
        zf = np.abs(np.linalg.eigvals(op.step_matrix(f)))
        out[f"rho_m1@{f}"] = float(zf.max() - 1.0)
        out[f"growing@{f}"] = int(np.count_nonzero(zf > 1.0 + 1e-9))
    out["mode"] = mode_location(op, phi)
    return out


def tables(rows: list[dict], factor: float) -> None:
    print("\nSpectrum (T from Solver.step at dt = dt_limit; the forced step from K):\n")
    print(f"| case | nu | nodes | DOFs | dt_limit / vN | dt^2 lam_max | rho - 1 | min abs(z) - 1 | rho - 1 at "
          f"{factor} x | growing modes at {factor} x | K asym | lam_min h^2 | lam_max h^2 / 4(1+k2) | linearity | s |")
    print("|" + " --- |" * 15)
    for r in rows:
        print(f"| {r['case']} | {r['nu']} | {r['nx']} x {r['ny']} | {r['n']} | {r['limit_ratio']:.5f} | "
              f"{r['dt2_lmax']:.5f} | {r['rho_m1']:.1e} | {r['min_m1']:.1e} | {r[f'rho_m1@{factor}']:.4f} | "
              f"{r[f'growing@{factor}']} | {r['asym']:.1e} | {r['lmin'] * r['h'] ** 2:.4f} | "
              f"{r['lmax_h2_bound']:.4f} | {r['linearity']:.1e} | {r['seconds']:.1f} |")
    print("\nWhere the mode of the largest omega lives (fractions of sum m abs(phi)^2):\n")
    print("| case | nu | axis col i = 0 | cols 0-1 | row 1 (under top face) | row next to bottom | corner i <= 1, "
          "j <= 2 | participation | peak (j, i) | face amplitude |")
    print("|" + " --- |" * 10)
    for r in rows:
        m = r["mode"]
        print(f"| {r['case']} | {r['nu']} | {m['axis']:.3f} | {m['cols01']:.3f} | {m['row1']:.3f} | "
              f"{m['bottom']:.3f} | {m['corner']:.3f} | {m['participation']:.2f} | {m['peak']} | "
              f"{m['face_amp']:.3f} |")


def largest_eigen(op: Operator) -> tuple[float, np.ndarray]:
    """lambda_max of A = M^-1 K and its mode (displacements)."""
    single_threaded_blas()
    S = op.symmetrized()
    lam, vec = np.linalg.eigh(0.5 * (S + S.T))
    return float(lam[-1]), vec[:, -1] / np.sqrt(op.mass)


def wide_limit_ratio(bottom: str, nu: float, cells: int = 9) -> float:
    """dt_limit / vN of an axisymmetric 30 x 30 grid: the solver's spectral patch is then 24 x 16, as on any real
    grid of 24 or more columns and 16 or more rows (lambda h^2 of the scheme does not depend on h)."""
    p = plate_problem("axisymmetric", bottom, nu, cells, tol=None)
    g = dataclasses.replace(Grid.for_problem(p), nx=30, ny=30)
    return Solver(p, g).dt_limit / stable_time_step(g.h, p.material.k2)


def axis_scan(nus, bottoms, rows=(16, 41, 321)) -> None:
    print("| nu | bottom | dt_limit / vN (24 x 16 patch) | " + " | ".join(
        f"lam_max h^2 / 4(1+k2), {r} rows" for r in rows) + " | " + " | ".join(
        f"dt_limit^2 lam_max, {r} rows" for r in rows) + f" | axis share ({rows[-1]} rows) | abs(z) - 1 at "
        f"dt_limit ({rows[-1]} rows) | largest stable cfl ({rows[-1]} rows) |")
    print("|" + " --- |" * (6 + 2 * len(rows)))
    for nu in nus:
        for bottom in bottoms:
            wide = wide_limit_ratio(bottom, nu)
            ratios, share = [], 0.0
            for ny in rows:
                op = build_operator("axisymmetric", bottom, nu, nx=8, cells=9, ny=ny, full=False)
                lam, phi = largest_eigen(op)
                ratios.append(lam * op.solver.grid.h**2 / (4.0 * (1.0 + op.k2)))
                share = mode_location(op, phi)["cols01"]
            x = [4.0 * r * wide**2 for r in ratios]  # dt_limit^2 lam_max (the 1/h^2 cancels)
            b = 2.0 - x[-1]  # z + 1/z = b: on the unit circle for |b| <= 2, else |z| = |b|/2 + sqrt(b^2/4 - 1)
            zmax = 1.0 if abs(b) <= 2.0 else abs(b) / 2.0 + math.sqrt(b * b / 4.0 - 1.0)
            print(f"| {nu} | {bottom} | {wide:.5f} | " + " | ".join(f"{r:.5f}" for r in ratios) + " | "
                  + " | ".join(f"{v:.5f}" for v in x) + f" | {share:.2f} | {zmax - 1.0:.2e} | "
                  f"{min(1.0, 2.0 / math.sqrt(x[-1])):.5f} |", flush=True)


def direct_run(nu: float, bottom: str = "clamped", cells: int = 40, t_end: float = 3.0, cfl: float = 1.0,
               seed: int = 1) -> dict:
    """Growth of max|u| on the real grid of an axisymmetric Problem at the given cfl, from random data."""
    p = Problem(material=Material(poisson=nu), plate=Plate(bottom=bottom), geometry="axisymmetric", t_end=t_end,
                observe=0.5, numerics=Numerics(cells_per_h=cells, cfl=cfl, device=DEVICE))
    s = Solver(p)
    g = s.grid
    rng = np.random.default_rng(seed)
    s.set_initial(1e-6 * rng.standard_normal(g.shape), 1e-6 * rng.standard_normal(g.shape))
    s.step()  # the reference after the first step (set_initial does not equilibrate the massless faces)

    def amp():
        u, w = s.displacement()
        return max(np.abs(u).max(), np.abs(w).max())

    start = amp()
    for _ in range(1, s.n_steps):
        s.step()
    u, w = s.displacement()
    j, i = np.unravel_index(np.argmax(np.abs(u) + np.abs(w)), g.shape)
    vn = stable_time_step(g.h, p.material.k2)
    return {"nu": nu, "bottom": bottom, "grid": f"{g.nx} x {g.ny}", "dt_vn": s.dt / vn,
            "limit_vn": s.dt_limit / vn, "steps": s.n_steps, "growth": amp() / start, "at": (int(j), int(i))}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--nx", type=int, default=12, help="lateral nodes (default 12)")
    ap.add_argument("--cells", type=int, default=9, help="cells per H: ny = cells + 1 (default 9: 10 rows)")
    ap.add_argument("--nu", type=float, nargs="+", default=[0.25, 0.49])
    ap.add_argument("--geometries", nargs="+", default=["plane", "axisymmetric"])
    ap.add_argument("--bottoms", nargs="+", default=["clamped", "free"])
    ap.add_argument("--factor", type=float, default=1.01, help="dt / dt_limit of the forced step (from K)")
    ap.add_argument("--case", choices=["table", "axis", "direct"], default="table")
    ap.add_argument("--rows", type=int, nargs="+", default=[16, 41, 321], help="--case axis: rows of the deep grids")
    ap.add_argument("--cfl", type=float, nargs="+", default=[1.0], help="--case direct: cfl values")
    args = ap.parse_args()
    if args.case == "axis":
        axis_scan(args.nu, args.bottoms, rows=tuple(args.rows))
        return
    if args.case == "direct":
        print("| nu | bottom | grid | cfl | dt / vN | dt_limit / vN | steps | max abs(u) growth | largest at (j, i) |")
        print("|" + " --- |" * 9)
        for nu in args.nu:
            for bottom in args.bottoms:
                for cfl in args.cfl:
                    t0 = time.perf_counter()
                    r = direct_run(nu, bottom, cfl=cfl)
                    print(f"| {nu} | {bottom} | {r['grid']} | {cfl} | {r['dt_vn']:.5f} | {r['limit_vn']:.5f} | "
                          f"{r['steps']} | {r['growth']:.2e} | {r['at']} |  <!-- {time.perf_counter() - t0:.1f} s -->",
                          flush=True)
        return
    rows = []
    for nu in args.nu:
        for geometry in args.geometries:
            for bottom in args.bottoms:
                op = build_operator(geometry, bottom, nu, nx=args.nx, cells=args.cells)
                r = analyse(op, factors=(1.0, args.factor))
                rows.append(r)
                print(f"# {r['case']} nu={nu}: x^(n-1) block + I {r['prev_block']:.1e}; rho - 1 of T from K at "
                      f"dt_limit {r['rho_m1@1.0']:.1e}; lam_min {r['lmin']:.5g}, lam_max {r['lmax']:.7g}; "
                      f"{r['seconds']:.1f} s", flush=True)
    tables(rows, args.factor)
    worst = max(rows, key=lambda r: r["rho_m1"])
    print(f"\nlargest abs(lambda) - 1 at dt_limit over all cases: {worst['rho_m1']:.2e} ({worst['case']}, "
          f"nu = {worst['nu']}); smallest: {min(r['min_m1'] for r in rows):.2e}")


if __name__ == "__main__":
    main()
