"""How the interior update is launched on CUDA: the occupancy arithmetic that ``Solver._spare_sm`` relies on,
and the builds of the march (``elastodynamics.march_kernel``: the nodes loaded ahead, ``Solver.interior_ahead``,
and a register cap, ``Solver.interior_registers``), which must give the same result (on the CPU the cap is
ignored, so this checks the build and the solver's use of it; tests/test_devices.py checks it bit for bit on a
GPU)."""

import warnings

import numpy as np
import pytest

from warpplate.device import resident_blocks
from warpplate.kernels import elastodynamics as E
from warpplate.scenes import paper_case, run_contact
from warpplate.solver import (FORK_AT_SEARCH_FROM, INTERIOR_ROWS_CPU, PRIORITY_FROM, SPARE_SM_BELOW, Solver,
                              fork_at_for, interior_ahead_for, search_priority_for, spare_sm_for)


def test_resident_blocks_by_registers_and_threads():
    """``device.resident_blocks`` against the CUDA occupancy rules worked by hand for an H100 (sm_90: 65536
    registers in four quarters of 16384, in units of 256 per warp, 2048 threads, 32 blocks an SM) and an sm_89
    card; 25 warps of 80 registers did not launch on an H200 (error 701), 24 did."""
    assert resident_blocks(96, 256) == 2  # the march in float32: 3072 registers a warp, 24576 a block
    assert resident_blocks(96, 512) == 1  # 49152 of 65536
    assert resident_blocks(126, 512) == 1  # float64: rounded up to 128 a thread, exactly 65536
    assert resident_blocks(130, 512) == 0  # more than an SM holds
    assert resident_blocks(255, 256) == 1  # the search's block: 256 x 256
    assert resident_blocks(64, 1024) == 1 and resident_blocks(65, 1024) == 0  # the march capped at 64
    assert resident_blocks(80, 768) == 1 and resident_blocks(80, 800) == 0  # 6 warps of 2560 a quarter, not 7
    assert resident_blocks(116, 512) == 1 and resident_blocks(116, 544) == 0  # 4 of 3840 a quarter
    assert resident_blocks(80, 256) == 3 and resident_blocks(72, 256) == 3  # the float32 march (3 or 2 ahead)
    assert resident_blocks(32, 256) == 8  # 2048 threads an SM
    assert resident_blocks(16, 32) == 32  # 32 blocks an SM
    assert resident_blocks(32, 256, arch=89) == 6 and resident_blocks(16, 32, arch=89) == 16


