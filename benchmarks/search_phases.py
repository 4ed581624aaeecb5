#!/usr/bin/env python
"""Where the one-block contact search spends its time, phase by phase, and what its block primitives cost.

(1) Phases. The contact scene of ``bench_step.py --scene contact`` (a flat punch of radius H/2 pressed at
V = 0.01 c1 into a clamped plate, nx = 4 ny), stepped eagerly with the search built ``timed``
(``kernels.contact.search_contact_kernel(direct, timed=True)``): thread 0 reads the SM's cycle counter
(``clock64``) at the end of each phase, and the global timer (ns) at the start and the end, which converts
cycles to time. Phases: the face body (narrow faces), the prediction and first set, and per trial the face
solve, (a) and (b) and the set's summary with their block reduction, the tally and its reduction (a moving
trial only), the move; then
what is left before the log row (nothing since the summary went into the trials), and the log row. Printed: the median over ``--steps`` steps of each phase (trials beyond the first
summed), the median trials per step, and the kernel's whole duration from the stamps.

(2) Primitives, one block of ``--threads`` threads looping ``--loops`` times (cycles per iteration from clock64,
ns from the global timer): a barrier (``block_sync``), a scalar block maximum (Warp's ``tile_max``, and
``block_max``, which a colour's check uses), a trial's vec12d reduction (``tile_reduce`` of ``trial_join``, and
``block_trial_join``, which the trials use), a round trip through global memory (store, barrier,
load a neighbour's value: a reduction level of the direct solve or a colour pass with its data in memory), and
the same through a shared-memory tile (``tile_scatter_masked`` with its barrier, then a neighbour's element),
and a level of the direct solve's parallel cyclic reduction on held equations (float64 and float32).

On the CPU the stamps are zero; the script is for CUDA (``--device cuda``).

Example::

    python benchmarks/search_phases.py --device cuda --sizes 1e4 2e5 1.6e7 --face-solve direct sweeps
    python benchmarks/search_phases.py --device cuda --sizes 1.6e7 --face-solve direct --streams one two
"""

from __future__ import annotations

import argparse
import os
import sys
from typing import Any

import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))

import warp as wp  # noqa: E402

from warpplate.kernels.contact import (STAMP_BODY, STAMP_END, STAMP_NS, STAMP_SET, STAMP_START,  # noqa: E402
                                       STAMP_SUMMARY, TIMED_TRIALS, TRIAL_STAMPS, block_trial_join, trial_join,
                                       vec12d)
from warpplate.kernels.control import block_max, block_sync, global_ns, sm_clock  # noqa: E402
from warpplate.kernels.surfaces import PCR_SLOTS, Equation, normalized, reduce_reduced  # noqa: E402

PRIMITIVE_THREADS = 256
PHASES = ("face body", "set", "solve", "(a),(b)", "tally", "move", "summary", "log row")


def phase_table(solver, steps: int, beside: bool = False) -> dict:
    """Median per phase (us) over ``steps`` timed steps, trials summed; the median trials and kernel time.
    ``beside``: the steps overlapped as the solver's defaults run them (the interior below row 2 on the second
    stream, beside the search), else on one stream (the search alone on the device)."""
    c = solver.contact
    c.timed = True
    solver.use_graphs, solver.overlap = False, beside
    solver.step()  # compiles the timed kernel
    wp.synchronize_device(solver.device)
    rows, trials, totals = [], [], []
    for _ in range(steps):
        solver.step()
        wp.synchronize_device(solver.device)
        t = c._clock.numpy().astype(np.float64)
        ns_per_cycle = (t[STAMP_NS + 1] - t[STAMP_NS]) / max(t[STAMP_END] - t[STAMP_START], 1.0)
        log_trials = int(solver._log.numpy()[(solver.state.step - 1) % solver._log.shape[0], 6])
        n = min(log_trials, int(TIMED_TRIALS))
        us = lambda a, b: (b - a) * ns_per_cycle * 1e-3  # noqa: E731
        solve = ab = tally = move = 0.0
        prev = t[STAMP_SET]
        for k in range(n):
            base = int(TRIAL_STAMPS) + 4 * k
            solve += us(prev, t[base])
            ab += us(t[base], t[base + 1])
            tally += us(t[base + 1], t[base + 2])
            move += us(t[base + 2], t[base + 3])
            prev = t[base + 3]
        rows.append((us(t[STAMP_START], t[STAMP_BODY]), us(t[STAMP_BODY], t[STAMP_SET]), solve, ab, tally, move,
                     us(prev, t[STAMP_SUMMARY]), us(t[STAMP_SUMMARY], t[STAMP_END])))
        trials.append(log_trials)
        totals.append((t[STAMP_NS + 1] - t[STAMP_NS]) * 1e-3)
    c.timed = False
    med = np.median(np.array(rows), axis=0)
    return {"phases": dict(zip(PHASES, med)), "trials": float(np.median(trials)), "total": float(np.median(totals)),
            "sweeps": solver.last_sweeps}


