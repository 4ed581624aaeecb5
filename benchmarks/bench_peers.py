#!/usr/bin/env python
"""warpplate's interior displacement update against peers: plain numpy and Devito, on the same grid, in one run.

The update is the interior of warpplate's explicit three-level scheme (the kernel ``advance_interior_rows`` in
``warpplate/kernels/elastodynamics.py``, branch-free, for 2 <= j <= ny-3, 2 <= i <= nx-3; the nodes near the
faces and edges have their own kernel, ``advance_edges``). In plane strain (nondimensional c1 = 1, k2 = (c2/c1)^2) it is the central scheme

    u^{n+1} = 2 u^n - u^{n-1} + dt^2 [u_xx + k2 u_yy + (1 - k2) w_xy]
    w^{n+1} = 2 w^n - w^{n-1} + dt^2 [k2 w_xx + w_yy + (1 - k2) u_xy]

(second-order central differences, the cross derivative the 4-point centred stencil); the axisymmetric form adds
the 1/r terms exactly as the kernel writes them. Three implementations:

(a) numpy: vectorised slices on the interior block [2:ny-2, 2:nx-2], both geometries, written to follow the
    kernel's arithmetic. CHECKED against a direct ``wp.launch(advance_interior_rows, ...)`` on random data: the
    interior block must agree to 1e-13 relative (float64) / 1e-5 (float32).
(b) Devito (plane strain): ``TimeFunction(time_order=2, space_order=2)``, an ``Eq`` per component and one
    ``Operator``; OpenMP (DEVITO_LANGUAGE=openmp) with ``nthreads`` = 1 and = 2 at apply time. CHECKED against
    numpy on the interior block: 1e-12 relative (float64), 1e-5 (float32). Note: in Devito 4.8 a first
    derivative at space_order=2 defaults to the 2-point (one-sided, half-node) stencil, so ``w.dydx`` is the
    compact 4-point stencil centred at (j+1/2, i+1/2); the scheme's centred cross derivative is
    ``w.dydx(side=centered)`` (= ``w.dyc.dxc``), which is what is used (the default is reported for contrast).
(c) warpplate: the ``advance_interior_rows`` kernel alone (the CPU Solver's interior, one row a thread, its loop
    along the row vectorised by the compiler), one launch over the interior block (the Warp CPU backend
    runs a launch on ONE core), and split in one row block per core launched from parallel threads (what
    ``Solver.advance_interior`` does; 2 cores here); plus the whole ``Solver.step()`` (plane strain, free bottom,
    pressure load, random data at rest: interior + load + face Gauss-Seidel sweeps) on the same grid, with the
    Solver's own core split.

Throughput: Mpt/s = points updated per second: nx * ny for Devito (it updates the whole grid) and the whole
``Solver.step()``, (nx - 4) * (ny - 4) for numpy and the warpplate kernel (interior only).
Timing: warm-up excluded (JIT compilation included in neither); each figure is the MEDIAN over ``--repeats``
(>= 5) blocks, each block >= ``--min-block`` seconds (numpy / warp: repeated calls on the same arrays, which
the in-place update maps between two bounded states; Devito: one ``apply`` of many time steps, wall clock per
step, Devito's own section timer reported alongside). Process CPU time is recorded too: 'busy' = CPU time /
wall time (about 1 for one thread, 2 for two; clearly less means other load on the shared machine).

Grid: ny = round(sqrt(N)) rows, nx = round(N / ny), h = 1 / (ny - 1), nu = 1/4 (k2 = 1/3), dt = 0.9 of the
stability limit h / sqrt(1 + k2). Sizes whose estimated footprint exceeds half of MemAvailable are skipped.

Examples::

    python benchmarks/bench_peers.py                 # 1e4 .. 1e7 and 1e8 float32, float32 + float64
    python benchmarks/bench_peers.py --quick         # smoke run (seconds)
    python benchmarks/bench_peers.py --sizes 1e5 1e6 --precision float64
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import subprocess
import sys
import time
from concurrent.futures import ThreadPoolExecutor

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_step import cpu_model, time_per_call  # noqa: E402  (one copy of the probes and the timer)
from bench_step import mem_available_bytes as mem_available  # noqa: E402

K2 = 1.0 / 3.0  # nu = 1/4
CFL = 0.9
DEFAULT_SIZES = [1e4, 1e5, 1e6, 1e7, 1e8]
FLOAT64_MAX_SIZE = 1e7  # 1e8 only in float32 by default (memory and time on a small shared machine)
STEP_BUDGET = 20000  # time steps the Solver.step() column may take (sets the problem's t_end)
TOL = {"float64": {"warp": 1e-13, "devito": 1e-12}, "float32": {"warp": 1e-5, "devito": 1e-5}}


# -- environment -------------------------------------------------------------------------------------------
def grid_shape(size: float) -> tuple[int, int]:
    ny = max(8, int(round(math.sqrt(size))))
    nx = max(8, int(round(size / ny)))
    return ny, nx


def scheme_params(shape) -> tuple[float, float]:
    """(h, dt^2) for the grid: h = 1/(ny-1), dt = CFL * h / sqrt(1 + k2)."""
    h = 1.0 / (shape[0] - 1)
    dt = CFL * h / math.sqrt(1.0 + K2)
    return h, dt * dt


def random_state(shape, dtype, seed: int = 20240601):
    """u^n, w^n, u^{n-1}, w^{n-1}: independent uniform values in [-1/2, 1/2)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(4):
        a = rng.random(shape, dtype=dtype)
        a -= dtype(0.5)
        out.append(a)
    return out


