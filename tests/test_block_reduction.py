"""The block reductions of the one-block kernels (``kernels.control.block_reduction``: warp shuffles, then a shared
buffer), which the sweeps' colour checks, the contact trials' summary and tally, and the condensed tail's sums
use. On random values, in blocks of several sizes (the CPU's as cooperative fibers, more of them than the buffer
holds in one round; CUDA's where a GPU is present), every thread must get the same bits, and the result must be
numpy's: the maximum exactly (of each component of a vector too), a sum to rounding, ``trial_join`` as a fold of the threads' values in order (its
tie rule: of equal sigma_xx the smaller node)."""

from __future__ import annotations

import numpy as np
import pytest

from warpplate.device import select_device


def _kernel():
    import warp as wp

    from warpplate.kernels.contact import block_trial_join, trial_join, vec12d
    from warpplate.kernels.control import block_max, block_sum, block_vector_max, block_vector_sum

    @wp.kernel(module="unique", enable_backward=False)
    def reductions(x: wp.array2d(dtype=wp.float64), xs: wp.array(dtype=wp.float32), k: wp.array(dtype=wp.int32),
                   parts: wp.array(dtype=vec12d), out: wp.array2d(dtype=wp.float64), joined: wp.array(dtype=vec12d)):
        lane = wp.tid()
        threads = wp.block_dim()
        a = wp.float64(-1.0e300)
        s = wp.float64(0.0)
        v = vec12d()
        f = wp.float32(-1.0e30)
        g = wp.float32(-1.0e30)
        n = int(-(1 << 30))
        j = vec12d(wp.float64(0.0), wp.float64(0.0), wp.float64(0.0), wp.float64(0.0), wp.float64(-1.0e30),
                   wp.float64(-1.0e30), wp.float64(-1.0e30), wp.float64(-1.0e30), wp.float64(0.0),
                   wp.float64(1 << 30), wp.float64(0.0), wp.float64(0.0))
        i = lane
        while i < x.shape[0]:  # this thread's values, folded (the reductions then join the threads')
            a = wp.max(a, x[i, 0])
            s = s + x[i, 1]
            for c in range(12):
                v[c] = v[c] + x[i, c]
            f = wp.max(f, xs[i])
            g = wp.max(g, -xs[i])
            n = wp.max(n, k[i])
            j = trial_join(j, parts[i])
            i = i + threads
        out[lane, 0] = block_max(a, lane, threads)
        out[lane, 1] = block_sum(s, lane, threads)
        out[lane, 2] = wp.float64(block_max(f, lane, threads))
        out[lane, 3] = wp.float64(block_max(n, lane, threads))
        r = block_vector_sum(v, lane, threads)
        out[lane, 4] = r[0]
        out[lane, 5] = r[11]
        both = block_vector_max(wp.vector(f, g), lane, threads)  # (the sweeps' pair of maxima, float32)
        out[lane, 6] = wp.float64(both[0])
        out[lane, 7] = wp.float64(both[1])
        joined[lane] = block_trial_join(j, lane, threads)

    return reductions


def _reduce(device: str, threads: int, seed: int = 5):
    import warp as wp

    rng = np.random.default_rng(seed)
    count = 3000
    x = rng.standard_normal((count, 12))
    xs = rng.standard_normal(count).astype(np.float32)
    k = rng.integers(-10**6, 10**6, count).astype(np.int32)
    parts = rng.standard_normal((count, 12))
    parts[:, 7] = np.round(parts[:, 7])  # many equal sigma_xx: the tie rule decides
    parts[:, 9] = rng.permutation(count)
    old = wp.config.enable_cpu_blocks
    try:
        wp.config.enable_cpu_blocks = device == "cpu" and threads > 1
        with wp.ScopedDevice(device):
            a = [wp.array(v, dtype=t) for v, t in ((x, wp.float64), (xs, wp.float32), (k, wp.int32))]
            p = wp.array(parts, dtype=wp.types.vector(length=12, dtype=wp.float64))
            out = wp.zeros((threads, 8), dtype=wp.float64)
            joined = wp.zeros(threads, dtype=p.dtype)
            wp.launch(_kernel(), dim=threads, block_dim=threads, inputs=[*a, p, out, joined])
            return (x, xs, k, parts), out.numpy(), joined.numpy()
    finally:
        wp.config.enable_cpu_blocks = old


def _check(inputs, out, joined):
    x, xs, k, parts = inputs
    assert (out == out[0]).all() and (joined == joined[0]).all()  # every thread the same bits
    assert out[0, 0] == x[:, 0].max() and out[0, 2] == xs.max() and out[0, 3] == k.max()
    assert out[0, 6] == xs.max() and out[0, 7] == -xs.min()
    np.testing.assert_allclose(out[0, [1, 4, 5]], [x[:, 1].sum(), x[:, 0].sum(), x[:, 11].sum()], rtol=0, atol=1e-11)
    j = joined[0]
    np.testing.assert_allclose(j[[0, 8, 10]], parts[:, [0, 8, 10]].sum(axis=0), rtol=0, atol=1e-11)
    np.testing.assert_array_equal(j[[1, 2, 3, 4, 5, 6]], parts[:, [1, 2, 3, 4, 5, 6]].max(axis=0))
    top = parts[:, 7].max()
    assert j[7] == top and j[9] == parts[parts[:, 7] == top, 9].min()


@pytest.mark.parametrize("threads", [1, 7, 64, 100])
def test_block_reductions_on_the_cpu(threads):
    """1 thread (the CPU's one-block kernels), and blocks of cooperative fibers: 100 take four rounds of the
    buffer's 32 slots."""
    select_device("cpu")
    _check(*_reduce("cpu", threads))


def _cuda_available() -> bool:
    import warp as wp

    select_device("cpu")
    return wp.is_cuda_available()


@pytest.mark.gpu
@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("threads", [32, 96, 128, 256])
def test_block_reductions_on_gpu(threads):
    """A block of one warp, the tail's 128, the one-block kernels' 256 (this test's kernel, with its many
    reductions, has too many registers for 512 threads), and 96 (three warps, not a power of two: the rounds of 32
    threads' values that the CPU takes)."""
    _check(*_reduce("cuda:0", threads))
