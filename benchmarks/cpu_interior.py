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

``--remarks`` instead builds this tree's CPU kernels of the interior and the edges once more, in a fresh kernel
cache with clang's loop-vectorizer remarks on (``wp.config.cpu_compiler_flags``), and prints for each loop of
those kernels whether it was vectorised, at what width, or why not:

    python benchmarks/cpu_interior.py --remarks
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


REMARKS = " -Rpass=loop-vectorize -Rpass-missed=loop-vectorize -Rpass-analysis=loop-vectorize"
KERNELS = ("advance_interior_rows", "advance_edge_rows", "advance_edges")  # (the loops --remarks reports)


def child_remarks() -> None:
    """Build (in this process's fresh cache) the CPU Solver's interior and edge kernels in both precisions, with
    clang's remarks on; they go to this process's stderr."""
    import dataclasses

    import warp as wp

    wp.config.cpu_compiler_flags = (wp.config.cpu_compiler_flags or "-march=native") + REMARKS
    sys.path.insert(0, os.getcwd())
    from warpplate.scenes import paper_case
    from warpplate.solver import Solver

    for precision in ("float32", "float64"):
        p = paper_case("cone", "halfspace", cells_per_h=10, t_end=0.1, device="cpu")
        s = Solver(dataclasses.replace(p, numerics=dataclasses.replace(p.numerics, precision=precision)))
        s.advance_interior()


def remarks() -> list[tuple[str, str, str]]:
    """(kernel, its field type, remark) for each loop of KERNELS: clang's remark at the loop's line of the generated
    source, with the analysis remark before it (the reason a loop was not vectorised)."""
    import re
    import tempfile

    with tempfile.TemporaryDirectory() as cache:
        out = subprocess.run([sys.executable, os.path.abspath(__file__), "--child-remarks"], cwd=HERE,
                             capture_output=True, text=True, check=True,
                             env={**os.environ, "WARP_CACHE_PATH": cache, "PYTHONPATH": HERE})
        sources = {}
        rows, reason = [], ""
        for line in out.stderr.splitlines():
            m = re.match(r"(\S+\.cpp):(\d+):\d+: remark: (.*?) \[-Rpass", line)
            if m is None:
                m2 = re.search(r"remark: (loop not vectorized: .*?) \[-Rpass-analysis", line)
                reason = m2[1] if m2 else reason
                continue
            path, at, text = re.sub(r"_p\d+_t\d+(?=/)", "", m[1]), int(m[2]), m[3]  # (the build's folder, renamed)
            if path not in sources:
                sources[path] = open(path).read().splitlines()
            lines = sources[path]
            start = next((k for k in range(at - 1, -1, -1) if "_cpu_kernel_forward(" in lines[k]), None)
            name = re.search(r"void (\w+?)_[0-9a-f]{8}_cpu_kernel_forward", lines[start]) if start else None
            if name and name[1] in KERNELS and ("vectorized loop" in text or "not vectorized" in text):
                args = "\n".join(lines[start:at])  # (its argument vars: the field type of dt2)
                dtype = "float64" if re.search(r"wp::float64 var_dt2 = _wp_args", args) else "float32"
                rows.append((name[1], dtype, text if "not vectorized" not in text or not reason
                             else f"{text}: {reason.removeprefix('loop not vectorized: ')}"))
            reason = ""
    return sorted(set(rows))


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--trees", nargs="+", default=["."], help="trees to time side by side (default: this one)")
    p.add_argument("--sizes", nargs="+", type=float, default=[1e5, 1e6])
    p.add_argument("--precision", nargs="+", choices=("float32", "float64"), default=["float32", "float64"])
    p.add_argument("--launches", type=int, default=40, help="launches a process times (median; default 40)")
    p.add_argument("--rounds", type=int, default=3, help="processes a tree and case, alternating (default 3)")
    p.add_argument("--remarks", action="store_true", help="clang's vectorizer remarks on this tree's interior and "
                   "edge kernels (a fresh build), instead of timings")
    p.add_argument("--child", nargs=3, metavar=("SIZE", "PRECISION", "LAUNCHES"), help=argparse.SUPPRESS)
    p.add_argument("--child-remarks", action="store_true", help=argparse.SUPPRESS)
    a = p.parse_args(argv)
    if a.child_remarks:
        child_remarks()
        return 0
    if a.remarks:
        print("clang's loop-vectorizer remarks on the CPU's interior and edge kernels (a fresh build of this tree):")
        for kernel, dtype, text in remarks():
            print(f"  {kernel:<22} {dtype:<8} {text}")
        return 0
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