# -- (a) numpy ---------------------------------------------------------------------------------------------
def numpy_acceleration(u: np.ndarray, w: np.ndarray, k2: float, h: float, axisymmetric: bool):
    """(a_u, a_w) on the interior block [2:ny-2, 2:nx-2], as ``interior_acceleration`` writes them (same order of
    operations; the plane-strain case drops the terms that are exactly zero there: the 1/r terms and ep = em = 1)."""
    t = u.dtype.type
    ny, nx = u.shape
    one, two, half = t(1.0), t(2.0), t(0.5)
    h, k2 = t(h), t(k2)
    lam = one - two * k2
    ih2 = one / (h * h)
    i2h = one / (two * h)

    def U(dj, di):
        return u[2 + dj:ny - 2 + dj, 2 + di:nx - 2 + di]

    def W(dj, di):
        return w[2 + dj:ny - 2 + dj, 2 + di:nx - 2 + di]

    uc, wc = U(0, 0), W(0, 0)
    if axisymmetric:
        ri = np.arange(2, nx - 2, dtype=u.dtype)  # broadcast along each row
        r = ri * h

        def rgrad(F, dj):  # radial_gradient at row offset dj
            return ((ri + half) * F(dj, 1) - F(dj, 0) - (ri - half) * F(dj, -1)) / (two * ri * h)

        def rdiv(xm, x0, xp):  # radial_divergence
            return ((ri + half) * xp + x0 - (ri - half) * xm) / (two * ri * h)

        ep = (ri + half) / ri
        em = (ri - half) / ri
        au = ih2 * (ep * (U(0, 1) - uc) + em * (U(0, -1) - uc) + k2 * (U(1, 0) - two * uc + U(-1, 0)))
        aw = ih2 * (k2 * (ep * (W(0, 1) - wc) + em * (W(0, -1) - wc)) + W(1, 0) - two * wc + W(-1, 0))
        hoop_m = U(0, -1) / (r - h)
        hoop_c = uc / r
        hoop_p = U(0, 1) / (r + h)
        hoop_up = U(-1, 0) / r
        hoop_dn = U(1, 0) / r
    else:
        def rgrad(F, dj):
            return (F(dj, 1) - F(dj, -1)) / (two * h)

        def rdiv(xm, x0, xp):
            return (xp - xm) / (two * h)

        au = ih2 * ((U(0, 1) - uc) + (U(0, -1) - uc) + k2 * (U(1, 0) - two * uc + U(-1, 0)))
        aw = ih2 * (k2 * ((W(0, 1) - wc) + (W(0, -1) - wc)) + W(1, 0) - two * wc + W(-1, 0))

    # u: lam D*(Gz w + g u/r) + mu dz(Gr w) - g/r (u/r + lam (Gr u + Gz w))
    gzw_m = (W(1, -1) - W(-1, -1)) * i2h
    gzw_c = (W(1, 0) - W(-1, 0)) * i2h
    gzw_p = (W(1, 1) - W(-1, 1)) * i2h
    if axisymmetric:
        au = au + lam * rdiv(gzw_m + hoop_m, gzw_c + hoop_c, gzw_p + hoop_p)
    else:
        au = au + lam * rdiv(gzw_m, gzw_c, gzw_p)
    del gzw_m, gzw_p
    au = au + k2 * (rgrad(W, 1) - rgrad(W, -1)) * i2h
    if axisymmetric:
        au = au - (hoop_c + lam * (rgrad(U, 0) + gzw_c)) / r
        del hoop_m, hoop_c, hoop_p
    del gzw_c
    # w: lam dz(Gr u + g u/r) + mu D*(Gz u)
    if axisymmetric:
        aw = aw + lam * ((rgrad(U, 1) + hoop_dn) - (rgrad(U, -1) + hoop_up)) * i2h
        del hoop_dn, hoop_up
    else:
        aw = aw + lam * (rgrad(U, 1) - rgrad(U, -1)) * i2h
    gzu_m = (U(1, -1) - U(-1, -1)) * i2h
    gzu_c = (U(1, 0) - U(-1, 0)) * i2h
    gzu_p = (U(1, 1) - U(-1, 1)) * i2h
    aw = aw + k2 * rdiv(gzu_m, gzu_c, gzu_p)
    return au, aw


