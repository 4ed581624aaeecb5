#!/usr/bin/env python
"""Throughput of the warpplate time step against the memory-bandwidth bound.

For each grid size and precision this builds a :class:`warpplate.problem.Problem` with a **free bottom** (so
both the top and the bottom face are swept by the surface Gauss-Seidel solve) and the default smoothed
pressure load on the top, on a grid of roughly square aspect (ny = cells_per_h + 1 rows through the
thickness, nx chosen so that nx * ny is about the requested size), fills the displacement with random data
(uniform in [-1/2, 1/2), zero on the Dirichlet nodes and for u on the axis/mirror, starting at rest:
u^{n-1} = u^n), and times

(a) the interior update alone: ``Solver.advance_interior()`` (the edge-node and the interior kernel; captured
    as a graph and replayed, as inside the step, so that the figure is the kernels' and not the host's launch
    cost: on CUDA, and on the CPU where the interior is one launch, below 2e4 points; launched from threads
    above, as in the step);
(b) the whole ``Solver.step()``, captured as a graph where the device can: the interior update, the load (or
    the contact-edge iteration), the face solve to the solver's tolerance (one-block kernels), the log row.
    The mean number of sweeps per step is reported with it.

Timing: after a warm-up (kernel compilation and module loading excluded) each measurement is a block of
calls long enough to take at least ``--min-block`` seconds (0.2 s; at least 3 calls), the device synchronised
(``wp.synchronize_device``) before the clock is read at both ends; the figure reported is the MEDIAN over
``--repeats`` blocks of the time per call. Point-updates per second = nx * ny / (time per step).

Bandwidth bound. One interior point update must at minimum move 6 values: it reads u^n and w^n (each value
once, if the caches were perfect and every stencil neighbour were reused from cache), reads u^{n-1} and w^{n-1}
and writes u^{n+1} and w^{n+1} in place over them (the kernel writes level n+1 over level n-1, so there is no
separate output array and, with write-back caches, no extra write-allocate traffic). That is 6 x 4 B = 24 B per
point update in float32 and 6 x 8 B = 48 B in float64. The bandwidth is measured in the same run by a large
copy (two arrays of >= 256 MiB; device-to-device ``wp.copy`` on CUDA; on the CPU both ``wp.copy`` and
``np.copyto``), counting bytes read + bytes written, median of repeats. The bound is

    bound [point-updates/s] = copy bandwidth [B/s] / (24 or 48 B per point update)

(on the CPU the larger of the two copy bandwidths is used) and the achieved fraction of it is printed for the
interior kernel and for the whole step. The face sweeps touch only the 1 or 2 face rows, so they add almost
nothing to the minimal traffic: the bound is the same for both rows of the table.

The Warp CPU backend runs one kernel launch serially on ONE core; the CPU copy bandwidths are single-thread
copies too, so the CPU bound is a one-core bound.

Memory: a size is skipped (and the output says so) when its estimated peak footprint does not fit in half of
the available memory (MemAvailable of /proc/meminfo for the host, free device memory on CUDA). The estimate
counts the four state arrays plus the transient full-grid arrays the solver's face-stiffness probing allocates.
1e8 points is in the default sizes only on CUDA; on the CPU it has to be asked for with ``--sizes``.

Examples::

    python benchmarks/bench_step.py --device cpu --sizes 1e4 1e5 1e6 1e7
    python benchmarks/bench_step.py --device cuda
"""

from __future__ import annotations

import argparse
import itertools
import dataclasses
import math
import os
import re
import platform
import statistics
import sys
import time

import numpy as np
import warp as wp

BYTES_PER_POINT_VALUES = 6  # read u^n, w^n, u^{n-1}, w^{n-1}; write u^{n+1}, w^{n+1} (in place)
CPU_DEFAULT_SIZES = [1e4, 1e5, 1e6, 1e7]
CUDA_DEFAULT_SIZES = [1e4, 1e5, 1e6, 1e7, 1e8]
# peak footprint estimate, in full-grid arrays of the working precision: 4 state arrays + the two transient
# arrays of Solver._edge_stencil's probes + the random fill (host) and the copies of set-up
HOST_ARRAYS_CPU = 10
DEVICE_ARRAYS_CUDA = 9
HOST_ARRAYS_CUDA = 3


# -- environment --------------------------------------------------------------------------------------------
def mem_available_bytes() -> int | None:
    try:
        with open("/proc/meminfo") as f:
            for line in f:
                if line.startswith("MemAvailable:"):
                    return int(line.split()[1]) * 1024
    except OSError:
        pass
    return None


def cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine()


def gib(n: float) -> str:
    return f"{n / 2**30:.2f} GiB"


