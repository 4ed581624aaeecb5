"""The one place where warpplate chooses a device and a floating-point type.

Warp is imported lazily here, so that importing :mod:`warpplate` (problem descriptions, the CLI's ``--help``)
stays fast and works without initialising CUDA.
"""

from __future__ import annotations

import os

__all__ = [
    "select_device", "warp_dtype", "numpy_dtype", "prepare_kernels", "resident_blocks", "run_by_node_priority",
    "node_priority_available",
]

_initialised = False


def _warp():
    global _initialised
    import warp as wp

    if not _initialised:
        wp.config.log_level = wp.LOG_WARNING
        wp.config.quiet = True
        if "WARP_CACHE_PATH" in os.environ:
            wp.config.kernel_cache_dir = os.environ["WARP_CACHE_PATH"]
        wp.init()
        _initialised = True
    return wp


def select_device(name: str = "auto"):
    """``auto`` (the first CUDA device if there is one, else the CPU), ``cpu``, ``cuda`` or ``cuda:N``."""
    wp = _warp()
    if name == "auto":
        return wp.get_device("cuda:0" if wp.is_cuda_available() else "cpu")
    if name.startswith("cuda") and not wp.is_cuda_available():
        raise ValueError(f"device = {name!r} is not available here: allowed auto | cpu (no CUDA device found)")
    return wp.get_device(name)


def warp_dtype(precision: str):
    wp = _warp()
    return {"float32": wp.float32, "float64": wp.float64}[precision]


def prepare_kernels(kernels, dtype, device, build=(), workers: int | None = None) -> None:
    """Every generic kernel of ``kernels`` overloaded for the field type ``dtype`` (each ``Any``, scalar or array
    element, taken as ``dtype``), then the Warp modules of the kernels in ``build`` built (compiled, or loaded from
    Warp's kernel cache) on ``device`` in ``workers`` parallel threads (default: one a core). Warp builds a module
    again whenever a kernel of it gets a new overload, and a run's first launch of each kernel adds one: a first
    run on the CPU built ``elastodynamics`` three times and ``diagnostics`` four, one module after another
    (``benchmarks/first_run.py``). Declared together, each module is built once; built together, the modules
    take the time of the longest, not of their sum, where there are cores for them."""
    import typing

    wp = _warp()
    from warp._src.types import is_array, type_is_generic

    def concrete(t):
        if t is typing.Any:
            return dtype
        if is_array(t) and type_is_generic(t.dtype):
            return wp.array(dtype=dtype, ndim=t.ndim)
        return t

    for kernel in kernels:
        if kernel.is_generic:
            kernel.add_overload([concrete(a.type) for a in kernel.adj.args])
    modules = list({id(k.module): k.module for k in build}.values())
    if modules:
        wp.force_load(device=device, modules=modules, max_workers=workers or os.cpu_count() or 1)


def numpy_dtype(precision: str):
    import numpy as np

    return {"float32": np.float32, "float64": np.float64}[precision]


def resident_blocks(registers: int, block_dim: int, arch: int = 90) -> int:
    """Blocks of ``block_dim`` threads of a CUDA kernel of ``registers`` registers per thread, without shared
    memory, that one SM of compute capability ``arch`` (x 10) holds at once: 65536 registers an SM in four
    quarters, allocated to each warp in units of 256 within one quarter; at most 2048 threads and 32 blocks an SM
    (1536 and 16 on sm_86, sm_87 and sm_89).
    (The registers of a compiled kernel: ``wp.get_cuda_kernel_properties``; Warp sets no launch bounds, so they
    do not depend on the block size.)"""
    small = arch in (86, 87, 89)
    warps = -(-block_dim // 32)
    per_warp = -(-registers * 32 // 256) * 256
    # the register file is four quarters of 16384, one a scheduler, and a warp's registers lie in one quarter
    # (a block of 25 warps of 80 registers, 64000 of 65536, does not launch: CUDA error 701 on an H200)
    return min(4 * (16384 // per_warp) // warps, (1536 if small else 2048) // block_dim, 16 if small else 32)


CU_GRAPH_INSTANTIATE_FLAGS = 1 | 8  # CUDA_GRAPH_INSTANTIATE_FLAG_AUTO_FREE_ON_LAUNCH | _USE_NODE_PRIORITY


def _driver():
    """The CUDA driver library through ctypes, or None where it is not found by that name (it is on Linux)."""
    import ctypes

    try:
        return ctypes.CDLL("libcuda.so.1")
    except OSError:
        return None


def node_priority_available() -> bool:
    """Whether ``run_by_node_priority`` can instantiate graphs here (the driver library is found)."""
    return _driver() is not None


def run_by_node_priority(graph) -> bool:
    """Instantiate a captured CUDA ``graph`` (``wp.ScopedCapture(...).graph``, not yet launched) so that each kernel node runs at
    the priority of the stream it was captured on: Warp instantiates a graph to run at its launch stream's
    priority, and the driver's USE_NODE_PRIORITY flag makes the block scheduler dispatch a higher-priority node's
    blocks ahead of a lower one's that are waiting. Returns False (the graph left to Warp) where the CUDA driver
    library is not found by that name (it is on Linux)."""
    import ctypes

    wp = _warp()
    cuda = _driver()
    if cuda is None:
        return False
    instantiate = cuda.cuGraphInstantiateWithFlags
    instantiate.argtypes = [ctypes.POINTER(ctypes.c_void_p), ctypes.c_void_p, ctypes.c_ulonglong]
    instantiate.restype = ctypes.c_int
    executable = ctypes.c_void_p()
    with wp.ScopedDevice(graph.device):
        result = instantiate(ctypes.byref(executable), graph.graph, CU_GRAPH_INSTANTIATE_FLAGS)
    if result != 0:
        raise RuntimeError(f"cuGraphInstantiateWithFlags failed (CUresult {result})")
    graph.graph_exec = executable  # (before its first launch, where Warp would make its own: Warp launches this
    return True  # one, and destroys it with the graph)