# -- primitives -------------------------------------------------------------------------------------------------
@wp.func
def loop_end(lane: int, clock: wp.array(dtype=wp.int64), t0: wp.int64, g0: wp.int64):
    # thread 0 records the loop's cycles and ns
    if lane == 0:
        clock[0] = sm_clock() - t0
        clock[1] = global_ns() - g0


@wp.kernel
def loop_sync(loops: int, clock: wp.array(dtype=wp.int64)):
    lane = wp.tid()
    block_sync()
    t0 = sm_clock()
    g0 = global_ns()
    for _ in range(loops):
        block_sync()
    loop_end(lane, clock, t0, g0)


@wp.func
def tile_max_of(x: Any, lane: int, threads: int):
    # Warp's block maximum of one value a thread
    return wp.tile_extract(wp.tile_max(wp.tile(x)), 0)


@wp.func
def tile_trial_join(x: vec12d, lane: int, threads: int):
    # Warp's block reduction of a trial's vec12d by trial_join
    return wp.tile_extract(wp.tile_reduce(trial_join, wp.tile(x, preserve_type=True)), 0)


def reduction_loop(reduce, vector: bool):
    """A kernel that loops ``reduce`` (x, lane, threads) of one value a thread (``vector``: a trial's vec12d),
    each result feeding the next."""

    @wp.kernel(module="unique")
    def loop(loops: int, clock: wp.array(dtype=wp.int64), sink: wp.array(dtype=wp.float64)):
        lane = wp.tid()
        n = wp.block_dim()
        x = vec12d()
        x[0] = wp.float64(lane)
        block_sync()
        t0 = sm_clock()
        g0 = global_ns()
        for _ in range(loops):
            if wp.static(vector):
                r = reduce(x, lane, n)
                x[0] = r[0] - wp.float64(lane)
            else:
                x[0] = reduce(x[0], lane, n) - wp.float64(lane)
        loop_end(lane, clock, t0, g0)
        if lane == 0:
            sink[0] = x[0]

    return loop


@wp.kernel
def loop_global(loops: int, clock: wp.array(dtype=wp.int64), data: wp.array(dtype=wp.float64)):
    lane = wp.tid()
    n = wp.block_dim()
    x = wp.float64(lane)
    block_sync()
    t0 = sm_clock()
    g0 = global_ns()
    for k in range(loops):
        data[(k % 2) * n + lane] = x
        block_sync()
        x = data[(k % 2) * n + (lane + 1) % n] + wp.float64(1.0)
    loop_end(lane, clock, t0, g0)
    if lane == 0:
        data[2 * n] = x


@wp.kernel
def loop_shared(loops: int, clock: wp.array(dtype=wp.int64), sink: wp.array(dtype=wp.float64)):
    lane = wp.tid()
    n = wp.block_dim()
    buf = wp.tile_zeros(shape=(2, PRIMITIVE_THREADS), dtype=wp.float64, storage="shared")
    x = wp.float64(lane)
    block_sync()
    t0 = sm_clock()
    g0 = global_ns()
    for k in range(loops):
        wp.tile_scatter_masked(buf, k % 2, lane, x, True)
        x = buf[k % 2, (lane + 1) % n] + wp.float64(1.0)
    loop_end(lane, clock, t0, g0)
    if lane == 0:
        sink[0] = x


@wp.kernel
def loop_pcr(loops: int, clock: wp.array(dtype=wp.int64), sink: wp.array(dtype=wp.float64), h: Any):
    # a level of the direct solve's parallel cyclic reduction on held equations (``surfaces.parallel_reduction``):
    # both neighbours' equations read from the shared buffer, eliminated (``reduce_reduced``, in h's precision),
    # the result scattered with its barrier; diagonally dominant blocks, so that the values stay finite
    lane = wp.tid()
    n = wp.block_dim()
    eq = Equation()
    for e in range(4):
        eq[e] = wp.float64(0.1)
        eq[8 + e] = wp.float64(0.1)
    eq[4] = wp.float64(4.0) + wp.float64(lane) * wp.float64(1.0e-3)
    eq[7] = wp.float64(4.0)
    eq[12] = wp.float64(1.0)
    eq[13] = wp.float64(1.0)
    q = normalized(eq, h)
    pcr = wp.tile_empty(shape=(2, PCR_SLOTS), dtype=type(q), storage="shared")
    wp.tile_scatter_masked(pcr, 0, lane, q, True)
    src = int(0)
    t0 = sm_clock()
    g0 = global_ns()
    for _ in range(loops):
        q = reduce_reduced(q, pcr, src, lane - 1, lane >= 1, src, lane + 1, lane + 1 < n)
        wp.tile_scatter_masked(pcr, 1 - src, lane, q, True)
        src = 1 - src
    loop_end(lane, clock, t0, g0)
    if lane == 0:
        sink[0] = wp.float64(q[8])