def numpy_advance(u, w, u_prev, w_prev, k2: float, h: float, dt2: float, axisymmetric: bool) -> None:
    """Level n-1 -> n+1 in place in (u_prev, w_prev) on the interior block (the rest is left untouched)."""
    t = u.dtype.type
    two, dt2 = t(2.0), t(dt2)
    au, aw = numpy_acceleration(u, w, k2, h, axisymmetric)
    s = (slice(2, u.shape[0] - 2), slice(2, u.shape[1] - 2))
    u_prev[s] = two * u[s] - u_prev[s] + dt2 * au
    del au
    w_prev[s] = two * w[s] - w_prev[s] + dt2 * aw


# -- (c) warpplate -----------------------------------------------------------------------------------------
def _warp_cpu():
    from warpplate.device import select_device

    device = select_device("cpu")
    import warp as wp

    return wp, device


def advance_inputs(kernel, **values) -> list:
    """The launch inputs of the CPU's interior update (``elastodynamics.advance_interior_rows``) by argument name
    (so a reordering of its arguments is followed; a new argument is reported instead of guessed). Values for
    arguments the kernel does not take (an older kernel: no absorbing layer) are dropped."""
    names = [a.label for a in kernel.adj.args]
    missing = [n for n in names if n not in values]
    if missing:
        raise RuntimeError(f"the interior update now takes {names}; bench_peers has no value for {missing}: "
                           f"adapt bench_peers.WarpUpdate")
    return [values[n] for n in names]


class WarpUpdate:
    """warpplate's interior update on given host data, the kernel the CPU's Solver runs (one row a thread:
    ``Solver.interior_by_rows``): one launch over the interior block [2, ny-2) x [2, nx-2), or one per row block
    from parallel threads (``Solver.advance_interior``'s CPU split)."""

    def __init__(self, u, w, u_prev, w_prev, k2: float, h: float, dt2: float, axisymmetric: bool):
        wp, device = _warp_cpu()
        from warpplate.kernels import control, elastodynamics

        dt = {np.dtype(np.float32): wp.float32, np.dtype(np.float64): wp.float64}[u.dtype]
        self.kernel = elastodynamics.advance_interior_rows
        self.wp, self.device = wp, device
        self.shape = u.shape
        with wp.ScopedDevice(device):
            self.u, self.w, self.u_prev, self.w_prev = (wp.array(np.ascontiguousarray(a), dtype=dt)
                                                        for a in (u, w, u_prev, w_prev))
        # (the kernel takes the four contiguous arrays as pointers and one shape: Solver._interior_args)
        self.values = dict(pu=wp.uint64(self.u.ptr), pw=wp.uint64(self.w.ptr), pu_prev=wp.uint64(self.u_prev.ptr),
                           pw_prev=wp.uint64(self.w_prev.ptr), ny=u.shape[0], nx=u.shape[1], k2=dt(k2), h=dt(h),
                           dt2=dt(dt2), axisymmetric=int(axisymmetric),
                           # no absorbing layer (the Solver's values without Problem.absorbing: beyond the grid)
                           layer_i=1 << 30, layer_j=1 << 30, layer_cells=dt(1.0), layer_gamma=dt(0.0),
                           # the go slot of a launch outside a step (``kernels.control``: always 1)
                           ctl=wp.ones(control.CTL_SIZE, dtype=wp.int32, device=device), slot=control.ALWAYS)
        self._pool = None
        self._blocks = None

    def launch(self, j0: int = 2, j1: int | None = None) -> None:
        j1 = self.shape[0] - 2 if j1 is None else j1
        inputs = advance_inputs(self.kernel, first_row=j0, width=self.shape[1] - 4, **self.values)
        self.wp.launch(self.kernel, dim=j1 - j0, inputs=inputs, device=self.device)

    def launch_split(self, threads: int) -> None:
        if self._pool is None or self._pool._max_workers != threads:
            self.close()
            self._pool = ThreadPoolExecutor(max_workers=threads, thread_name_prefix="bench-peers")
            edges = np.linspace(2, self.shape[0] - 2, threads + 1).round().astype(int)
            self._blocks = [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:])]
        for f in [self._pool.submit(self.launch, a, b) for a, b in self._blocks]:
            f.result()

    def result(self):
        return self.u_prev.numpy(), self.w_prev.numpy()

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown()
            self._pool = None