def test_every_march_build_equals_the_march_through_a_contact_run():
    """The paper's sphere on a free plate with the march loading 1, 2 and 3 nodes ahead, built with at most 64
    registers a thread, with the lines 8 rows ahead fetched into L2 (nothing on the CPU; built and run), and
    with 3 and 13 rows a thread (``Solver.interior_rows``), and with a lead (``Solver.interior_lead``: the first
    40% / 100% of the rows 8 a thread, the rest 5 / the solver's 8): the contact history and the final field bit
    for bit against the solver's own march."""
    assert E.march_kernel(1, 64) is E.march_kernel(1, 64) and E.march_kernel(1, 64) is not E.march_kernel(1)
    with pytest.raises(ValueError, match="ahead = 4: allowed 1, 2 or 3"):
        E.march_kernel(4)
    with pytest.raises(ValueError, match=r"prefetch = 1: allowed 0 \(none\) or 2 to 64 rows ahead"):
        E.march_kernel(2, 0, 1)
    p = paper_case("sphere", "free", cells_per_h=14, t_end=1.0, device="cpu")
    runs = []
    for ahead, registers, prefetch, rows, lead in ((None, None, None, None, 0), (1, None, None, None, 0),
                                                   (2, None, None, None, 0), (3, None, None, None, 0),
                                                   (3, 64, None, None, 0), (3, None, 8, None, 0),
                                                   (None, None, None, 3, 0), (2, None, None, 13, 0),
                                                   (None, None, None, 5, 0.4), (None, None, None, None, 1)):
        s = Solver(p)
        s.interior_ahead, s.interior_registers, s.interior_prefetch = ahead, registers, prefetch
        s.interior_rows, s.interior_by_rows, s.interior_lead = rows, False, lead
        assert s._march() is E.march_kernel(ahead or interior_ahead_for(True, "float64"), registers or 0,
                                            prefetch or 0)
        run = run_contact(p, solver=s)[0]
        assert s.interior_rows_used == (rows or INTERIOR_ROWS_CPU)
        n = s.grid.ny - 4  # the march's rows (the box is the whole grid at the end)
        assert s.interior_lead_used[0] == (0 if not lead else min(-(-round(lead * n) // 8), -(-n // 8)))
        runs.append((run, s.displacement()))
    for name, value, message in (("interior_lead", 1.5, "Solver.interior_lead = 1.5: allowed a share from 0 to 1"),
                                 ("interior_lead", True, "Solver.interior_lead = True: allowed a share"),
                                 ("interior_rows", 0, "Solver.interior_rows = 0: allowed 1 to 1024 rows a thread")):
        bad = Solver(p)
        setattr(bad, name, value)
        with warnings.catch_warnings():  # one error, before any capture (no fallback warning first)
            warnings.simplefilter("error")
            with pytest.raises(ValueError, match=message):
                bad.step()
    (a, (ua, wa)) = runs[0]
    assert np.abs(a.force).max() > 0
    for b, (ub, wb) in runs[1:]:
        for name in ("force", "contact_radius", "trials"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        np.testing.assert_array_equal(ua, ub)
        np.testing.assert_array_equal(wa, wb)


def test_the_free_sm_is_left_below_its_size():
    """``Solver.spare_sm`` auto: an SM left free for the search below SPARE_SM_BELOW grid points, every SM from
    there (``solver.spare_sm_for``); a solver resolves it when made, and a value given after stands."""
    assert spare_sm_for(SPARE_SM_BELOW - 1) and not spare_sm_for(SPARE_SM_BELOW)
    assert spare_sm_for(10_000) and not spare_sm_for(16_000_000)
    s = Solver(paper_case("sphere", "free", cells_per_h=10, t_end=0.2, device="cpu"))
    assert s.spare_sm is True
    s.spare_sm = False
    assert s.spare_sm is False and Solver.spare_sm == "auto"


def test_the_chain_runs_at_the_higher_priority_from_its_size():
    """``Solver.search_priority`` auto: on CUDA from PRIORITY_FROM[precision] grid points, never on the CPU; the
    fork (``fork_at_for``) is then at the step's start, else at the search from FORK_AT_SEARCH_FROM points; a CPU
    solver resolves both when made."""
    for precision, points in PRIORITY_FROM.items():
        assert search_priority_for(True, points, precision) and not search_priority_for(True, points - 1, precision)
        assert not search_priority_for(False, 10**9, precision)
    assert fork_at_for(True, 10**8, priority=True) == "start" and fork_at_for(True, 10**8) == "search"
    assert fork_at_for(True, FORK_AT_SEARCH_FROM - 1) == "start" and fork_at_for(False, 10**8) == "start"
    s = Solver(paper_case("sphere", "free", cells_per_h=10, t_end=0.2, device="cpu"))
    assert s.search_priority is False and s.fork_at == "start" and Solver.search_priority == "auto"


def test_the_benchmarks_interior_choices():
    """``--interior`` of the benchmarks (``bench_step.interior_choice``): rows, or
    auto|march|pairs[+K][pP][@R][rN][lP], maps to (interior_ahead, interior_registers, interior_prefetch,
    interior_rows, interior_pairs, interior_by_rows, interior_lead), None where the solver's own; out-of-range
    values are refused (None), so the script's error names them."""
    from benchmarks.bench_step import interior_choice

    assert interior_choice("march") == (None, None, None, None, False, False, None)
    assert interior_choice("march+1p4") == (1, None, 4, None, False, False, None)
    assert interior_choice("march+2p0@80") == (2, 80, 0, None, False, False, None)
    assert interior_choice("marchp4") == (None, None, 4, None, False, False, None)
    assert interior_choice("march+1p4r24") == (1, None, 4, 24, False, False, None)
    assert interior_choice("marchr16")[3] == 16
    assert interior_choice("pairs") == (None, None, None, None, True, False, None)
    assert interior_choice("pairsp4r31") == (None, None, 4, 31, True, False, None)
    assert interior_choice("pairsr8l40") == (None, None, None, 8, True, False, 0.4)
    assert interior_choice("marchl0")[6] == 0 and interior_choice("pairsl100")[6] == 1
    assert interior_choice("rows") == (None, None, None, None, None, True, None)
    assert interior_choice("auto") == (None,) * 7 and interior_choice("autor8")[3] == 8
    for bad in ("march+4", "march+2p1", "march+2p65", "march@15", "march@256", "march@80p4", "lanes+2", "marchr0",
                "marchr65", "marchr16p4", "pairs+2", "pairs@64", "auto+1", "rows+1", "rowsp4", "rowsr8", "pairsl101",
                "pairsl40r8", "rowsl40"):
        assert interior_choice(bad) is None, bad


@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("geometry", ["axisymmetric", "plane"])
def test_two_columns_and_one_row_a_thread_equal_the_march(precision, geometry):
    """``Solver.interior_pairs`` (``march_pairs_kernel``: two columns a thread, each row's pair one load) and
    ``Solver.interior_by_rows`` (``advance_interior_rows``: one whole row a thread, the CPU's vectorised loop) on
    the CPU: one interior launch over random levels n and n-1 (an absorbing layer reaching into the interior),
    for even and odd widths (the last thread's second column then not its own) and row ranges not a whole number
    of threads' rows, gives level n+1 bit for bit as the march one column a thread, and leaves every node outside
    the launch's rows and columns as it was; on a grid of an odd number of columns pairs fall back to that
    march."""
    import dataclasses

    from warpplate.grid import Grid
    from warpplate.problem import AbsorbingLayer, Numerics, Plate, Problem

    p = Problem(geometry=geometry, plate=Plate(bottom="halfspace"), t_end=1.0,
                absorbing=AbsorbingLayer(width=0.5), numerics=Numerics(cells_per_h=20, precision=precision,
                                                                         device="cpu"))
    g = dataclasses.replace(Grid.for_problem(p), nx=90, ny=40, reason="a test's grid")
    rng = np.random.default_rng(7)
    levels = [rng.random(g.shape) - 0.5 for _ in range(4)]
    results = {}
    for kind in ("march", "pairs", "rows"):
        s = Solver(p, g)
        s.interior_pairs, s.interior_rows, s.interior_by_rows = kind == "pairs", 5, kind == "rows"
        assert s._pairs() is (kind == "pairs") and s._march() is {
            "march": E.march_kernel(1), "pairs": E.march_pairs_kernel(precision),
            "rows": E.advance_interior_rows}[kind]
        for j0, j1, width in ((2, 38, 86), (3, 31, 85), (2, 9, 17), (2, 38, 1)):
            for a, v in zip((s.state.u, s.state.w, s.state.u_prev, s.state.w_prev), levels):
                a.assign(v.astype(s.np_dtype))
            s._launch_rows(s._interior_args(), j0, j1, width)
            results[kind, j0, j1, width] = (s.state.u_prev.numpy().copy(), s.state.w_prev.numpy().copy())
    for (kind, j0, j1, width), (u, w) in results.items():
        if kind == "march":
            continue
        u1, w1 = results["march", j0, j1, width]
        np.testing.assert_array_equal(u, u1)
        np.testing.assert_array_equal(w, w1)
        inside = np.zeros(g.shape, bool)
        inside[j0:j1, 2:2 + width] = True
        before = levels[2].astype(u.dtype)
        assert (u[~inside] == before[~inside]).all() and (u[inside] != before[inside]).all()
    with pytest.raises(ValueError, match=r"Solver.interior_rows = 0: allowed 1 to 1024 rows a thread"):
        s.interior_rows = 0
        s._launch_rows(s._interior_args(), 2, 38, 86)
    odd = Solver(p, dataclasses.replace(g, nx=91))
    odd.interior_pairs, odd.interior_by_rows = True, False
    assert not odd._pairs() and odd._march() is E.march_kernel(1)


def test_a_contact_run_two_columns_or_one_row_a_thread_equals_one_column():
    """The paper's sphere on a free plate over a grid of 400 columns (even: ``Solver.interior_pairs`` applies)
    with the active region growing: with two columns a thread and with one row a thread (the CPU's default,
    ``Solver.interior_by_rows`` None), the contact history and the final field bit for bit as the march one column
    a thread (the CPU's two threads of row blocks)."""
    import dataclasses

    from warpplate.grid import Grid

    p = paper_case("sphere", "free", cells_per_h=60, t_end=0.6, device="cpu")
    g = dataclasses.replace(Grid.for_problem(p), nx=400, reason="a test's grid")
    runs = []
    for pairs, by_rows in ((False, False), (True, False), (False, None)):
        s = Solver(p, g)
        s.interior_pairs, s.interior_by_rows, s.cpu_split_points = pairs, by_rows, 0  # (threads from any box)
        run = run_contact(p, solver=s)[0]
        assert s._pairs() is pairs and s._by_rows() is (by_rows is None) and s.use_active_region
        runs.append((run, s.displacement()))
    (a, (ua, wa)) = runs[0]
    assert np.abs(a.force).max() > 0
    for b, (ub, wb) in runs[1:]:
        for name in ("force", "contact_radius", "trials"):
            np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
        np.testing.assert_array_equal(ua, ub)
        np.testing.assert_array_equal(wa, wb)


def test_two_columns_a_thread_by_default_in_float32():
    """``Solver.interior_pairs`` auto (``solver.interior_pairs_for``): two columns a thread in float32 on the CPU's
    march (``Solver.interior_by_rows`` False) and on CUDA from PAIRS_FROM_CUDA grid points (on a grid of an even
    number of columns), one column in float64 and on smaller CUDA grids; a value given stands. The CPU's own
    interior is one row a thread (``interior_by_rows_for``), CUDA's the march."""
    import dataclasses

    from warpplate.grid import Grid
    from warpplate.solver import PAIRS_FROM_CUDA, interior_by_rows_for, interior_pairs_for

    assert interior_pairs_for(False, "float32") and not interior_pairs_for(False, "float64")
    assert interior_pairs_for(True, "float32", PAIRS_FROM_CUDA) and not interior_pairs_for(True, "float32",
                                                                                            PAIRS_FROM_CUDA - 1)
    assert not interior_pairs_for(True, "float64", 10**9)
    assert interior_by_rows_for(True) and not interior_by_rows_for(False)
    p = paper_case("sphere", "free", cells_per_h=10, t_end=0.2, device="cpu")
    p32 = dataclasses.replace(p, numerics=dataclasses.replace(p.numerics, precision="float32"))
    even = dataclasses.replace(Grid.for_problem(p32), nx=40, reason="a test's grid")

    def solver(problem, grid, by_rows=False):
        s = Solver(problem, grid)
        s.interior_by_rows = by_rows
        return s

    assert solver(p32, even)._pairs() and solver(p32, even)._march() is E.march_pairs_kernel("float32")
    assert not solver(p32, dataclasses.replace(even, nx=41))._pairs()
    assert not solver(p, dataclasses.replace(even, nx=40))._pairs()
    s = solver(p32, even)
    s.interior_pairs = False
    assert not s._pairs() and Solver.interior_pairs == "auto"
    own = solver(p32, even, None)  # the CPU's own: one row a thread, two columns or not
    assert own._by_rows() and not own._pairs() and own._march() is E.advance_interior_rows
    assert own.interior_pairs is True and Solver.interior_by_rows is None
    import types

    own.device = types.SimpleNamespace(is_cpu=False, is_cuda=True)  # (as a CUDA solver sees it)
    assert not own._by_rows()  # None: the march
    own.interior_by_rows = True
    with pytest.raises(ValueError, match=r"Solver.interior_by_rows = True on .*: allowed on the CPU only"):
        own._by_rows()