# -- timing -------------------------------------------------------------------------------------------------
def time_per_call(fn, sync, repeats: int, min_block: float, min_calls: int = 3) -> tuple[float, float, int]:
    """Median over ``repeats`` blocks of the time per call of ``fn``; a block has enough calls to take at least
    ``min_block`` seconds (and at least ``min_calls``). Returns (median wall seconds per call, median process CPU
    seconds per call, calls per block). On the CPU device the process CPU time is immune to other processes
    competing for the cores (the Warp CPU backend runs a launch in the calling thread); on CUDA it means little."""
    # calibrate: double the count until a block takes 1/4 of the target
    n = 1
    while True:
        sync()
        t0 = time.perf_counter()
        for _ in range(n):
            fn()
        sync()
        dt = time.perf_counter() - t0
        if dt >= 0.25 * min_block or n >= 1 << 20:
            break
        n *= 2
    calls = max(min_calls, int(math.ceil(min_block / (dt / n))))
    wall, cpu = [], []
    for _ in range(repeats):
        sync()
        c0, t0 = time.process_time(), time.perf_counter()
        for _ in range(calls):
            fn()
        sync()
        t1, c1 = time.perf_counter(), time.process_time()
        wall.append((t1 - t0) / calls)
        cpu.append((c1 - c0) / calls)
    return statistics.median(wall), statistics.median(cpu), calls


def copy_bandwidth(wp, device, nbytes: int, repeats: int, min_block: float) -> dict[str, float]:
    """Copy bandwidth (bytes read + bytes written per second) of wp.copy (and np.copyto on the CPU), as
    {name: (from wall time, from process CPU time)}."""
    out = {}
    n = nbytes // 4
    sync = lambda: wp.synchronize_device(device)  # noqa: E731
    src = wp.zeros(n, dtype=wp.float32, device=device)
    src.fill_(1.0)
    dst = wp.zeros(n, dtype=wp.float32, device=device)
    wp.copy(dst, src)
    t, c, _ = time_per_call(lambda: wp.copy(dst, src), sync, repeats, min_block)
    out["wp.copy"] = (2 * n * 4 / t, 2 * n * 4 / c if c > 0 else float("nan"))
    del src, dst
    if device.is_cpu:
        a = np.ones(n, dtype=np.float32)
        b = np.zeros_like(a)
        np.copyto(b, a)
        t, c, _ = time_per_call(lambda: np.copyto(b, a), lambda: None, repeats, min_block)
        out["np.copyto"] = (2 * n * 4 / t, 2 * n * 4 / c if c > 0 else float("nan"))
        del a, b
    return out


@wp.kernel
def _tiny(a: wp.array(dtype=wp.float32)):
    # a one-thread kernel: its launch time is the per-launch overhead
    a[0] = a[0] + 1.0


def launch_overhead(wp, device, repeats: int, min_block: float) -> tuple[float, float]:
    """(seconds per wp.launch of a one-thread kernel, seconds per host read of a 2-value array), the two
    fixed costs of a step driven from the host (the eager column)."""
    sync = lambda: wp.synchronize_device(device)  # noqa: E731
    a = wp.zeros(2, dtype=wp.float32, device=device)
    wp.launch(_tiny, dim=1, inputs=[a], device=device)
    t_launch, _, _ = time_per_call(lambda: wp.launch(_tiny, dim=1, inputs=[a], device=device), sync, repeats,
                                min_block)
    t_read, _, _ = time_per_call(lambda: (wp.launch(_tiny, dim=1, inputs=[a], device=device), a.numpy()), sync,
                              repeats, min_block)
    return t_launch, max(t_read - t_launch, 0.0)


def interior_launch_overhead(wp, device, device_name: str, repeats: int, min_block: float) -> tuple[float, float, str]:
    """(seconds per launch, seconds per replay of a recorded wp.Launch, the kernel's key) of the interior kernel the
    solver runs on ``device`` (``Solver._launch_rows``; the CPU's: one row a thread, generic) over one node: the
    host's cost of a launch the step does not capture (the CPU's threaded interior, which replays recorded
    launches: ``Solver._cpu_launches``)."""
    solver = build_contact_solver(1e4, "float32", "axisymmetric", device_name)
    sync = lambda: wp.synchronize_device(device)  # noqa: E731
    args = solver._interior_args()
    launch = lambda: solver._launch_rows(args, 2, 3, 1)  # noqa: E731
    launch()
    recorded = solver._launch_rows(args, 2, 3, 1, record=True)
    return (time_per_call(launch, sync, repeats, min_block)[0],
            time_per_call(recorded.launch, sync, repeats, min_block)[0], solver._march().key)


# -- one benchmark case -------------------------------------------------------------------------------------
def build_solver(size: int, precision: str, geometry: str, device_name: str, face_solve: str = "direct"):
    from warpplate.grid import Grid
    from warpplate.problem import Numerics, Plate, PressureLoad, Problem
    from warpplate.solver import Solver

    ny = max(5, int(round(math.sqrt(size))))
    steps = 200000 if size <= 1e6 else 20000  # the load history is tabulated to t_end: enough for every timed step
    problem = Problem(
        geometry=geometry,
        plate=Plate(bottom="free"),
        load=PressureLoad(),
        t_end=steps * 0.5 / (ny - 1),
        numerics=Numerics(cells_per_h=ny - 1, precision=precision, device=device_name, face_solve=face_solve),
        symmetric=True,
    )
    grid0 = Grid.for_problem(problem)
    nx = max(8, int(round(size / grid0.ny)))
    grid = dataclasses.replace(grid0, nx=nx, reason=f"benchmark grid {nx} x {grid0.ny} (nx replaced)")
    return Solver(problem, grid)


