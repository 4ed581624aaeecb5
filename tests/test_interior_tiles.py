"""The interior update by tiles through shared memory (``Solver.interior_tile``,
``elastodynamics.interior_tiles_kernel``) against the march down columns (``advance_interior``): the same
``interior_update`` of the same values, so the new level is equal bit for bit, on random fields and through a
contact run, with tiles that do not divide the grid, a box smaller than it and an absorbing layer."""

import dataclasses

import numpy as np
import pytest
import warp as wp

from warpplate.kernels import elastodynamics as E
from warpplate.problem import AbsorbingLayer, Material, Numerics, Plate, PressureLoad, Problem
from warpplate.scenes import paper_case, run_contact
from warpplate.solver import Solver


def _solver(geometry: str, precision: str, absorbing: bool) -> Solver:
    p = Problem(material=Material(poisson=0.3), plate=Plate(bottom="halfspace" if absorbing else "free"),
                geometry=geometry, t_end=1.0, observe=1.0,
                load=PressureLoad(half_width=0.5, rise_time=0.5, amplitude=1e-3),
                absorbing=AbsorbingLayer(extent=1.5, width=0.5) if absorbing else None,
                numerics=Numerics(cells_per_h=24, device="cpu", precision=precision))
    return Solver(p)


@pytest.mark.parametrize("geometry,precision,absorbing", [("axisymmetric", "float64", False),
                                                          ("axisymmetric", "float32", True),
                                                          ("plane", "float64", True), ("plane", "float32", False)])
def test_tiles_equal_the_march_on_random_fields(geometry, precision, absorbing):
    s = _solver(geometry, precision, absorbing)
    g, st = s.grid, s.state
    assert (s._layer[0] < g.nx) == absorbing  # the layer's damping inside the grid where asked
    rng = np.random.default_rng(7)
    fields = [rng.standard_normal(g.shape).astype(s.np_dtype) for _ in range(4)]
    args = s._interior_args()
    ref = None
    # the whole interior, and a box of it (rows from 5, 9 rows, 17 columns): the nodes outside stay untouched
    for j0, j1, width in ((2, g.ny - 2, g.nx - 4), (5, 14, 17)):
        for tile in (None, (16, 64), (5, 7)):
            for a, v in zip((st.u, st.w, st.u_prev, st.w_prev), fields):
                a.assign(v)
            if tile is None:
                wp.launch(E.advance_interior, dim=(-(-(j1 - j0) // 4), width), inputs=args + [j0, j1, 4],
                          device=s.device)
                ref = st.u_prev.numpy().copy(), st.w_prev.numpy().copy()
                changed = ref[1] != fields[3]
                assert changed[j0:j1, 2:2 + width].all() and changed.sum() == (j1 - j0) * width
                continue
            wp.launch_tiled(E.interior_tiles_kernel(*tile), dim=[-(-(j1 - j0) // tile[0]), -(-width // tile[1])],
                            inputs=args + [j0, j1, 2 + width], block_dim=64, device=s.device)
            np.testing.assert_array_equal(st.u_prev.numpy(), ref[0])
            np.testing.assert_array_equal(st.w_prev.numpy(), ref[1])


def test_tiled_solver_equals_the_march_through_a_contact_run():
    """The paper's sphere on a free plate: the contact history and the final field bit for bit, with the
    active region growing through the run (boxes that the tiles do not divide)."""
    p = paper_case("sphere", "free", cells_per_h=14, t_end=1.5, device="cpu")
    runs = []
    for tile in (None, (16, 64)):
        s = Solver(p)
        s.interior_tile = tile
        run = run_contact(p, solver=s)[0]
        runs.append((run, s.displacement()))
    (a, (ua, wa)), (b, (ub, wb)) = runs
    assert np.abs(a.force).max() > 0
    for name in ("force", "contact_radius", "trials"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_array_equal(ua, ub)
    np.testing.assert_array_equal(wa, wb)


def test_tiled_interior_on_the_cpu_runs_in_one_row_block():
    s = _solver("axisymmetric", "float64", False)
    s = Solver(dataclasses.replace(s.problem, numerics=dataclasses.replace(s.problem.numerics, cells_per_h=200)))
    s._threads = 2
    assert len(s.row_blocks(*s.grid.shape)) == 2
    s.interior_tile = (16, 64)
    assert s.row_blocks(*s.grid.shape) == [(2, s.grid.ny - 2)]


def test_resident_blocks_by_registers_threads_and_shared_memory():
    """``device.resident_blocks``, the occupancy that ``Solver._spare_sm`` relies on (one block an SM), against
    the CUDA occupancy rules worked by hand for an H100 (sm_90: 65536 registers in units of 256 per warp,
    2048 threads, 32 blocks, 228 KiB of shared memory with 1 KiB reserved per block) and an sm_89 card."""
    from warpplate.device import resident_blocks

    assert resident_blocks(96, 256) == 2  # the march in float32: 3072 registers a warp, 24576 a block
    assert resident_blocks(96, 512) == 1  # 49152 of 65536
    assert resident_blocks(126, 512) == 1  # float64: rounded up to 128 a thread, exactly 65536
    assert resident_blocks(130, 512) == 0  # more than an SM holds
    assert resident_blocks(255, 256) == 1  # the search's block: 256 x 256
    assert resident_blocks(64, 1024) == 1 and resident_blocks(65, 1024) == 0
    assert resident_blocks(32, 256) == 8  # 2048 threads an SM
    assert resident_blocks(16, 32) == 32  # 32 blocks an SM
    assert resident_blocks(64, 256, 17_664) == 4 and resident_blocks(32, 256, 17_664) == 8
    assert resident_blocks(32, 256, 70_000) == 3  # 233472 // 71024
    assert resident_blocks(32, 256, 0, arch=89) == 6 and resident_blocks(16, 32, 0, arch=89) == 16