def check_numpy_vs_warp(shape=(13, 17), precision: str = "float64", axisymmetric: bool = False,
                        seed: int = 7) -> float:
    """Relative difference max|numpy - warp| / max|warp| on the interior block after one update from random
    data (all four levels independent)."""
    dtype = np.dtype(precision).type
    h, dt2 = scheme_params(shape)
    u, w, up, wp_ = random_state(shape, dtype, seed)
    wu = WarpUpdate(u, w, up, wp_, K2, h, dt2, axisymmetric)
    wu.launch()
    ku, kw = wu.result()
    nu_, nw_ = up.copy(), wp_.copy()
    numpy_advance(u, w, nu_, nw_, K2, h, dt2, axisymmetric)
    s = (slice(2, shape[0] - 2), slice(2, shape[1] - 2))
    ref = max(np.abs(ku[s]).max(), np.abs(kw[s]).max())
    diff = max(np.abs(nu_[s].astype(np.float64) - ku[s]).max(), np.abs(nw_[s].astype(np.float64) - kw[s]).max())
    return float(diff / ref)


# -- (b) Devito --------------------------------------------------------------------------------------------
def devito_setup() -> None:
    os.environ.setdefault("DEVITO_LANGUAGE", "openmp")
    os.environ.setdefault("DEVITO_LOGGING", "WARNING")


class DevitoPlaneStrain:
    """The plane-strain update as a Devito Operator (depth y is the first, lateral x the second = contiguous
    dimension, as warpplate's [j, i] arrays)."""

    def __init__(self, shape, precision: str, k2: float, h: float, dt2: float, centred_cross: bool = True):
        devito_setup()
        import devito as dv

        self.dv = dv
        dtype = np.dtype(precision).type
        from devito.types.dimension import Spacing

        # own dimensions (y = depth first, x = lateral contiguous) need a spacing symbol of the working precision:
        # a SpaceDimension's default spacing is float32 even on a float64 Grid (h = 1/(ny-1) would be rounded)
        y = dv.SpaceDimension(name="y", spacing=Spacing(name="h_y", dtype=dtype, is_const=True))
        x = dv.SpaceDimension(name="x", spacing=Spacing(name="h_x", dtype=dtype, is_const=True))
        ny, nx = shape
        self.grid = dv.Grid(shape=shape, extent=((ny - 1) * h, (nx - 1) * h), dimensions=(y, x), dtype=dtype)
        self.u = u = dv.TimeFunction(name="u", grid=self.grid, time_order=2, space_order=2)
        self.w = w = dv.TimeFunction(name="w", grid=self.grid, time_order=2, space_order=2)
        kk = dv.Constant(name="k2", value=dtype(k2), dtype=dtype)  # runtime values, not folded literals
        dd = dv.Constant(name="dt2", value=dtype(dt2), dtype=dtype)
        if centred_cross:
            try:
                wxy, uxy = w.dydx(side=dv.centered), u.dydx(side=dv.centered)
            except (TypeError, ValueError):  # older Devito: no side on cross derivatives
                wxy, uxy = w.dxc.dyc, u.dxc.dyc
        else:
            wxy, uxy = w.dydx, u.dydx
        eqs = [dv.Eq(u.forward, 2 * u - u.backward + dd * (u.dx2 + kk * u.dy2 + (1 - kk) * wxy)),
               dv.Eq(w.forward, 2 * w - w.backward + dd * (kk * w.dx2 + w.dy2 + (1 - kk) * uxy))]
        self.op = dv.Operator(eqs, name="PlaneStrain")
        self.threaded = any(getattr(p, "name", "") == "nthreads" for p in self.op.parameters)

    def set_state(self, u, w, u_prev, w_prev) -> None:
        # time buffers: slot 0 = level n-1, slot 1 = level n; apply(time_m=1, time_M=1) writes slot 2
        for f, prev, cur in ((self.u, u_prev, u), (self.w, w_prev, w)):
            f.data[0][:] = prev
            f.data[1][:] = cur
            f.data[2][:] = 0

    def apply(self, steps: int = 1, nthreads: int | None = None):
        kw = {"nthreads": nthreads} if (self.threaded and nthreads) else {}
        return self.op.apply(time_m=1, time_M=steps, **kw)

    def result_one_step(self):
        return np.array(self.u.data[2]), np.array(self.w.data[2])

    def ccode(self) -> str:
        return str(self.op.ccode)