def primitives(device, loops: int) -> list[tuple[str, float, float]]:
    clock = wp.zeros(2, dtype=wp.int64, device=device)
    sink = wp.zeros(2 * PRIMITIVE_THREADS + 1, dtype=wp.float64, device=device)
    out = []
    for name, kernel, extra in (("barrier (block_sync)", loop_sync, []),
                                ("scalar block max (tile_max)", reduction_loop(tile_max_of, False), [sink]),
                                ("scalar block max (block_max)", reduction_loop(block_max, False), [sink]),
                                ("a trial's reduction (trial_join)", reduction_loop(tile_trial_join, True), [sink]),
                                ("a trial's reduction (block_trial_join)", reduction_loop(block_trial_join, True),
                                 [sink]),
                                ("global store, barrier, load", loop_global, [sink]),
                                ("shared scatter (barrier), load", loop_shared, [sink]),
                                ("a PCR level, float64 (reduce_reduced)", loop_pcr, [sink, wp.float64(0.005)]),
                                ("a PCR level, float32 (reduce_reduced)", loop_pcr, [sink, wp.float32(0.005)])):
        cycles, ns = [], []
        for rep in range(6):
            wp.launch(kernel, dim=PRIMITIVE_THREADS, block_dim=PRIMITIVE_THREADS, inputs=[loops, clock] + extra,
                      device=device)
            c = clock.numpy()
            if rep:  # the first launch loads the module
                cycles.append(c[0] / loops)
                ns.append(c[1] / loops)
        out.append((name, float(np.median(cycles)), float(np.median(ns))))
    return out


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--device", default="cuda")
    p.add_argument("--sizes", nargs="*", type=float, default=[1e4, 2e5, 1.6e7],
                   help="grid points of the phases' scenes (none: the primitives only)")
    p.add_argument("--precision", nargs="+", choices=("float32", "float64"), default=["float32", "float64"])
    p.add_argument("--face-solve", nargs="+", choices=("direct", "sweeps"), default=["direct", "sweeps"])
    p.add_argument("--steps", type=int, default=40, help="timed steps per case (median reported)")
    p.add_argument("--loops", type=int, default=2000, help="iterations of each primitive")
    p.add_argument("--streams", nargs="+", choices=("one", "two"), default=["one"],
                   help="one: the steps on one stream, the search alone on the device; two: overlapped as the "
                        "solver's defaults (the interior beside the search, eager: the search's block issued "
                        "first); several: side by side (column 'str')")
    args = p.parse_args(argv)
    wp.config.quiet = True
    wp.init()
    device = wp.get_device(args.device)
    from bench_step import build_contact_solver

    print(f"search phases: {device.name} ({device}), warp {wp.__version__}; median of {args.steps} eager steps "
          "each; us")
    head = " ".join(f"{p:>9}" for p in PHASES)
    print(f"{'points':>9} {'nx x ny':>11} {'prec':>7} {'solve':>6} {'str':>3} | {head} | {'total':>7} trials "
          "sweeps")
    for size in args.sizes:
        for prec in args.precision:
            for solve in args.face_solve:
                s = build_contact_solver(int(size), prec, "axisymmetric", args.device, graphs=False,
                                         face_solve=solve)
                for _ in range(5):
                    s.step()
                for streams in args.streams:
                    r = phase_table(s, args.steps, beside=streams == "two")
                    used = "2" if s.overlapped() else "1"
                    cells = " ".join(f"{r['phases'][p]:9.2f}" for p in PHASES)
                    print(f"{size:9.2e} {s.grid.nx:>5}x{s.grid.ny:<5} {prec:>7} {solve:>6} {used:>3} | {cells} | "
                          f"{r['total']:7.2f} {r['trials']:6.1f} {r['sweeps']:6d}")
                del s
    print(f"\nblock primitives, one block of {PRIMITIVE_THREADS} threads, {args.loops} iterations, median of 5:")
    for name, cyc, ns in primitives(device, args.loops):
        print(f"  {name:<40} {cyc:8.1f} cycles {ns:8.1f} ns")
    return 0


if __name__ == "__main__":
    sys.exit(main())
