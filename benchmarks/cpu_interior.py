#!/usr/bin/env python
"""The CPU's interior kernel alone, one launch over the whole interior on one core, in one or more trees side by
side: the measurement for a change to ``elastodynamics.advance_interior_rows`` (or the march, where a tree's
Solver runs it).

Each tree (``--trees``, a checkout or ``git archive`` of warpplate and benchmarks) runs in a process of its own
(its ``warpplate`` first on the path), the trees alternating for ``--rounds`` rounds; a process builds
``bench_step.py``'s contact grid (nx = 4 ny, random data at rest), launches ``Solver._launch_rows`` over rows
[2, ny - 2) ``--launches`` times and prints the median process CPU time a launch (a launch runs on the calling
thread, and process time leaves out the waits another process on the machine causes; the ~60 us of Python a
generic launch costs are in it). The table gives each tree's median over the rounds, the range, and its ratio to
the first tree.

    mkdir .baseline && git archive REV warpplate benchmarks | tar -x -C .baseline
    python benchmarks/cpu_interior.py --trees .baseline . --sizes 1e5 1e6 --rounds 5
"""

import argparse
import json
import os
import statistics
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def child(size: float, precision: str, launches: int) -> float:
    """Seconds of process CPU time a launch of the interior (median of ``launches``), in this process's tree."""
    sys.path.insert(0, os.getcwd())
    from benchmarks.bench_step import build_contact_solver, fill_random

    s = build_contact_solver(int(size), precision, "axisymmetric", "cpu")
    fill_random(s)
    g = s.grid
    args = s._interior_args()
    s._launch_rows(args, 2, g.ny - 2, g.nx - 4)  # (build, warm up)
    times = []
    for _ in range(launches):
        t = time.process_time()
        s._launch_rows(args, 2, g.ny - 2, g.nx - 4)
        times.append(time.process_time() - t)
    return statistics.median(times)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--trees", nargs="+", default=["."], help="trees to time side by side (default: this one)")
    p.add_argument("--sizes", nargs="+", type=float, default=[1e5, 1e6])
    p.add_argument("--precision", nargs="+", choices=("float32", "float64"), default=["float32", "float64"])
    p.add_argument("--launches", type=int, default=40, help="launches a process times (median; default 40)")
    p.add_argument("--rounds", type=int, default=3, help="processes a tree and case, alternating (default 3)")
    p.add_argument("--child", nargs=3, metavar=("SIZE", "PRECISION", "LAUNCHES"), help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.child:
        print(json.dumps(child(float(a.child[0]), a.child[1], int(a.child[2]))))
        return 0
    for tree in a.trees:
        if not os.path.isdir(os.path.join(tree, "warpplate")) or not os.path.isdir(os.path.join(tree, "benchmarks")):
            p.error(f"--trees {tree!r}: allowed folders holding warpplate/ and benchmarks/")
    if any(not 1e3 <= s <= 1e8 for s in a.sizes):
        p.error(f"--sizes {a.sizes}: allowed 1e3 to 1e8 points")
    if a.launches < 1 or a.rounds < 1:
        p.error(f"--launches {a.launches}, --rounds {a.rounds}: allowed 1 or more")
    print(f"the CPU's interior, one launch on one core: process CPU time a launch, medians of {a.launches} "
          f"launches, then over {a.rounds} processes a tree (alternating); {os.cpu_count()} cores")
    head = "| points | precision | " + " | ".join(f"`{t}`" for t in a.trees) + " | ratios to the first |"
    print(head)
    print("|" + " --- |" * (head.count("|") - 1))
    for size in a.sizes:
        for prec in a.precision:
            times = {t: [] for t in a.trees}
            for _ in range(a.rounds):
                for tree in a.trees:
                    out = subprocess.run([sys.executable, os.path.join(HERE, "benchmarks", "cpu_interior.py"),
                                          "--child", str(size), prec, str(a.launches)], cwd=tree,
                                         capture_output=True, text=True, check=True,
                                         env={**os.environ, "PYTHONPATH": os.path.abspath(tree)})
                    times[tree].append(json.loads(out.stdout.strip().splitlines()[-1]))
            med = {t: statistics.median(v) for t, v in times.items()}
            cells = " | ".join(f"{med[t] * 1e6:.1f} us ({min(v) * 1e6:.1f}-{max(v) * 1e6:.1f})"
                               for t, v in times.items())
            ratios = " / ".join(f"{med[t] / med[a.trees[0]]:.2f}" for t in a.trees)
            print(f"| {size:.0e} | {prec} | {cells} | {ratios} |", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