def check_devito_vs_numpy(shape=(13, 17), precision: str = "float64", centred_cross: bool = True,
                          seed: int = 11) -> float:
    """Relative difference max|devito - numpy| / max|numpy| on the interior block after one step."""
    dtype = np.dtype(precision).type
    h, dt2 = scheme_params(shape)
    u, w, up, wp_ = random_state(shape, dtype, seed)
    d = DevitoPlaneStrain(shape, precision, K2, h, dt2, centred_cross)
    d.set_state(u, w, up, wp_)
    d.apply(1, nthreads=1)
    du, dw = d.result_one_step()
    numpy_advance(u, w, up, wp_, K2, h, dt2, False)
    s = (slice(2, shape[0] - 2), slice(2, shape[1] - 2))
    ref = max(np.abs(up[s]).max(), np.abs(wp_[s]).max())
    diff = max(np.abs(du[s].astype(np.float64) - up[s]).max(), np.abs(dw[s].astype(np.float64) - wp_[s]).max())
    return float(diff / ref)


# -- timing ------------------------------------------------------------------------------------------------
def time_blocks(fn, repeats: int, min_block: float, min_calls: int = 1) -> tuple[float, float]:
    """(median wall s per call, median process-CPU s per call) over ``repeats`` blocks of >= min_block s
    (bench_step's timer; the CPU launches here are synchronous). The first call is a warm-up."""
    fn()  # warm-up
    wall, cpu, _ = time_per_call(fn, lambda: None, repeats, min_block, min_calls)
    return wall, cpu


def time_devito(d: DevitoPlaneStrain, nthreads: int, repeats: int, min_block: float):
    """(median wall s per step, median CPU s per step, median Devito-timer s per step): one apply of many steps
    per block (the steps count calibrated so that a block lasts >= min_block)."""
    d.apply(2, nthreads)  # warm-up (the operator is compiled at its first apply)
    n = 4
    while True:
        t0 = time.perf_counter()
        d.apply(n, nthreads)
        dt = time.perf_counter() - t0
        if dt >= 0.25 * min_block or n >= 1 << 22:
            break
        n *= 2
    steps = max(1, int(math.ceil(min_block / (dt / n))))
    wall, cpu, own = [], [], []
    for _ in range(repeats):
        c0, t0 = time.process_time(), time.perf_counter()
        summary = d.apply(steps, nthreads)
        t1, c1 = time.perf_counter(), time.process_time()
        wall.append((t1 - t0) / steps)
        cpu.append((c1 - c0) / steps)
        try:
            own.append(sum(v.time for v in summary.values()) / steps)
        except Exception:  # noqa: BLE001 (the summary layout is Devito's)
            own.append(float("nan"))
    return statistics.median(wall), statistics.median(cpu), statistics.median(own)


def build_step_solver(shape, precision: str):
    """A warpplate Solver on the same grid: plane strain, free bottom, the default pressure load, random data
    at rest (Solver.set_initial)."""
    import dataclasses

    from warpplate.grid import Grid
    from warpplate.problem import Numerics, Plate, PressureLoad, Problem
    from warpplate.solver import Solver

    ny, nx = shape
    # t_end long enough for the timed steps (the Solver refuses steps past t_end): ~20000 steps of dt <= 0.9 h/c
    t_end = min(1e4, STEP_BUDGET * CFL / ((ny - 1) * math.sqrt(1.0 + K2)))
    problem = Problem(geometry="plane", plate=Plate(bottom="free"), load=PressureLoad(), t_end=t_end,
                      numerics=Numerics(cells_per_h=ny - 1, precision=precision, device="cpu"), symmetric=True)
    g0 = Grid.for_problem(problem)
    grid = dataclasses.replace(g0, nx=nx, ny=ny, reason=f"bench_peers grid {nx} x {ny}")
    solver = Solver(problem, grid)
    if hasattr(solver, "use_active_region"):
        solver.use_active_region = False  # the whole grid every step (set_initial also implies it)
    rng = np.random.default_rng(3)
    solver.set_initial(rng.random(shape) - 0.5, rng.random(shape) - 0.5)
    return solver


