#!/usr/bin/env python
"""Where the CPU's interior should split over the cores: the measurement behind ``solver.CPU_SPLIT_POINTS``.

From ``Solver.cpu_split_points`` points of the step's box on, the interior update is one row block a core,
launched from parallel threads (``Solver.row_blocks``, ``_cpu_launches``: recorded launches replayed); below, one
launch inside the step's CPU graph, and then several steps a graph (``Solver.advance``). Threads pay a hand-off
and cost the graphs of several steps; they halve the interior. This times both, side by side and alternating,
for each threshold given (``--split``; ``never``: one launch at every size):

(a) the contact step of ``bench_step.py --scene contact`` (a flat punch into a clamped plate, the whole grid
    every step, random data) as a run takes it: ``Solver.advance(64)``, wall time a step, medians of
    ``--repeats`` blocks;
(b) whole runs (``--runs``): the paper's sphere on a clamped plate and the cone on a half-space to c1 t/H = 5 at
    the cells/H given, the active region growing (the box splits once it is large enough), wall medians.

    python benchmarks/cpu_split.py --sizes 2e4 5e4 1e5 2e5 5e5 1e6 --split 2e4 never --runs 40 80
"""

import argparse
import os
import statistics
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))

from benchmarks.bench_step import build_contact_solver, fill_random, fmt_t, time_per_call  # noqa: E402

BATCH = 64  # steps of one Solver.advance call, as bench_step's column 'batch'
NEVER = 1 << 62


def threshold(text: str) -> int:
    if text == "never":
        return NEVER
    try:
        value = float(text)
    except ValueError:
        value = -1.0
    if not 0 <= value <= 1e12:
        raise argparse.ArgumentTypeError(f"{text}: allowed 0 to 1e12 points, or never")
    return int(value)


def label(split: int) -> str:
    return "never" if split == NEVER else f"{split:.0e}"


def step_times(wp, size: float, precision: str, splits: list[int], repeats: int, min_block: float) -> dict:
    """{split: seconds a step of Solver.advance(BATCH)} on the contact scene, the thresholds alternating."""
    solvers = {}
    for split in splits:
        s = build_contact_solver(int(size), precision, "axisymmetric", "cpu")
        s.cpu_split_points = split
        fill_random(s)
        s.advance(BATCH)  # (warm-up: builds, captures)
        solvers[split] = s
    times = {split: [] for split in splits}
    sync = lambda: None  # noqa: E731 (the CPU's launches return when done)
    for _ in range(repeats):
        for split, s in solvers.items():
            times[split].append(time_per_call(lambda s=s: s.advance(BATCH), sync, 1, min_block)[0] / BATCH)
    return {split: statistics.median(t) for split, t in times.items()}


def run_times(case: str, bottom: str, cells: int, splits: list[int], repeats: int) -> dict:
    """{split: wall seconds of a whole run} (compilation excluded: one run first), alternating."""
    from warpplate.scenes import paper_case, run_contact
    from warpplate.solver import Solver

    p = paper_case(case, bottom, cells_per_h=cells, t_end=5.0, device="cpu")
    times = {split: [] for split in splits}
    for k in range(repeats + 1):
        for split in splits:
            s = Solver(p)
            s.cpu_split_points = split
            t = time.perf_counter()
            run_contact(p, solver=s)
            if k:
                times[split].append(time.perf_counter() - t)
    return {split: statistics.median(t) for split, t in times.items()}


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--sizes", nargs="*", type=float, default=[2e4, 5e4, 1e5, 2e5, 5e5, 1e6])
    p.add_argument("--precision", nargs="+", choices=("float32", "float64"), default=["float32", "float64"])
    p.add_argument("--split", nargs="+", type=threshold, default=[threshold("2e4"), NEVER],
                   help="thresholds to compare (points, or never; default 2e4 never)")
    p.add_argument("--runs", nargs="*", type=int, default=[], metavar="CELLS",
                   help="also whole runs of the sphere (clamped) and the cone (half-space) at these cells/H")
    p.add_argument("--repeats", type=int, default=5)
    p.add_argument("--min-block", type=float, default=0.2)
    a = p.parse_args(argv)
    if any(not 1e3 <= s <= 1e8 for s in a.sizes):
        p.error(f"--sizes {a.sizes}: allowed 1e3 to 1e8 points")
    if any(not 4 <= c <= 400 for c in a.runs):
        p.error(f"--runs {a.runs}: allowed 4 to 400 cells/H")
    if a.repeats < 1:
        p.error(f"--repeats {a.repeats}: allowed 1 or more")
    import warp as wp

    wp.config.quiet = True
    wp.init()
    cores = os.cpu_count()
    print(f"CPU: {cores} cores; warp {wp.config.version}; medians of {a.repeats}, thresholds alternating")
    parts = []
    if a.sizes:
        parts.append(("(a) the contact step, Solver.advance(64), wall a step:", "points | precision",
                      [(f"{size:.0e} | {prec}", lambda size=size, prec=prec: step_times(
                          wp, size, prec, a.split, a.repeats, a.min_block), fmt_t)
                       for size in a.sizes for prec in a.precision]))
    if a.runs:
        parts.append(("(b) whole runs to c1 t/H = 5, float64, wall s:", "case | cells/H",
                      [(f"{case} on {bottom} | {cells}", lambda case=case, bottom=bottom, cells=cells: run_times(
                          case, bottom, cells, a.split, a.repeats), lambda t: f"{t:.3f}")
                       for case, bottom in (("sphere", "clamped"), ("cone", "halfspace")) for cells in a.runs]))
    for title, first, rows in parts:
        print(title)
        head = f"| {first} | " + " | ".join(f"split {label(s)}" for s in a.split) + " | ratio |"
        print(head)
        print("|" + " --- |" * (head.count("|") - 1))
        for name, measure, fmt in rows:
            t = measure()
            cells = " | ".join(fmt(t[s]) for s in a.split)
            print(f"| {name} | {cells} | {t[a.split[0]] / t[a.split[-1]]:.2f} |", flush=True)
        print(f"(ratio: split {label(a.split[0])} / split {label(a.split[-1])})")
    return 0


if __name__ == "__main__":
    sys.exit(main())
