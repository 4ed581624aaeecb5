#!/usr/bin/env python
"""Where a captured contact step's device time goes: the step's graph taken apart.

For the benchmark's contact step (``bench_step.build_contact_solver``: a flat punch pressed into a clamped plate,
the solver's defaults) this captures graphs of ``--steps`` (32) copies of each of

    go            the step's launches (the second stream forked and joined as the solver does), with nothing
                  around them: its kernels' go slots alone skip a step after the device stopped (``kernels.control``)
    conditional   the same, each copy inside a conditional node (``wp.capture_if`` on the device's running flag),
                  as the solver captured its steps before the go slots (the node's cost, for the record)
    search        the contact search alone (``Contact.search``: the face body, the tails if condensed, the
                  one-block search, and after it a condensed tail's write, test and close), one stream
    body          what of it comes before the one-block search (``Contact.face_body``: the face body's kernel on
                  wide faces, the condensed tails' solves); on a step forked at the search, edges + body is what
                  runs before the fork
    face force    the face body's kernel of it alone (``Solver.face_body_force``; where neither runs, an empty
                  graph): body - face force is the condensed tails' partitioned solves
    interfaces    of those, the top tail's interface solve alone (``tail_interfaces``: z = R^-1 g, R^-1 dense,
                  (4 P)^2 float64; an empty graph without a condensed tail)
    chunks        the top tail's chunk solves alone (``tail_chunks``, in blocks of ``TAIL_CHUNK_BLOCK`` threads on
                  CUDA, as the solver launches it), and "chunks 256" the same in one block of 256 (Warp's default
                  block: before, all P <= 256 chunks on one SM)
    tail finish   the condensed top tail's launches after the search alone (``Contact.tail_finish``: its write, a
                  thread a node, its test over many blocks, and their part joined to the log row; an empty graph
                  without a condensed tail)
    edges         the edge kernel alone (``Solver._launch_edges``, with row 2)
    interior      the whole grid's update alone, one stream (``Solver.advance_interior``: the edge kernel and the
                  interior's)
    empty         a one-thread kernel that does nothing (a graph node's own cost)

and replays each; the figure is the median over ``--repeats`` blocks of the device time per copy (a block of
replays, the device synchronised at both ends). conditional - go is what the conditional node costs a step;
go - max(search + edges, interior) what the streams' fork and join and the gaps between nodes cost (forked at
the search: go - edges - body - max(search - body, interior)).

    python benchmarks/step_anatomy.py --device cuda --sizes 1e4 2e5 1.6e7
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time

import warp as wp

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))  # (this tree's warpplate)
sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from bench_step import build_contact_solver  # noqa: E402


@wp.kernel
def nothing(x: wp.array(dtype=wp.int32)):
    x[0] = x[0]


def capture(solver, body, copies: int, swap: bool):
    """A graph of ``copies`` calls of ``body`` (the state's levels swapped after each where ``swap``)."""
    swapped = 0
    try:
        with wp.ScopedDevice(solver.device), wp.ScopedCapture(device=solver.device) as cap:
            for _ in range(copies):
                body()
                if swap:
                    solver.state.swap(solver.dt)
                    swapped += 1
    finally:
        solver.state.swap(solver.dt, -swapped)
    return cap.graph


def per_copy(graph, copies: int, device, repeats: int, min_block: float) -> float:
    """Median over ``repeats`` blocks of the device seconds per copy of a replayed graph."""
    def block(n):
        wp.synchronize_device(device)
        t0 = time.perf_counter()
        for _ in range(n):
            wp.capture_launch(graph)
        wp.synchronize_device(device)
        return time.perf_counter() - t0

    n = 1
    while block(n) < 0.25 * min_block and n < 1 << 16:
        n *= 2
    n = max(3, int(n * min_block / max(block(n), 1e-9)))
    return statistics.median(block(n) / (n * copies) for _ in range(repeats))


def anatomy(size: float, precision: str, device_name: str, copies: int, repeats: int, min_block: float) -> dict:
    solver = build_contact_solver(size, precision, "axisymmetric", device_name, face_solve="auto")
    for _ in range(4):
        solver.step()
    solver.sync()
    s = solver.state
    box = solver._box
    side = solver.overlapped(True)
    if side and solver.spare_sm:
        solver._spare_sm()
    close = int(not solver.log_energy)
    rows, cols = box
    width = solver._interior_width(cols)
    flag = wp.zeros(1, dtype=wp.int32, device=solver.device)
    parts = {
        "go": (lambda: solver._step_body(box, interior=True), True),
        "conditional": (lambda: wp.capture_if(solver._running, solver._step_body, box=box, interior=True), True),
        "search": (lambda: solver.contact.search(s.u_prev, s.w_prev, close), True),
        "body": (lambda: solver.contact.face_body(s.u_prev, s.w_prev), True),
        "face force": (lambda: solver.face_body_force(s.u_prev, s.w_prev, every=solver.contact.tail() is not None),
                       True),
        "edges": (lambda: solver._launch_edges(rows, cols, width if side else 0), True),
        "interior": (lambda: solver.advance_interior(False), True),
        "empty": (lambda: wp.launch(nothing, dim=1, inputs=[flag]), False),
    }
    tail = solver.contact.tail()
    if tail is not None:
        c = solver.contact
        parts["chunks"] = (lambda: c.tail_chunks(s.u_prev, s.w_prev, 0, tail), False)
        parts["chunks 256"] = (lambda: c.tail_chunks(s.u_prev, s.w_prev, 0, tail, block_dim=256), False)
        parts["interfaces"] = (lambda: c.tail_interfaces(tail), False)
        parts["tail finish"] = (lambda: c.tail_finish(s.u_prev, s.w_prev, tail, close), True)
    else:
        parts["interfaces"] = parts["chunks"] = parts["chunks 256"] = parts["tail finish"] = (lambda: None, False)
    out = {"nx": solver.grid.nx, "ny": solver.grid.ny, "solve": solver.face_solve, "streams": 2 if side else 1,
           "fork": solver.fork_at if side else "-", "tail": "-" if tail is None else str(tail.chunks)}
    for name, (body, swap) in parts.items():
        graph = capture(solver, body, copies, swap)
        out[name] = per_copy(graph, copies, solver.device, repeats, min_block)
    return out


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--device", default="cuda")
    p.add_argument("--sizes", nargs="+", type=float, default=[1e4, 2e5, 1.6e7])
    p.add_argument("--precision", nargs="+", choices=("float32", "float64"), default=["float32", "float64"])
    p.add_argument("--steps", type=int, default=32, help="copies of each part in a graph (default 32)")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--min-block", type=float, default=0.1)
    a = p.parse_args(argv)
    if a.steps < 1:
        p.error(f"--steps {a.steps} is out of range: allowed >= 1")
    wp.config.quiet = True
    wp.init()
    device = wp.get_device(a.device)
    print(f"step anatomy: {device.name} ({device}), "
          f"warp {wp.config.version}; graphs of {a.steps} copies, median of {a.repeats} blocks; us a copy")
    names = ("go", "conditional", "search", "body", "face force", "chunks", "chunks 256", "interfaces",
             "tail finish", "edges", "interior", "empty")
    print(f"{'points':>9} {'nx x ny':>11} {'prec':>8} {'solve':>7} str   fork tail | "
          + " ".join(f"{n:>13}" for n in names))
    for size in a.sizes:
        for precision in a.precision:
            r = anatomy(size, precision, a.device, a.steps, a.repeats, a.min_block)
            print(f"{size:9.2e} {r['nx']:>5}x{r['ny']:<5} {precision:>8} {r['solve']:>7} {r['streams']:>3} "
                  f"{r['fork']:>6} {r['tail']:>4} | "
                  + " ".join(f"{r[n] * 1e6:13.2f}" for n in names), flush=True)


if __name__ == "__main__":
    main()