def build_contact_solver(size: int, precision: str, geometry: str, device_name: str, graphs: bool = True,
                         face_solve: str = "direct"):
    """The full contact step: a flat-ended punch (radius H/2) pressed at V = 0.01 c1 into a clamped plate from
    rest, so that every timed step runs the contact-edge iteration on a contact of constant size; nx = 4 ny."""
    from warpplate.grid import Grid
    from warpplate.problem import Drive, Indenter, Numerics, Plate, Problem
    from warpplate.solver import Solver

    ny = max(6, int(round(math.sqrt(size / 4.0))))
    h = 1.0 / (ny - 1)
    steps = 200000 if size <= 1e6 else 20000
    problem = Problem(
        geometry=geometry, plate=Plate(bottom="clamped"), indenter=Indenter(shape="flat", radius=0.5),
        drive=Drive(velocity=0.01), t_end=steps * 0.5 * h, observe=1.0,
        numerics=Numerics(cells_per_h=ny - 1, precision=precision, device=device_name, face_solve=face_solve),
    )
    grid0 = Grid.for_problem(problem)
    nx = max(8, int(round(size / grid0.ny)))
    grid = dataclasses.replace(grid0, nx=nx, reason=f"benchmark grid {nx} x {grid0.ny} (nx replaced)")
    solver = Solver(problem, grid)
    solver.use_graphs = graphs
    solver.use_active_region = False  # every step updates the whole grid (throughput; the saving of the active
    return solver                     # region is benchmarks/bench_active_region.py)


def fill_random(solver, seed: int = 20240601) -> None:
    """Random displacement at rest (u^{n-1} = u^n), zero on the Dirichlet nodes and for u on the axis/mirror."""
    wp = solver._wp
    g = solver.grid
    rng = np.random.default_rng(seed)
    s = solver.state
    with wp.ScopedDevice(solver.device):
        for k, (cur, prev) in enumerate(((s.u, s.u_prev), (s.w, s.w_prev))):
            host = rng.random(g.shape, dtype=solver.np_dtype)
            host -= solver.np_dtype(0.5)
            host[:, -1] = 0.0
            if not g.mirror:
                host[:, 0] = 0.0
            if solver.free_faces == 1:
                host[-1, :] = 0.0
            if k == 0 and g.mirror:
                host[:, 0] = 0.0  # u = 0 on the axis / mirror
            cur.assign(host)
            del host
            wp.copy(prev, cur)
        wp.synchronize_device(solver.device)
    s.step, s.time = 0, 0.0
    solver.from_rest = False  # the whole grid carries data


def kernel_profile(wp, solver, steps: int = 20) -> dict[str, float]:
    """Device time per step of each kernel of ``steps`` eager steps (CUDA events around every launch,
    ``wp.timing_begin``): {kernel: seconds per step}. The graph replays the same kernels without the host's
    launch gaps, so these are the kernels' own durations."""
    graphs, overlap = solver.use_graphs, solver.overlap
    solver.use_graphs = solver.overlap = False  # one stream: each kernel's own duration
    solver.step()
    wp.synchronize_device(solver.device)
    wp.timing_begin(cuda_filter=wp.TIMING_KERNEL)
    for _ in range(steps):
        solver.step()
    results = wp.timing_end()
    solver.use_graphs, solver.overlap = graphs, overlap
    per = {}
    for r in results:
        name = r.name.removeprefix("forward kernel ").rsplit("_", 1)[0]
        per[name] = per.get(name, 0.0) + r.elapsed * 1e-3 / steps
    return per