# -- the driver --------------------------------------------------------------------------------------------
def versions() -> dict:
    v = {"python": platform.python_version(), "numpy": np.__version__}
    try:
        import warp as wp

        v["warp"] = wp.__version__
    except ImportError:
        v["warp"] = "not installed"
    try:
        devito_setup()
        import devito

        v["devito"] = devito.__version__
    except ImportError:
        v["devito"] = None
    try:
        out = subprocess.run(["gcc", "--version"], capture_output=True, text=True, timeout=10).stdout
        v["gcc"] = out.splitlines()[0] if out else "?"
    except (OSError, subprocess.SubprocessError):
        v["gcc"] = "?"
    return v


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--sizes", nargs="+", type=float, default=None, help="grid point counts (default 1e4 .. 1e8; "
                   f"float64 up to {FLOAT64_MAX_SIZE:.0e} unless --sizes is given)")
    p.add_argument("--precision", nargs="+", choices=("float32", "float64"), default=["float32", "float64"])
    p.add_argument("--repeats", type=int, default=5, help="timed blocks per figure (median; default 5)")
    p.add_argument("--min-block", type=float, default=0.2, help="minimum seconds per block (default 0.2)")
    p.add_argument("--threads", type=int, default=os.cpu_count() or 1,
                   help="threads of the multi-core columns (Devito nthreads, warp row blocks; default: all cores)")
    p.add_argument("--no-devito", action="store_true", help="leave Devito out even if installed")
    p.add_argument("--no-step", action="store_true", help="leave the Solver.step() column out")
    p.add_argument("--step-max", type=float, default=1e7, help="largest size for Solver.step() (default 1e7)")
    p.add_argument("--axi-max", type=float, default=1e6,
                   help="largest size of the axisymmetric numpy-vs-warp table (default 1e6; 0: none)")
    p.add_argument("--quick", action="store_true", help="smoke mode: 1e4 and 1e5 points, 3 short blocks")
    a = p.parse_args(argv)
    if a.quick:
        a.sizes = a.sizes or [1e4, 1e5]
        a.repeats = min(a.repeats, 3)
        a.min_block = min(a.min_block, 0.05)
        a.axi_max = min(a.axi_max, 1e4)
    if a.repeats < 1:
        p.error("--repeats must be >= 1")
    return a


def footprint(size: float, item: int, devito: bool, step: bool) -> int:
    # numpy: 4 state arrays + ~8 transient; warp: 4; Devito: 2 x 3 time buffers; step: ~10 (bench_step's estimate)
    arrays = 4 + 8 + 4 + (6 if devito else 0) + (10 if step else 0)
    return int(arrays * size * item)


def mpts(points: int, t: float) -> float:
    return points / t / 1e6 if t and t > 0 and math.isfinite(t) else float("nan")


def fmt(x: float, w: int = 8, p: int = 1) -> str:
    return f"{'n/a':>{w}}" if x is None or not math.isfinite(x) else f"{x:>{w}.{p}f}"


