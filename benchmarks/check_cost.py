#!/usr/bin/env python
"""What a run's blow-up check costs (``Simulation._check``, every ``check_every`` = 50 steps): the fields'
finiteness as ``Solver.finite`` tests it (on CUDA a flag set on the device and read back; on the CPU numpy on
views of the fields) against copying both displacement fields of the current level to the host and testing them
with numpy (as the check did before ``56e9b96``; on the CPU the copies are views too), side by side on the same
solver, with the energy the check also computes (``Solver.energy``); medians of ``--repeats`` blocks. Copied
into an older tree's ``benchmarks/`` it times that tree's energy (its check then copies the fields).

    python benchmarks/check_cost.py --device cuda --sizes 1e4 2e5 1.6e7
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time


def timed(fn, sync, repeats: int, calls: int) -> float:
    out = []
    for _ in range(repeats):
        sync()
        t0 = time.perf_counter()
        for _ in range(calls):
            fn()
        sync()
        out.append((time.perf_counter() - t0) / calls)
    return statistics.median(out)


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--device", default="cpu")
    ap.add_argument("--sizes", type=float, nargs="+", default=[1e4, 2e5])
    ap.add_argument("--precision", default="float64", choices=("float32", "float64"))
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--calls", type=int, default=10)
    ap.add_argument("--rows", type=int, nargs="*", default=[],
                    help="also time the energy's two sums with these rows a thread (0: a whole column), as "
                         "Solver._launch_energy launches them")
    args = ap.parse_args(argv)
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
    import numpy as np
    import warp as wp

    from benchmarks.bench_step import build_contact_solver
    from warpplate.device import select_device

    dev = select_device(args.device)
    print(f"check cost: {args.precision} on {dev.alias} ({dev.name if dev.is_cuda else platform.processor() or 'CPU'}); "
          f"warp {wp.__version__}, numpy {np.__version__}; medians of {args.repeats} blocks of {args.calls} calls")
    print(f"{'points':>10} | {'finite()':>12} {'fields copied':>14} {'ratio':>7} | {'energy':>9} | "
          f"{'check now / 50 steps':>21} {'before / 50 steps':>18}")
    sync = lambda: wp.synchronize_device(dev)  # noqa: E731
    for size in args.sizes:
        s = build_contact_solver(int(size), args.precision, "axisymmetric", args.device, face_solve="direct")
        for _ in range(3):
            s.step()
        s.sync()

        def copied():
            st = s.state
            return bool(np.all(np.isfinite(st.w.numpy())) and np.all(np.isfinite(st.u.numpy())))

        finite = getattr(s, "finite", copied)  # (a tree before Solver.finite, for the energy side by side)
        assert finite() and copied()
        t_flag = timed(finite, sync, args.repeats, args.calls)
        t_copy = timed(copied, sync, args.repeats, args.calls)
        t_energy = timed(s.energy, sync, args.repeats, args.calls)
        print(f"{s.grid.points:>10.3g} | {1e6 * t_flag:>9.1f} us {1e6 * t_copy:>11.1f} us {t_copy / t_flag:>7.1f} | "
              f"{1e6 * t_energy:>6.1f} us | {1e6 * (t_flag + t_energy) / 50:>15.2f} us/step "
              f"{1e6 * (t_copy + t_energy) / 50:>12.2f} us/step")
        for rows in args.rows:
            print(f"{'':>10} | energy with {rows or s.grid.ny} rows a thread: kinetic "
                  f"{1e6 * timed(lambda: energy_sum(s, 'kinetic', rows), sync, args.repeats, args.calls):.1f} us, "
                  f"strain {1e6 * timed(lambda: energy_sum(s, 'strain', rows), sync, args.repeats, args.calls):.1f} us")


def energy_sum(s, which: str, rows: int) -> None:
    """One of the energy's sums (``kinetic`` or ``strain``) as ``Solver._launch_energy`` launches it, with ``rows``
    rows a thread (0: a whole column)."""
    import warp as wp

    st = s.state
    s._energy.zero_()
    with wp.ScopedDevice(s.device):
        s._energy_sum(which, rows, st.u, st.w, st.u_prev, st.w_prev)


if __name__ == "__main__":
    main()