def run_case(wp, size: int, precision: str, geometry: str, device, device_name: str, repeats: int,
             min_block: float, scene: str = "load", eager_up_to: float = 0.0, profile: bool = False,
             face_solve: str = "direct", overlap: str = "auto", interior: str = "auto", tail: str = "auto",
             fork: str = "auto", graph_steps: str = "auto") -> dict:
    from warpplate.solver import CONDENSE_TAIL_FROM, GRAPH_STEPS, BoundaryNotConverged, fork_at_for

    def configure(s):  # the case's choices, on the solver before its first step
        s.overlap = overlap != "off"
        if overlap != "auto":
            s.spare_sm = overlap == "spare"
            s.search_priority = overlap == "priority"
        configure_interior(s, interior)
        s.fork_at = fork_at_for(s.device.is_cuda, s.grid.points, s.search_priority) if fork == "auto" else fork
        name, _, chunk = tail.partition("@")
        s.condense_tail_from = {"auto": s.condense_tail_from, "on": CONDENSE_TAIL_FROM, "off": None}[name]
        if chunk:
            s.tail_chunk_nodes = int(chunk)
        s.steps_per_graph = {"auto": s.steps_per_graph, "many": GRAPH_STEPS, "one": (1,)}[graph_steps]

    t0 = time.perf_counter()
    if scene == "contact":
        solver = build_contact_solver(size, precision, geometry, device_name, face_solve=face_solve)
    else:
        solver = build_solver(size, precision, geometry, device_name, face_solve)
        fill_random(solver)
    configure(solver)
    setup = time.perf_counter() - t0
    g = solver.grid
    sync = lambda: wp.synchronize_device(device)  # noqa: E731
    condensed = solver.contact.tail() if solver.contact is not None else None
    row = {"size": size, "nx": g.nx, "ny": g.ny, "points": g.points, "precision": precision, "setup_s": setup,
           "error": None, "face_solve": solver.face_solve,
           "interior": interior_as_run(interior, solver),
           "tail": "-" if condensed is None else str(condensed.chunks),
           "fork": solver.fork_at if solver.overlapped() else "-"}

    # (b) the whole step (timed first, on the freshly filled state; warm-up steps excluded)
    try:
        for _ in range(3):
            solver.step()
        sync()
        sweeps0, steps0 = solver.total_sweeps, solver.state.step
        t_step, c_step, calls = time_per_call(solver.step, sync, repeats, min_block)
        row["step_s"], row["step_cpu_s"], row["step_calls"] = t_step, c_step, calls
        row["sweeps"] = (solver.total_sweeps - sweeps0) / (solver.state.step - steps0)
        row["rows"] = getattr(solver, "interior_rows_used", None)  # the step's interior: rows a thread (its
        lead = getattr(solver, "interior_lead_used", (0, 0))  # lead's first, where it has one)
        if lead[0] and row["rows"]:
            row["rows"] = f"{lead[1]}/{row['rows']}"
        row["streams"] = ("2" + "s" * bool(solver.spare_sm) + "p" * bool(solver.search_priority)
                          if solver.overlapped() else "1")
        # the same steps as Solver.advance takes them in a run: BATCH at a time (graphs of several steps)
        t_batch = time_per_call(lambda: solver.advance(BATCH), sync, repeats, min_block)[0]
        row["batch_s"] = t_batch / BATCH
        if device.is_cuda:  # the host's part: the time to issue ISSUED steps without waiting for the device (fewer
            solver.sync()  # than the log holds, so no read among them); near the step's time: the host is the limit
            sync()
            t0 = time.perf_counter()
            for _ in range(ISSUED):
                solver.step()
            row["issue_s"] = (time.perf_counter() - t0) / ISSUED
            sync()
    except BoundaryNotConverged as exc:
        row["error"] = f"Gauss-Seidel did not converge: {exc}"
        return row
    if size <= eager_up_to:  # the same step with the same launches, not captured (a host loop on the conditions)
        other = (build_contact_solver(size, precision, geometry, device_name, graphs=False, face_solve=face_solve)
                 if scene == "contact" else build_solver(size, precision, geometry, device_name, face_solve))
        configure(other)
        if scene != "contact":
            other.use_graphs = False
            fill_random(other)
        for _ in range(3):
            other.step()
        sync()
        row["eager_s"] = time_per_call(other.step, sync, repeats, min_block)[0]
        del other
    if profile:
        row["profile"] = kernel_profile(wp, solver)

    # (a) the interior kernel alone, repeated on the same arrays (it maps level n-1 -> n+1 in place, so the
    # repeated launches alternate between two bounded states)
    s = solver.state
    axi, mirror = solver._flags
    # the interior update as the step does it: one launch (GPU), or one launch per row block from parallel
    # threads (CPU with several cores; Solver.advance_interior)
    launch = solver.advance_interior
    if device.is_cuda or len(solver._row_blocks) == 1:  # as inside the step's graph: captured (on the CPU too,
        # where the interior is one launch: Warp's CPU graphs), so the figure is the kernels', not the host's
        with wp.ScopedDevice(device), wp.ScopedCapture(device=device) as cap:
            solver.advance_interior()
        graph = cap.graph
        launch = lambda: wp.capture_launch(graph)  # noqa: E731
    launch()
    launch()
    sync()
    t_int, c_int, calls = time_per_call(launch, sync, repeats, min_block)
    row["interior_s"], row["interior_cpu_s"], row["interior_calls"] = t_int, c_int, calls
    if not (np.isfinite(s.u_prev.numpy()[1:-1:97, 1:-1:97]).all()):
        row["error"] = "non-finite values after timing"
    del solver, s
    return row


BATCH = 64  # steps of one Solver.advance call (column 'batch')
ISSUED = 64  # steps issued back to back for the host's part of a CUDA step (column 'host')


INTERIOR_CHOICE = re.compile(r"(auto|march|pairs|rows)(?:\+([1-3]))?(?:p(\d{1,2}))?(?:@(\d{1,3}))?(?:r(\d{1,2}))?(?:l(\d{1,3}))?")
INTERIOR_HELP = ("auto (the solver's own), rows (each thread one whole row: Solver.interior_by_rows, the CPU's; no "
                 "options), march (each thread down rows of a column) or pairs (two columns a thread, "
                 "each row's two values one load: Solver.interior_pairs, grids of an even number of columns; one "
                 "node ahead, no register cap), optionally +K (K = 1 to 3 "
                 "nodes loaded ahead, Solver.interior_ahead), pP (the lines P = 2 to 64 rows ahead fetched into "
                 "L2, p0 none: Solver.interior_prefetch), @R (at most R registers a thread on CUDA, "
                 "Solver.interior_registers, 16 <= R <= 255) and rN (N = 1 to 64 rows a thread on CUDA, "
                 "Solver.interior_rows; none: by the launch's waves) and lP (the first P = 0 to 100 percent of "
                 "the rows, dispatched first, 3 (float32) / 8 (float64) rows a thread, the rest at the rows of rN "
                 "or the solver's: Solver.interior_lead), in that order: e.g. march+3p8@80r16, pairsr8l40")