def main(argv=None) -> int:
    args = parse_args(argv)
    devito_setup()
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
    _warp_cpu()  # initialise Warp on the CPU (quietly) before anything prints
    v = versions()
    have_devito = v["devito"] is not None and not args.no_devito
    nthr = max(1, args.threads)
    sizes = args.sizes or DEFAULT_SIZES
    explicit_sizes = args.sizes is not None

    print("warpplate interior update against peers (CPU)")
    print(f"  machine   : {cpu_model()}, {os.cpu_count()} logical CPUs, "
          f"{(mem_available() or 0) / 2**30:.1f} GiB available; load average {os.getloadavg()[0]:.2f} at start")
    print(f"  versions  : numpy {v['numpy']}, devito {v['devito'] or 'not installed'}, warp {v['warp']}, "
          f"python {v['python']}, {v['gcc']}")
    if have_devito:
        from devito import configuration as dc

        comp = dc["compiler"]
        print(f"  devito    : language {dc['language']}, platform {dc['platform']}, opt {dc['opt']}, "
              f"compiler {getattr(comp, 'cc', comp)} {' '.join(getattr(comp, 'cflags', []))}")
    print(f"  threads   : numpy 1; warp 1 (one launch) and {nthr} (row blocks from {nthr} threads, as "
          f"Solver.advance_interior); Devito nthreads = 1 and {nthr}; Solver.step(): the Solver's own split")
    print(f"  scheme    : plane strain, nu = 1/4 (k2 = 1/3), h = 1/(ny-1), dt = {CFL} h / sqrt(1 + k2)")
    print(f"  timing    : median of {args.repeats} blocks of >= {args.min_block} s, warm-up excluded; wall clock")
    print()

    # agreement checks
    print("agreement (one step from random data, interior block [2:ny-2, 2:nx-2], max |diff| / max |ref|):")
    ok = True
    for precision in args.precision:
        for axi in (False, True):
            rel = check_numpy_vs_warp((40, 53), precision, axi)
            good = rel <= TOL[precision]["warp"]
            ok &= good
            print(f"  numpy vs warp   {precision} {'axisymmetric' if axi else 'plane strain':13s}: {rel:.2e}  "
                  f"(tolerance {TOL[precision]['warp']:.0e}) {'ok' if good else 'FAILED'}")
        if have_devito:
            rel = check_devito_vs_numpy((40, 53), precision)
            good = rel <= TOL[precision]["devito"]
            ok &= good
            print(f"  Devito vs numpy {precision} plane strain : {rel:.2e}  (tolerance "
                  f"{TOL[precision]['devito']:.0e}) {'ok' if good else 'FAILED'}  [w.dydx(side=centered)]")
    if have_devito:
        rel = check_devito_vs_numpy((40, 53), "float64", centred_cross=False)
        print(f"  Devito default w.dydx (space_order=2, one-sided half-node stencil) vs numpy float64: {rel:.2e} "
              f"(a different scheme: not used)")
    if not ok:
        print("agreement check FAILED: timings not run")
        return 1
    print()

    rows, axi_rows, notes = [], [], []
    for size in sizes:
        for precision in args.precision:
            if precision == "float64" and size > FLOAT64_MAX_SIZE and not explicit_sizes:
                continue
            dtype = np.dtype(precision).type
            item = np.dtype(precision).itemsize
            shape = grid_shape(size)
            ny, nx = shape
            do_step = not args.no_step and size <= args.step_max
            need = footprint(ny * nx, item, have_devito, do_step)
            avail = mem_available()
            if avail is not None and need > 0.5 * avail:
                notes.append(f"skipped {size:.0e} {precision}: needs ~{need / 2**30:.1f} GiB, more than half of "
                             f"the {avail / 2**30:.1f} GiB available")
                print(f"  [skip] {notes[-1]}")
                continue
            print(f"  [run ] {size:.0e} {precision} ({nx} x {ny}) ...", end="", flush=True)
            t_start = time.perf_counter()
            h, dt2 = scheme_params(shape)
            row = {"size": size, "nx": nx, "ny": ny, "precision": precision, "points": nx * ny,
                   "inner": (nx - 4) * (ny - 4)}
            state = random_state(shape, dtype)
            # numpy
            u, w, up, wq = (a.copy() for a in state)
            row["np"] = time_blocks(lambda: numpy_advance(u, w, up, wq, K2, h, dt2, False), args.repeats,
                                    args.min_block)
            del u, w, up, wq
            # warp
            wu = WarpUpdate(*state, K2, h, dt2, False)
            row["w1"] = time_blocks(wu.launch, args.repeats, args.min_block)
            row["wn"] = time_blocks(lambda: wu.launch_split(nthr), args.repeats, args.min_block)
            if not np.isfinite(wu.u_prev.numpy()[::97, ::97]).all():
                notes.append(f"{size:.0e} {precision}: non-finite warp values after timing")
            wu.close()
            del wu
            # Devito
            if have_devito:
                d = DevitoPlaneStrain(shape, precision, K2, h, dt2)
                d.set_state(*state)
                row["d1"] = time_devito(d, 1, args.repeats, args.min_block)
                if d.threaded and nthr > 1:
                    row["dn"] = time_devito(d, nthr, args.repeats, args.min_block)
                if not np.isfinite(np.asarray(d.u.data[1])[::97, ::97]).all():
                    notes.append(f"{size:.0e} {precision}: non-finite Devito values after timing")
                del d
            del state
            # Solver.step()
            if do_step:
                try:
                    solver = build_step_solver(shape, precision)
                    row["step"] = time_blocks(solver.step, args.repeats, args.min_block)
                    row["step_threads"] = len(getattr(solver, "_row_blocks", [None]))
                    del solver
                except Exception as exc:  # noqa: BLE001 (the solver is being edited elsewhere: report, go on)
                    notes.append(f"{size:.0e} {precision}: Solver.step() not timed: {type(exc).__name__}: {exc}")
            rows.append(row)
            print(f" {time.perf_counter() - t_start:.1f} s", flush=True)
            # axisymmetric numpy vs warp
            if size <= args.axi_max:
                state = random_state(shape, dtype)
                u, w, up, wq = (a.copy() for a in state)
                ar = {"size": size, "nx": nx, "ny": ny, "precision": precision, "points": nx * ny,
                      "inner": (nx - 4) * (ny - 4)}
                ar["np"] = time_blocks(lambda: numpy_advance(u, w, up, wq, K2, h, dt2, True), args.repeats,
                                       args.min_block)
                wu = WarpUpdate(*state, K2, h, dt2, True)
                ar["w1"] = time_blocks(wu.launch, args.repeats, args.min_block)
                ar["wn"] = time_blocks(lambda: wu.launch_split(nthr), args.repeats, args.min_block)
                wu.close()
                axi_rows.append(ar)
                del state, u, w, up, wq, wu

    print_tables(rows, axi_rows, nthr, have_devito)
    print()
    print(f"load average at the end: {os.getloadavg()[0]:.2f}")
    for n in notes:
        print(f"note: {n}")
    return 0


