#!/usr/bin/env python
"""What a first run costs in kernel builds: ``warpplate simulate`` in a fresh process with an empty kernel cache
(``WARP_CACHE_PATH``), as a new user's first run, three ways: ``parallel``, the default (``Solver._prepare_kernels``:
the kernels' overloads declared together at the Solver's construction and its modules built then, one thread a
core, ``device.prepare_kernels``), ``serial`` (the same, one module after another) and ``lazy`` (as before: each
kernel's overload added at its first launch, when Warp builds its module again). Then the same run again on
the warm cache (nothing built). Runs alternate between the variants, a new cache for each; the table gives, per
variant, the median wall time of the process, the modules built (Warp's "load ... (compiled)" lines) and the
seconds those builds took (summed over the threads), and the ratios of the medians.

    python benchmarks/first_run.py --repeats 3 -- --case sphere
"""

from __future__ import annotations

import argparse
import os
import platform
import re
import statistics
import subprocess
import sys
import tempfile
import time

RUNNER = """
import sys
import warpplate.device as device
variant = sys.argv[1]
warp_once = device._warp
def verbose_warp():
    wp = warp_once()
    wp.config.quiet = False  # Warp's module-load lines (logged at info level), counted by the parent
    wp.config.log_level = getattr(wp, "LOG_INFO", 20)
    return wp
device._warp = verbose_warp
import warpplate.solver as solver
if variant == "lazy":  # as before: each kernel's overload added at its first launch, each module built then
    solver.Solver._prepare_kernels = lambda self: None
elif variant == "serial":  # declared together, built one module after another
    prepare = solver.prepare_kernels
    solver.prepare_kernels = lambda *a, **k: prepare(*a, **dict(k, workers=1))
sys.argv = ["warpplate", "simulate", *sys.argv[2:]]
from warpplate_cli.main import run
run()
"""

LOAD = re.compile(r"^Module (\S+) \S+ load on device '\S+' took ([0-9.]+) ms\s+\(compiled\)", re.M)


def one_run(variant: str, cache: str, args: list[str], out: str) -> dict:
    env = dict(os.environ, WARP_CACHE_PATH=cache, PYTHONUNBUFFERED="1")
    t0 = time.perf_counter()
    p = subprocess.run([sys.executable, "-c", RUNNER, variant, *args, "--record", out, "--quiet"], env=env,
                       capture_output=True, text=True)
    wall = time.perf_counter() - t0
    if p.returncode != 0:
        raise SystemExit(f"the {variant} run failed (exit {p.returncode}):\n{p.stdout[-2000:]}{p.stderr[-2000:]}")
    builds = LOAD.findall(p.stdout + p.stderr)
    modules: dict[str, int] = {}
    for name, _ in builds:
        modules[name] = modules.get(name, 0) + 1
    return {"wall": wall, "builds": len(builds), "build_s": sum(float(ms) for _, ms in builds) / 1e3,
            "modules": modules}


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--repeats", type=int, default=3, help="first runs of each variant (default 3)")
    p.add_argument("args", nargs="*", help="the simulate command's arguments (after --; default --case sphere)")
    a = p.parse_args(argv)
    if a.repeats < 1:
        p.error(f"--repeats {a.repeats} is out of range: allowed >= 1")
    args = a.args or ["--case", "sphere"]
    print(f"first run of warpplate simulate {' '.join(args)}: {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} cores, Python {platform.python_version()}; medians of {a.repeats}, alternating")
    rows = {"parallel": [], "serial": [], "lazy": []}
    warm = {}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(a.repeats):
            for variant in rows:
                cache = os.path.join(tmp, f"cache-{variant}-{k}")
                rows[variant].append(one_run(variant, cache, args, os.path.join(tmp, f"{variant}-{k}.rrd")))
                if k == a.repeats - 1:  # the same cache again: nothing to build
                    warm[variant] = one_run(variant, cache, args, os.path.join(tmp, f"{variant}-warm.rrd"))
    print(f"{'variant':>9} | {'first run s':>11} {'builds':>6} {'build s':>8} | {'warm run s':>10} {'builds':>6} | "
          "builds per module (first run)")
    med = {}
    for variant, runs in rows.items():
        med[variant] = statistics.median(r["wall"] for r in runs)
        per = ", ".join(f"{m.rsplit('.', 1)[-1].split('_kernel__')[0]} {n}" for m, n in runs[-1]["modules"].items())
        print(f"{variant:>9} | {med[variant]:11.2f} {runs[-1]['builds']:6d} "
              f"{statistics.median(r['build_s'] for r in runs):8.2f} | {warm[variant]['wall']:10.2f} "
              f"{warm[variant]['builds']:6d} | {per}")
    print(f"first run, lazy / parallel: {med['lazy'] / med['parallel']:.2f}, serial / parallel: "
          f"{med['serial'] / med['parallel']:.2f}")


if __name__ == "__main__":
    main()