def interior_choice(name: str) -> tuple[int | None, int | None, int | None, int | None, bool | None,
                                         bool | None, float | None] | None:
    """(``Solver.interior_ahead``, ``Solver.interior_registers``, ``Solver.interior_prefetch``,
    ``Solver.interior_rows``, ``Solver.interior_pairs``, ``Solver.interior_by_rows``, ``Solver.interior_lead``)
    for an ``--interior`` choice (None: the solver's own), or None where ``name`` is not one
    (``INTERIOR_HELP``)."""
    from warpplate.kernels.elastodynamics import prefetch_allowed

    m = INTERIOR_CHOICE.fullmatch(name)
    if (m is None or (m[4] is not None and not 16 <= int(m[4]) <= 255)
            or (m[3] is not None and not prefetch_allowed(int(m[3])))
            or (m[5] is not None and not 1 <= int(m[5]) <= 64)
            or (m[6] is not None and not 0 <= int(m[6]) <= 100)
            or (m[1] != "march" and (m[2] is not None or m[4] is not None))
            or (m[1] == "rows" and name != "rows")):
        return None
    return (*(int(v) if v else None for v in (m[2], m[4], m[3], m[5])),
            {"auto": None, "march": False, "pairs": True, "rows": None}[m[1]],
            {"auto": None, "march": False, "pairs": False, "rows": True}[m[1]],
            None if m[6] is None else int(m[6]) / 100)


def interior_as_run(name: str, solver) -> str:
    """``--interior`` ``name`` with ``auto`` replaced by the update ``solver`` runs (``rows``, ``pairs`` or
    ``march``)."""
    return name.replace("auto", "rows" if solver._by_rows() else "pairs" if solver._pairs() else "march", 1)


def configure_interior(solver, name: str) -> None:
    """The interior update of ``--interior`` ``name`` on ``solver``."""
    *march, pairs, by_rows, lead = interior_choice(name)
    solver.interior_ahead, solver.interior_registers, solver.interior_prefetch, solver.interior_rows = march
    if lead is not None:
        solver.interior_lead = lead
    if pairs is not None:
        solver.interior_pairs = pairs
    if by_rows is not None:
        solver.interior_by_rows = by_rows


