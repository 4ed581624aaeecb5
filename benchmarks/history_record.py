#!/usr/bin/env python
"""The host's cost of the contact history: ``Contact.record`` of the device log's rows (on the CPU every step
reads one row; on CUDA every LOG_ROWS steps read a block) and the first full read of the history (every step
as a ContactStep), on the benchmark's contact solver (``bench_step.build_contact_solver``, 1e4 points, CPU).

    python benchmarks/history_record.py             # this tree
    (cd OTHER_TREE && python /path/to/history_record.py)   # another tree's warpplate, side by side

It prints microseconds a row, medians of ``--repeats`` timings (process time, which other processes do not
inflate as they do the wall clock).
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeats", type=int, default=7)
    a = p.parse_args(argv)
    if a.repeats < 1:
        p.error("--repeats must be >= 1")
    sys.path.insert(0, os.getcwd())  # (the tree this is run from)
    sys.path.insert(1, os.path.dirname(os.path.abspath(__file__)))
    from bench_step import build_contact_solver

    import warpplate

    s = build_contact_solver(1e4, "float64", "axisymmetric", "cpu")
    for _ in range(5):
        s.step()
    s.sync()
    row = s._log.numpy()[:1].copy()
    print(f"warpplate from {os.path.dirname(warpplate.__file__)}")
    for label, rows, calls in (("record, 1 row a call", row, 4000), ("record, 256 rows a call", row.repeat(256, 0), 40)):
        per = []
        for _ in range(a.repeats):
            c0 = time.process_time()
            for _ in range(calls):
                s.contact.record(rows)
            per.append((time.process_time() - c0) / (calls * len(rows)))
        print(f"  {label:<28} {statistics.median(per) * 1e6:8.2f} us a row")
    h = s.contact.history
    c0 = time.process_time()
    steps = list(h)
    print(f"  {'the history read whole':<28} {(time.process_time() - c0) / len(steps) * 1e6:8.2f} us a row "
          f"({len(steps)} rows)")


if __name__ == "__main__":
    main()
