#!/usr/bin/env python
"""How many rows one thread of ``advance_interior`` should march down, by grid size: the measurement behind
``solver.interior_rows``.

A thread that marches down R rows of its column keeps the 3 x 3 neighbourhood in registers and loads three new
values of u and of w per node (instead of nine), but a grid of nx x ny points has only nx ny / R threads: on a
small grid a large R leaves the GPU nearly empty and the time is one thread's chain of R dependent nodes. For
each size (the square grids of ``bench_step.py``, random data) and precision this times the interior kernel
alone with R = 1, 2, 4, 8, 16, 32 (on CUDA ten launches captured as one graph and replayed, wall time; on the
CPU the process CPU time of ten launches, which run in the calling thread; medians of
``--repeats`` blocks) and prints the time per update, the threads launched, the best R and the R that
``solver.interior_rows`` picks. ``--block-dims`` times each R with other threads per block too (Warp's
default is 256; a block of more threads covers more of a row, longer runs of each array in memory; an SM holds
at most 768 threads of the float32 march's 80 registers, 512 of float64's 116: ``device.resident_blocks``).

    python benchmarks/interior_rows.py --device cuda --sizes 1e4 1e5 2e5 1e6 4e6 1.6e7
    python benchmarks/interior_rows.py --device cuda --sizes 1.6e7 --block-dims 128 256 512
    python benchmarks/interior_rows.py --device cuda --sizes 2e5 1.6e7 --interior march march@64
    python benchmarks/interior_rows.py --device cuda --sizes 1.6e7 1e8 --rows 15 16 24 31 32
"""

import argparse
import functools
import os
import sys
from typing import Any

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.bench_step import (INTERIOR_HELP, build_solver, configure_interior, copy_bandwidth,  # noqa: E402
                                   fill_random, fmt_t, interior_as_run, interior_choice, time_per_call)

CHOICES = (1, 2, 4, 8, 16, 32)
LAUNCHES = 10  # launches per timed call (one graph on CUDA)


@functools.cache
def stream_kernel():
    """The march's memory traffic without its stencil (``--ceiling``): each thread down `rows` rows of its
    column, a node reading u, w, u_prev, w_prev and writing u_prev, w_prev (6 values: the bound's count) with no
    neighbours and no arithmetic to speak of: what this access pattern allows on the device; `prefetch` > 0:
    with the lines `prefetch` rows ahead fetched into L2 (``elastodynamics.prefetch_l2``, as the march's)."""
    import warp as wp

    from warpplate.kernels.elastodynamics import prefetch_l2

    def stream_rows(pu: wp.uint64, pw: wp.uint64, pu_prev: wp.uint64, pw_prev: wp.uint64, ny: int, nx: int,
                    h: Any, first_row: int, last_row: int, rows: int, prefetch: int):
        jb, ib = wp.tid()
        u = wp.array(ptr=pu, shape=(ny, nx), dtype=type(h))
        w = wp.array(ptr=pw, shape=(ny, nx), dtype=type(h))
        u_prev = wp.array(ptr=pu_prev, shape=(ny, nx), dtype=type(h))
        w_prev = wp.array(ptr=pw_prev, shape=(ny, nx), dtype=type(h))
        i = 2 + ib
        j0 = first_row + jb * rows
        for j in range(j0, wp.min(j0 + rows, last_row)):
            if prefetch > 0:
                jp = wp.min(j + prefetch, ny - 1)
                prefetch_l2(u, jp, i)
                prefetch_l2(w, jp, i)
                prefetch_l2(u_prev, jp, i)
                prefetch_l2(w_prev, jp, i)
            # (level n+1 = 2 u^n - u^{n-1}: bounded under repeats, as the march's)
            u_prev[j, i] = h.dtype(2.0) * u[j, i] - u_prev[j, i]
            w_prev[j, i] = h.dtype(2.0) * w[j, i] - w_prev[j, i]

    return wp.kernel(stream_rows, module="unique", enable_backward=False)