# -- the driver ---------------------------------------------------------------------------------------------
def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--device", choices=("cpu", "cuda", "auto"), default="auto")
    p.add_argument("--sizes", nargs="+", type=float, default=None,
                   help="grid point counts (default 1e4 1e5 1e6 1e7 1e8 on cuda, 1e4 ... 1e7 on cpu)")
    p.add_argument("--precision", nargs="+", choices=("float32", "float64"), default=["float32", "float64"])
    p.add_argument("--repeats", type=int, default=5, help="timed blocks per measurement (median reported)")
    p.add_argument("--geometry", choices=("plane", "axisymmetric"), default="axisymmetric")
    p.add_argument("--face-solve", nargs="+", choices=("auto", "direct", "sweeps"), default=["auto"],
                   help="the surface solve(s) to time, side by side (default auto: the solver's choice, "
                        "solver.face_solve_for, shown in column 'solve' as the solve it picked; before the "
                        "thirteenth session the default was direct)")
    p.add_argument("--overlap", nargs="+", choices=("auto", "on", "spare", "priority", "off"), default=["auto"],
                   help="spare: the interior below row 2 on a second CUDA stream beside the face solve, in blocks "
                        "that leave one SM free for it (Solver.overlap and Solver.spare_sm); on: the same over "
                        "every SM (spare_sm off); priority: over every SM, the step's chain (the face solve's stream) "
                        "at the higher priority (Solver.search_priority); auto: the solver's defaults (priority "
                        "from PRIORITY_FROM grid points); off: one stream; "
                        "several: side by side (column 'str', the streams the step used, 2s for spare, 2p for "
                        "priority; always 1 on the CPU)")
    p.add_argument("--interior", nargs="+", default=["auto"],
                   help=f"the interior update: {INTERIOR_HELP}; several: side by side (column 'intr')")
    p.add_argument("--fork", nargs="+", choices=("auto", "start", "search"), default=["auto"],
                   help="CUDA, two streams: where the second stream forks (Solver.fork_at): as the solver chooses "
                        "(auto: at the start where the chain has the higher priority, else at the search from "
                        "FORK_AT_SEARCH_FROM grid points, else at the start), at the step's "
                        "start, or just before the one-block search (after the edges, face body and tails); "
                        "several: side by side (column 'fork')")
    p.add_argument("--tail", nargs="+", default=["auto"],
                   help="contact: the top face's traction-free tail condensed out of the search as the solver "
                        "chooses (auto: Solver.condense_tail_from: on CUDA from CONDENSE_TAIL_FROM tail nodes, from "
                        "CONDENSE_TAIL_FROM_FLOAT32_SWEEPS with the float32 sweeps; never on the CPU), from "
                        "CONDENSE_TAIL_FROM nodes on (on), or never (off); on@N: on, in chunks of at least N nodes "
                        "(Solver.tail_chunk_nodes, 2 <= N; default face_tail.CHUNK_NODES); several: side by side "
                        "(column 'tail': its chunks, - where not condensed)")
    p.add_argument("--graph-steps", choices=("auto", "many", "one"), default="auto",
                   help="the steps a graph of Solver.advance (column 'batch') may hold: as the solver chooses "
                        "(auto: Solver.steps_per_graph, GRAPH_STEPS), GRAPH_STEPS (many), or one step a graph "
                        "(one)")
    p.add_argument("--scene", choices=("load", "contact"), default="load",
                   help="load: pressure on a free plate (both faces swept); contact: the full contact step (a flat "
                        "punch pressed into a clamped plate)")
    p.add_argument("--eager-up-to", type=float, default=1e6,
                   help="also time the step run eagerly (not captured as a graph) up to this many points")
    p.add_argument("--min-block", type=float, default=0.2, help="minimum seconds per timed block (default 0.2)")
    p.add_argument("--copy-mib", type=int, default=None,
                   help="size of each copy array in MiB (>= 256; default 256 on cpu, 1024 on cuda)")
    p.add_argument("--profile", action="store_true",
                   help="also print each kernel's device time per step (CUDA only: CUDA events around the launches "
                        "of 20 eager steps)")
    a = p.parse_args(argv)
    if a.repeats < 1:
        p.error("--repeats must be >= 1")
    if a.copy_mib is not None and a.copy_mib < 256:
        p.error("--copy-mib must be >= 256")
    for name in a.tail:
        chunked = re.fullmatch(r"on@(\d{1,5})", name)
        if name not in ("auto", "on", "off") and not (chunked and int(chunked[1]) >= 2):
            p.error(f"--tail {name!r} is out of range: allowed auto, on, off or on@N with N >= 2 nodes a chunk")
    for name in a.interior:
        if interior_choice(name) is None:
            p.error(f"--interior {name!r} is out of range: allowed {INTERIOR_HELP}")
    return a


