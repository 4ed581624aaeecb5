"""benchmarks/bench_peers.py computes the same update as warpplate: the numpy interior update agrees with a direct
launch of ``advance_interior`` (always run), and the Devito plane-strain operator with numpy (skipped where
devito is not installed). Tiny grids, no timing."""


import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

@pytest.fixture(scope="module")
def bench():
    from benchmarks import bench_peers

    return bench_peers


@pytest.mark.parametrize("axisymmetric", [False, True], ids=["plane", "axisymmetric"])
@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_numpy_matches_warp_kernel(bench, precision, axisymmetric):
    tol = bench.TOL[precision]["warp"]
    for shape in ((9, 11), (14, 23)):
        assert bench.check_numpy_vs_warp(shape, precision, axisymmetric) <= tol


def test_numpy_update_is_the_papers_scheme(bench):
    """Plane strain: the kernel-shaped numpy update equals u_tt = u_xx + k2 u_yy + (1-k2) w_xy (and the same for w)
    with the centred 4-point cross derivative, and it does change the state (the checks above are not vacuous)."""
    shape = (12, 15)
    h, dt2 = bench.scheme_params(shape)
    k2 = bench.K2
    u, w, up, wq = bench.random_state(shape, np.float64, 5)
    nu, nw = up.copy(), wq.copy()
    bench.numpy_advance(u, w, nu, nw, k2, h, dt2, False)

    def s(f, dj=0, di=0):
        return f[2 + dj:shape[0] - 2 + dj, 2 + di:shape[1] - 2 + di]

    def xy(f):
        return (s(f, 1, 1) - s(f, 1, -1) - s(f, -1, 1) + s(f, -1, -1)) / (4 * h * h)

    ref_u = 2 * s(u) - s(up) + dt2 * ((s(u, 0, 1) - 2 * s(u) + s(u, 0, -1)) / h**2
                                      + k2 * (s(u, 1, 0) - 2 * s(u) + s(u, -1, 0)) / h**2 + (1 - k2) * xy(w))
    ref_w = 2 * s(w) - s(wq) + dt2 * (k2 * (s(w, 0, 1) - 2 * s(w) + s(w, 0, -1)) / h**2
                                      + (s(w, 1, 0) - 2 * s(w) + s(w, -1, 0)) / h**2 + (1 - k2) * xy(u))
    assert np.abs(s(nu) - ref_u).max() <= 1e-13 * np.abs(ref_u).max()
    assert np.abs(s(nw) - ref_w).max() <= 1e-13 * np.abs(ref_w).max()
    assert np.abs(s(nu) - s(up)).max() > 0.1


@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_devito_matches_numpy(bench, precision):
    """In a child process: Devito's operators are built with -ffast-math, and loading one sets the CPU to flush
    subnormals for the whole process (which later tests would inherit)."""
    pytest.importorskip("devito")
    code = f"from benchmarks import bench_peers; print(bench_peers.check_devito_vs_numpy((10, 13), {precision!r}))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=600,
                         cwd=Path(__file__).resolve().parents[1])
    assert out.returncode == 0, out.stderr
    assert float(out.stdout.split()[-1]) <= bench.TOL[precision]["devito"]