def print_tables(rows, axi_rows, nthr: int, have_devito: bool) -> None:
    print()
    print(f"plane strain, Mpt/s (higher is better); numpy: 1 thread; Devito / warp: 1 and {nthr} threads")
    head = (f"{'points':>9} {'nx x ny':>11} {'dtype':>7} | {'numpy':>7} | {'Devito1':>7} {f'Devito{nthr}':>7} | "
            f"{'warp1':>7} {f'warp{nthr}':>7} {'step':>7} | {'w1/np':>6} {'w1/D1':>6} {f'w{nthr}/D{nthr}':>6}")
    print(head)
    print("-" * len(head))
    busy = []
    for r in rows:
        g = f"{r['nx']}x{r['ny']}"
        n_np = mpts(r["inner"], r["np"][0])
        d1 = mpts(r["points"], r["d1"][0]) if "d1" in r else float("nan")
        dn = mpts(r["points"], r["dn"][0]) if "dn" in r else float("nan")
        w1 = mpts(r["inner"], r["w1"][0])
        wn = mpts(r["inner"], r["wn"][0])
        st = mpts(r["points"], r["step"][0]) if "step" in r else float("nan")
        print(f"{r['points']:>9.2e} {g:>11} {r['precision']:>7} | {fmt(n_np, 7)} | {fmt(d1, 7)} {fmt(dn, 7)} | "
              f"{fmt(w1, 7)} {fmt(wn, 7)} {fmt(st, 7)} | {fmt(w1 / n_np, 6, 2)} {fmt(w1 / d1, 6, 2)} "
              f"{fmt(wn / dn, 6, 2)}")
        b = {k: r[k][1] / r[k][0] for k in ("np", "d1", "dn", "w1", "wn", "step") if k in r}
        own = {k: mpts(r["points"], r[k][2]) for k in ("d1", "dn") if k in r}
        busy.append((r, b, own))
    print()
    print("columns: numpy = numpy_advance (interior block only); DevitoN = Operator.apply, nthreads=N, wall clock per "
          "step of a many-step apply;")
    print("warp1 = one advance_interior_rows launch (one core); warpN = N row blocks launched from N threads; step = "
          "Solver.step() (interior +")
    print("load + face Gauss-Seidel sweeps to tolerance, the Solver's own core split); ratios from the Mpt/s figures.")
    print()
    print("one-thread columns again from process CPU time (immune to other processes taking the cores), Mpt/s; "
          "busy = CPU time / wall")
    print(f"time per column (1 thread ~ 1.00, {nthr} threads ~ {nthr}.00; clearly less: the wall figures above are "
          "inflated by other load); Devito's own section timer (wall), Mpt/s:")
    head = (f"{'points':>9} {'dtype':>7} | {'numpy':>7} {'Devito1':>7} {'warp1':>7} {'w1/np':>6} {'w1/D1':>6} | "
            f"{'numpy':>5} {'D1':>5} {f'D{nthr}':>5} {'w1':>5} {f'w{nthr}':>5} {'step':>5} | {'D1 own':>7} "
            f"{f'D{nthr} own':>7}")
    print(f"{'':>17} | {'--- from process CPU time ---':^44} | {'busy':^35} |")
    print(head)
    print("-" * len(head))
    nan = float("nan")
    for r, b, own in busy:
        c_np = mpts(r["inner"], r["np"][1])
        c_d1 = mpts(r["points"], r["d1"][1]) if "d1" in r else nan
        c_w1 = mpts(r["inner"], r["w1"][1])
        cols = " ".join(fmt(b.get(k, nan), 5, 2) for k in ("np", "d1", "dn", "w1", "wn", "step"))
        print(f"{r['points']:>9.2e} {r['precision']:>7} | {fmt(c_np, 7)} {fmt(c_d1, 7)} {fmt(c_w1, 7)} "
              f"{fmt(c_w1 / c_np, 6, 2)} {fmt(c_w1 / c_d1, 6, 2)} | {cols} | {fmt(own.get('d1', nan), 7)} "
              f"{fmt(own.get('dn', nan), 7)}")
    if axi_rows:
        print()
        print("axisymmetric (numpy and warp only; Devito has no 1/r form here), Mpt/s:")
        head = (f"{'points':>9} {'nx x ny':>11} {'dtype':>7} | {'numpy':>7} | {'warp1':>7} {f'warp{nthr}':>7} | "
                f"{'w1/np':>6} | busy {'numpy':>5} {'w1':>5} {f'w{nthr}':>5}")
        print(head)
        print("-" * len(head))
        for r in axi_rows:
            n_np = mpts(r["inner"], r["np"][0])
            w1, wn = mpts(r["inner"], r["w1"][0]), mpts(r["inner"], r["wn"][0])
            g = f"{r['nx']}x{r['ny']}"
            print(f"{r['points']:>9.2e} {g:>11} {r['precision']:>7} | "
                  f"{fmt(n_np, 7)} | {fmt(w1, 7)} {fmt(wn, 7)} | {fmt(w1 / n_np, 6, 2)} | "
                  + " ".join(fmt(r[k][1] / r[k][0], 5, 2) for k in ("np", "w1", "wn")).rjust(22))


if __name__ == "__main__":
    sys.exit(main())