def main(argv=None) -> int:
    args = parse_args(argv)
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
    from warpplate.device import select_device

    device = select_device(args.device)
    import warp as wp

    if args.profile and not device.is_cuda:
        print("error: --profile needs a CUDA device (it times kernels with CUDA events); got --device "
              f"{args.device} = {device.alias}", file=sys.stderr)
        return 2

    device_name = "cpu" if device.is_cpu else device.alias
    sizes = args.sizes or (CPU_DEFAULT_SIZES if device.is_cpu else CUDA_DEFAULT_SIZES)
    sizes = [int(round(s)) for s in sizes]
    copy_mib = args.copy_mib or (256 if device.is_cpu else 1024)

    print("warpplate step benchmark")
    print(f"  device      : {device.alias}  {device.name if device.is_cuda else cpu_model()}")
    if device.is_cuda:
        print(f"                {gib(device.total_memory)} device memory, {gib(device.free_memory)} free; "
              f"host CPU: {cpu_model()}")
    else:
        print(f"                {os.cpu_count()} logical CPUs; the Warp CPU backend runs each launch serially "
              f"on ONE core")
    print(f"  versions    : warp {wp.__version__}, numpy {np.__version__}, python {platform.python_version()}")
    if args.scene == "contact":
        print(f"  precision   : {' '.join(args.precision)}; geometry {args.geometry}; the full contact step: flat punch "
              f"(radius H/2) at V = 0.01 c1 into a clamped plate from rest, nx = 4 ny")
    else:
        print(f"  precision   : {' '.join(args.precision)}; geometry {args.geometry}; free bottom (both faces swept), "
              f"pressure load on top; random initial displacement at rest")
    print(f"  timing      : median of {args.repeats} blocks of >= {args.min_block} s (>= 3 calls), device "
          f"synchronised at both ends; warm-up excluded")
    print(f"  traffic     : {BYTES_PER_POINT_VALUES} values per point update (read u^n, w^n, u^n-1, w^n-1; write "
          f"u^n+1, w^n+1 in place) = 24 B float32 / 48 B float64")

    # copy bandwidth (the bound)
    host_avail = mem_available_bytes()
    copy_bytes = copy_mib * 2**20
    if device.is_cpu and host_avail is not None and 4 * copy_bytes > 0.5 * host_avail:
        copy_bytes = max(256 * 2**20, int(0.125 * host_avail) // 2**20 * 2**20)
    bw = copy_bandwidth(wp, device, copy_bytes, args.repeats, args.min_block)
    for k, (v, vc) in bw.items():
        extra = f"; {vc / 1e9:.2f} GB/s from process CPU time" if device.is_cpu else ""
        print(f"  bandwidth   : {k:9s} {v / 1e9:8.2f} GB/s  (2 arrays of {copy_bytes // 2**20} MiB, read + write "
              f"counted, median of {args.repeats}{extra})")
    bw_name = max(bw, key=lambda k: bw[k][0])
    bandwidth = bw[bw_name][0]
    bandwidth_cpu = max(v[1] for v in bw.values())
    print(f"  bound       : {bw_name} bandwidth / bytes per point update: "
          f"{bandwidth / 24 / 1e6:.1f} Mpt/s float32, {bandwidth / 48 / 1e6:.1f} Mpt/s float64")
    t_launch, t_read = launch_overhead(wp, device, args.repeats, args.min_block)
    print(f"  overhead    : {t_launch * 1e6:.1f} us per wp.launch (one-thread kernel), {t_read * 1e6:.1f} us per "
          f"host read of the convergence scalar (after a launch)")
    t_march, t_replay, name = interior_launch_overhead(wp, device, device_name, args.repeats, args.min_block)
    print(f"  interior    : {t_march * 1e6:.1f} us per launch of {name} (Solver._launch_rows, generic arguments), "
          f"{t_replay * 1e6:.1f} us per replay of it recorded (wp.launch(record_cmd=True))")
    print()

    rows, notes = [], []
    for size, precision, face_solve, overlap, interior, tail, fork in itertools.product(
            sizes, args.precision, args.face_solve, args.overlap, args.interior, args.tail, args.fork):
        item = 4 if precision == "float32" else 8
        host_avail = mem_available_bytes()
        if device.is_cpu:
            need_host, need_dev = HOST_ARRAYS_CPU * size * item, 0
        else:
            need_host, need_dev = HOST_ARRAYS_CUDA * size * item, DEVICE_ARRAYS_CUDA * size * item
        why = None
        if host_avail is not None and need_host > 0.5 * host_avail:
            why = f"needs ~{gib(need_host)} host memory, more than half of the {gib(host_avail)} available"
        elif device.is_cuda and need_dev > 0.5 * device.free_memory:
            why = f"needs ~{gib(need_dev)} device memory, more than half of the {gib(device.free_memory)} free"
        if why:
            notes.append(f"skipped {size:.0e} {precision}: {why}")
            print(f"  [skip] {size:.0e} {precision}: {why}", flush=True)
            continue
        print(f"  [run ] {size:.0e} {precision} {face_solve} overlap {overlap} interior {interior} tail {tail} "
              f"fork {fork} ...", end="", flush=True)
        row = run_case(wp, size, precision, args.geometry, device, device_name, args.repeats, args.min_block,
                       args.scene, args.eager_up_to, args.profile, face_solve, overlap, interior, tail, fork,
                       args.graph_steps)
        row["bound"] = bandwidth / (BYTES_PER_POINT_VALUES * item)
        row["bound_cpu"] = bandwidth_cpu / (BYTES_PER_POINT_VALUES * item)
        rows.append(row)
        if row["error"]:
            notes.append(f"{size:.0e} {precision}: {row['error']}")
            print(f" {row['error']}", flush=True)
        else:
            print(f" set-up {row['setup_s']:.1f} s, interior {row['interior_calls']} and step "
                  f"{row['step_calls']} calls per block", flush=True)

    print()
    head = (f"{'points':>9} {'nx x ny':>13} {'prec':>7} {'solve':>6} {'str':>3} {'intr':>9} {'R':>4} {'tail':>4} {'fork':>6} | {'interior':>10} {'Mpt/s':>9} {'%bound':>7} | "
            f"{'step':>10} {'Mpt/s':>9} {'%bound':>7} {'host':>8} {'batch':>8} {'%bound':>7} {'GS/step':>7} {'int/step':>8} {'us/sweep':>8} | {'bound Mpt/s':>11}"
            f" | {'eager step':>10} {'graph x':>7}")
    print(head)
    print("-" * len(head))
    for r in rows:
        grid = f"{r['nx']}x{r['ny']}"
        if r["error"] and "step_s" not in r:
            print(f"{r['points']:>9.2e} {grid:>13} {r['precision']:>7} {r['face_solve']:>6} | {r['error']}")
            continue
        pi = r["points"] / r["interior_s"]
        ps = r["points"] / r["step_s"]
        print(f"{r['points']:>9.2e} {grid:>13} {r['precision']:>7} {r['face_solve']:>6} {r['streams']:>3} {r['interior']:>9} {r.get('rows') or '-':>4} {r['tail']:>4} {r['fork']:>6} | "
              f"{fmt_t(r['interior_s']):>10} {pi / 1e6:>9.1f} "
              f"{100 * pi / r['bound']:>6.1f}% | {fmt_t(r['step_s']):>10} {ps / 1e6:>9.1f} "
              f"{100 * ps / r['bound']:>6.1f}% {fmt_t(r['issue_s']) if 'issue_s' in r else '':>8} "
              f"{fmt_t(r['batch_s']):>8} {100 * r['points'] / r['batch_s'] / r['bound']:>6.1f}% "
              f"{r['sweeps']:>7.1f} {100 * r['interior_s'] / r['step_s']:>7.1f}% "
              f"{fmt_sweep(r):>8} | "
              f"{r['bound'] / 1e6:>11.1f} | "
              + (f"{fmt_t(r['eager_s']):>10} {r['eager_s'] / r['step_s']:>7.2f}" if "eager_s" in r else f"{'':>10} {'':>7}"))
    print()
    print("interior: the interior update (Solver.advance_interior; a graph replay on CUDA); step: Solver.step() "
          "(interior + load or contact-edge iteration + face sweeps to tolerance), captured as a graph where the "
          "device can;")
    print("str: the CUDA streams of the step (2: the interior below row 2 beside the face solve, Solver.overlapped; "
          "2s: in blocks that leave one SM free for it, Solver.spare_sm; 2p: the face solve's stream at the higher "
          "priority, Solver.search_priority); R: rows a thread of the step's interior launch (Solver.interior_rows; "
          "L/R: L in its lead, Solver.interior_lead);")
    print(f"host (CUDA): the host's time to issue one step (Solver.step() of {ISSUED} steps back to back, not waiting for "
          "the device): near step, the host sets the pace;")
    print(f"batch: the time per step of Solver.advance({BATCH}), as a run takes its steps (graphs of "
          "several steps where the step is captured);")
    print("eager step: the same launches not captured (host loop on the device conditions); graph x = eager / graph;")
    print("Mpt/s = nx*ny point updates per second; %bound = fraction of the copy-bandwidth bound; GS/step = mean "
          "Gauss-Seidel")
    print("sweeps per step; int/step = interior time / step time (the rest is the face solve and launch/host "
          "overhead);")
    print("us/sweep = (step - interior) / GS/step: what the rest of the step costs per face sweep (the sweeps, the "
          "contact search or load, the step's other kernels; n/a where the eager interior costs more than the step).")
    if device.is_cpu and rows:
        print_process_time_table(rows)
    if args.profile:
        print_profile_table(rows)
    for n in notes:
        print(f"note: {n}")
    return 0


def print_process_time_table(rows) -> None:
    """The CPU-device figures again, from process CPU time, and how busy the process was (CPU time / wall time):
    below ~95% other processes were competing for the cores and the wall-clock figures above are inflated."""
    print()
    print("CPU device, from process CPU time (immune to other load on the machine; bound from the process-time copy "
          "bandwidth):")
    head = (f"{'points':>9} {'prec':>7} {'solve':>6} | {'interior':>10} {'Mpt/s':>9} {'%bound':>7} {'busy':>6} | {'step':>10} "
            f"{'Mpt/s':>9} {'%bound':>7} {'busy':>6} {'int/step':>8}")
    print(head)
    print("-" * len(head))
    contended = False
    for r in rows:
        if "interior_cpu_s" not in r:
            continue
        pi, ps = r["points"] / r["interior_cpu_s"], r["points"] / r["step_cpu_s"]
        bi, bs = r["interior_cpu_s"] / r["interior_s"], r["step_cpu_s"] / r["step_s"]
        contended |= min(bi, bs) < 0.95
        print(f"{r['points']:>9.2e} {r['precision']:>7} {r['face_solve']:>6} | {fmt_t(r['interior_cpu_s']):>10} "
              f"{pi / 1e6:>9.1f} "
              f"{100 * pi / r['bound_cpu']:>6.1f}% {100 * bi:>5.0f}% | {fmt_t(r['step_cpu_s']):>10} {ps / 1e6:>9.1f} "
              f"{100 * ps / r['bound_cpu']:>6.1f}% {100 * bs:>5.0f}% {100 * r['interior_cpu_s'] / r['step_cpu_s']:>7.1f}%")
    if contended:
        print("warning: busy < 95% somewhere: other processes competed for the CPU during the run, so the wall-clock "
              "table above is inflated there; trust the process-time figures (or run again on an idle machine).")


def print_profile_table(rows) -> None:
    """Each kernel's device time per step (eager steps, CUDA events), and their sum against the captured step."""
    print()
    print("kernel device time per step (us; eager steps, CUDA events around each launch):")
    for r in rows:
        if "profile" not in r:
            continue
        per = r["profile"]
        total = sum(per.values())
        parts = ", ".join(f"{k} {v * 1e6:.1f}" for k, v in sorted(per.items(), key=lambda kv: -kv[1]))
        print(f"  {r['points']:.0e} {r['precision']} {r['face_solve']}: sum {total * 1e6:.1f} of the captured step's "
              f"{r['step_s'] * 1e6:.1f} (the rest: graph node gaps): {parts}")


def fmt_sweep(r) -> str:
    extra = r["step_s"] - r["interior_s"]
    return "n/a" if extra <= 0 or r["sweeps"] <= 0 else f"{1e6 * extra / r['sweeps']:.1f}"


def fmt_t(t: float) -> str:
    if t < 1e-3:
        return f"{t * 1e6:.1f} us"
    if t < 1.0:
        return f"{t * 1e3:.2f} ms"
    return f"{t:.3f} s"


if __name__ == "__main__":
    sys.exit(main())