def time_rows(wp, solver, rows: int, repeats: int, min_block: float, block_dim: int = 256,
              ceiling: int | None = None) -> float:
    """Seconds per launch of the interior kernel (``solver``'s: its ``interior_registers``) over the whole interior
    with ``rows`` rows per thread and ``block_dim`` threads per block (``ceiling``: ``stream_kernel`` instead,
    with that prefetch)."""
    g = solver.grid
    j0, j1, width = 2, g.ny - 2, g.nx - 4
    args = solver._march_inputs(solver._interior_args(), j0, j1, rows, width)
    dim = (-(-(j1 - j0) // rows), -(-width // 2) if solver._pairs() else width)
    kernel = solver._march()
    if ceiling is not None:
        args = solver._interior_args()[:6] + [solver._h, j0, j1, rows, ceiling]
        kernel = stream_kernel()

    def launches():
        for _ in range(LAUNCHES):
            wp.launch(kernel, dim=dim, inputs=args, block_dim=block_dim)

    with wp.ScopedDevice(solver.device):
        launches()  # compile, warm up
        fn = launches
        if solver.device.is_cuda:
            with wp.ScopedCapture() as cap:
                launches()
            fn = lambda: wp.capture_launch(cap.graph)  # noqa: E731
        t, cpu, _ = time_per_call(fn, lambda: wp.synchronize_device(solver.device), repeats, min_block)
    # (on the CPU the launch runs in this thread: its process CPU time, which other processes do not inflate)
    return (cpu if solver.device.is_cpu else t) / LAUNCHES


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--device", choices=("cpu", "cuda"), default="cuda")
    p.add_argument("--sizes", nargs="+", type=float, default=[1e4, 1e5, 2e5, 1e6, 4e6, 1.6e7])
    p.add_argument("--precision", nargs="+", choices=("float32", "float64"), default=["float32", "float64"])
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--min-block", type=float, default=0.1)
    p.add_argument("--block-dims", nargs="+", type=int, default=[256],
                   help="threads per block to time (default 256, Warp's default and the solver's)")
    p.add_argument("--interior", nargs="+", default=["auto"],
                   help=f"{INTERIOR_HELP}; several: each timed (column 'interior')")
    p.add_argument("--rows", nargs="+", type=int, default=list(CHOICES), metavar="R",
                   help=f"rows a thread to time (default {' '.join(map(str, CHOICES))}; 1 to 64)")
    p.add_argument("--ceiling", nargs="*", type=int, default=None, metavar="P",
                   help="also time the march's memory traffic without its stencil (stream_kernel), each R, with "
                        "the lines P rows ahead fetched into L2 (each P given; none: P = 0, no prefetch)")
    a = p.parse_args(argv)
    if any(not 1 <= r <= 64 for r in a.rows):
        p.error(f"--rows {a.rows}: allowed 1 to 64 rows a thread")
    if any(b < 32 or b > 1024 or b % 32 for b in a.block_dims):
        p.error(f"--block-dims {a.block_dims}: allowed multiples of 32 from 32 to 1024")
    for name in a.interior:
        if interior_choice(name) is None:
            p.error(f"--interior {name!r} is out of range: allowed {INTERIOR_HELP}")
        if name == "rows" or (name.startswith("auto") and a.device == "cpu"):
            p.error(f"--interior {name!r}: one whole row a thread (the CPU's interior) has no rows a thread to "
                    "choose; allowed here: march or pairs (bench_step.py --interior rows times it)")
    from warpplate.kernels.elastodynamics import prefetch_allowed

    if not all(prefetch_allowed(c) for c in a.ceiling or []):
        p.error(f"--ceiling {a.ceiling}: allowed 0 (no prefetch) or 2 to 64 rows ahead")
    import warp as wp

    from warpplate.solver import interior_rows

    wp.config.quiet = True
    wp.init()
    if a.device == "cuda" and not wp.is_cuda_available():
        print("error: --device cuda: no CUDA device (allowed: cpu, or a machine with a GPU)", file=sys.stderr)
        return 2
    dev = wp.get_device(a.device)
    bandwidth = max(wall for wall, _ in copy_bandwidth(wp, dev, 1 << (30 if dev.is_cuda else 28), a.repeats,
                                                       a.min_block).values())
    print(f"device: {dev.name} ({dev.alias}), warp {wp.config.version}; copy bandwidth {bandwidth / 1e9:.0f} GB/s "
          "(the bound: 24 / 48 B a point update, float32 / float64)")
    head = ("| points | nx x ny | precision | interior | block | " + " | ".join(f"R = {r}" for r in a.rows)
            + " | best | picked | Mpt/s best | % of bound |")
    print(head)
    print("|" + " --- |" * (head.count("|") - 1))
    for size in a.sizes:
        for prec in a.precision:
            s = build_solver(int(size), prec, "axisymmetric", a.device)
            fill_random(s)
            kernels = [(i, None) for i in a.interior]
            kernels += [] if a.ceiling is None else [(f"ceiling p{c}", c) for c in a.ceiling or [0]]
            for (interior, ceiling), block in ((k, b) for k in kernels for b in a.block_dims):
                configure_interior(s, "march" if ceiling is not None else interior)
                if interior.startswith("pairs") and not s._pairs():
                    print(f"  ({interior} at {s.grid.nx} columns, an odd number: the march one column a thread)")
                times = {}
                for r in a.rows:
                    try:
                        times[r] = time_rows(wp, s, r, a.repeats, a.min_block, block, ceiling)
                    except RuntimeError as err:  # too many threads for the kernel's registers
                        print(f"  (R = {r}, block {block}: {err})", flush=True)
                best = min(times, key=times.get) if times else None
                columns = -(-(s.grid.nx - 4) // 2) if s._pairs() else s.grid.nx - 4  # threads a row of them
                picked = interior_rows(s.device.is_cpu, s.grid.ny - 4, columns, prec == "float32", s._pairs())
                cells = " | ".join(f"{fmt_t(times[r])} ({-(-(s.grid.ny - 4) // r) * columns})"
                                   if r in times else "-" for r in a.rows)
                ratio = f"({times[picked] / times[best]:.2f}x best)" if picked in times else ""
                rate = (s.grid.ny - 4) * (s.grid.nx - 4) / times[best] if best else float("nan")
                bound = bandwidth / (24 if prec == "float32" else 48)
                print(f"| {size:.0e} | {s.grid.nx} x {s.grid.ny} | {prec} | {interior_as_run(interior, s)} | {block} | {cells} | {best} | {picked} "
                      f"{ratio} | {rate / 1e6:.0f} | {100 * rate / bound:.1f} |", flush=True)
    print("(each cell: time per interior update (threads launched); picked: solver.interior_rows, the chain not at "
          "the higher priority)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
