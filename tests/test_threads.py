"""The CPU row-block split of the interior update (one block per core from parallel threads) gives bitwise the
same result as one launch: each node reads level n around it and writes only its own level n+1."""

import numpy as np
import pytest

import warpplate.solver as solver_module
from warpplate.scenes import paper_case
from warpplate.solver import Solver


def _run(monkeypatch, cores: int, split_points: int, by_rows=None):
    monkeypatch.setattr(solver_module.os, "cpu_count", lambda: cores)
    monkeypatch.setattr(solver_module, "CPU_SPLIT_POINTS", split_points)
    s = Solver(paper_case("sphere", "free", cells_per_h=24, t_end=0.5, device="cpu"))
    s.interior_by_rows = by_rows
    for _ in range(s.n_steps):
        s.step()
    return len(s._row_blocks), s.displacement(), [c.force for c in s.contact.history], s._recorded


@pytest.mark.parametrize("by_rows", [None, False])
def test_row_blocks_are_bitwise_equal_to_one_launch(monkeypatch, by_rows):
    """Three row blocks, their launches recorded once per level parity and box and replayed
    (``Solver._cpu_launches``), against one launch: the same field and forces bit for bit, with the CPU's
    interior (one row a thread) and with the march (``Solver.interior_by_rows`` False)."""
    blocks1, (u1, w1), f1, recorded1 = _run(monkeypatch, 1, 0, by_rows)
    blocks3, (u3, w3), f3, recorded3 = _run(monkeypatch, 3, 0, by_rows)
    assert blocks1 == 1 and blocks3 == 3
    assert not recorded1 and len(recorded3) >= 2  # (both parities of the level arrays)
    for edges, rows, far in recorded3.values():  # the edges, three row blocks and no far-field edges
        assert edges and len(rows) == 3 and far == []
    assert np.array_equal(u1, u3) and np.array_equal(w1, w3) and f1 == f3


def test_row_blocks_with_far_field_edges_are_bitwise_equal_to_one_launch(monkeypatch):
    """A half-space with an absorbing layer, whose far-field edges (``far_field_edge``) follow the interior:
    recorded after the row blocks and replayed after them, against one launch, bit for bit."""
    from warpplate.problem import AbsorbingLayer, Numerics, Plate, PressureLoad, Problem

    runs = []
    for cores in (1, 3):
        monkeypatch.setattr(solver_module.os, "cpu_count", lambda cores=cores: cores)
        monkeypatch.setattr(solver_module, "CPU_SPLIT_POINTS", 0)
        p = Problem(plate=Plate(bottom="halfspace"), t_end=1.0, observe=1.0,
                    load=PressureLoad(half_width=0.5, rise_time=0.5, amplitude=1e-3),
                    absorbing=AbsorbingLayer(extent=1.5, width=0.5), numerics=Numerics(cells_per_h=24, device="cpu"))
        s = Solver(p)
        assert s.far_field
        for _ in range(s.n_steps):
            s.step()
        runs.append((len(s._row_blocks), s.displacement(), s._recorded))
    (b1, (u1, w1), rec1), (b3, (u3, w3), rec3) = runs
    assert b1 == 1 and b3 == 3 and not rec1
    assert rec3 and all(len(far) == 2 for _, _, far in rec3.values())
    assert np.abs(w1).max() > 0
    assert np.array_equal(u1, u3) and np.array_equal(w1, w3)


def test_a_failed_graph_capture_falls_back_to_eager_launches(monkeypatch):
    """If the device cannot capture the step (a capture error), the solver
    warns once and runs the same launches eagerly: the same history bit for bit."""
    problem = paper_case("cone", "free", cells_per_h=12, t_end=1.0, device="cpu")
    ref = Solver(problem)
    for _ in range(ref.n_steps):
        ref.step()
    s = Solver(problem)

    def broken(*args, **kwargs):
        raise RuntimeError("capture not supported here")

    monkeypatch.setattr(s, "_capture", broken)
    with pytest.warns(RuntimeWarning, match="running the same launches eagerly"):
        for _ in range(s.n_steps):
            s.step()
    assert not s.use_graphs
    assert [c.force for c in s.contact.history] == [c.force for c in ref.contact.history]


def test_rows_per_thread_do_not_change_the_result(monkeypatch):
    """A thread of advance_interior marches down R rows of its column, loading ahead of its stores (CUDA picks
    R = 1 ... 16 by grid size, the march on the CPU 8): every R gives the same step bit for bit, including R that
    do not divide the rows and R = 1 (no reuse of the neighbourhood)."""
    runs = []
    for rows in (1, 3, 8, 16):
        monkeypatch.setattr(solver_module, "INTERIOR_ROWS_CPU", rows)
        runs.append(_run(monkeypatch, 1, 0, by_rows=False))
    for blocks, (u, w), f, _ in runs[1:]:
        assert np.array_equal(u, runs[0][1][0]) and np.array_equal(w, runs[0][1][1]) and f == runs[0][2]
    assert np.abs(runs[0][1][1]).max() > 0


def test_interior_rows_fill_the_device():
    """On CUDA the rows per thread are halved from 16 while the launch would have fewer than
    INTERIOR_THREADS_CUDA threads; the CPU keeps its 8."""
    from warpplate.solver import INTERIOR_ROWS_CPU, INTERIOR_THREADS_CUDA, interior_rows

    assert interior_rows(True, 46, 96) == interior_rows(True, 4000, 4000) == INTERIOR_ROWS_CPU
    assert interior_rows(False, 46, 196) == 1  # 1e4 points: every thread one node
    assert interior_rows(False, 3996, 3996) == 16  # 1.6e7 points
    for rows, width in ((46, 196), (220, 890), (496, 1996), (996, 3996), (3996, 3996), (20, 20)):
        r = interior_rows(False, rows, width)
        threads = width * -(-rows // r)
        assert r in (1, 2, 4, 8, 16) and (threads >= INTERIOR_THREADS_CUDA or r == 1)
        assert r == 16 or width * -(-rows // (2 * r)) < INTERIOR_THREADS_CUDA  # the largest R that fills it
        assert interior_rows(False, rows, width, True) == r or r == 16  # (longer rows only where 16 fill it)


def test_interior_rows_longer_in_float32():
    """Where 16 rows a thread fill INTERIOR_THREADS_CUDA, a float32 step whose chain is not at the higher priority
    (``long_rows``) takes INTERIOR_ROWS_FLOAT32_CUDA rows a thread; smaller launches, the CPU and the rest keep
    the rule above."""
    from warpplate.solver import INTERIOR_ROWS_CPU, INTERIOR_ROWS_FLOAT32_CUDA, interior_rows

    assert interior_rows(False, 1996, 7996, True) == INTERIOR_ROWS_FLOAT32_CUDA == 31
    assert interior_rows(False, 1996, 7996) == 16
    assert interior_rows(False, 496, 1996, True) == interior_rows(False, 496, 1996) == 8  # 1e6 points: halved
    assert interior_rows(True, 1996, 7996, True) == INTERIOR_ROWS_CPU
    # two columns a thread: 8 rows where 16 fill the device (3998 threads' columns at 8000 columns)
    assert interior_rows(False, 1996, 3998, True, True) == interior_rows(False, 1996, 3998, False, True) == 8
    assert interior_rows(False, 496, 998, True, True) == 4  # 1e6 points: halved from 16 as one column's




class _OrderedStream:
    """Stands in on the CPU for the second CUDA stream of ``Solver.overlapped``: its launch runs at the fork
    point (the step's start, before the edges and row 2, the face solve and the search) or where it is issued
    (after them)."""

    def __init__(self, at_fork: bool):
        self.at_fork = at_fork


def _run_two_streams(monkeypatch, problem, at_fork: bool | None, row_two_aside: bool = False):
    """A run whose interior below row 2 (``row_two_aside``: from row 2) is launched as on the second stream, at
    the fork point or after the search (``at_fork`` None: one stream)."""
    launch_rows = Solver._launch_rows

    def aside(self):
        j0, j1 = self._row_blocks[0]
        return self._interior_args(), j0 + 1 - int(row_two_aside), j1, min(self._box[1], self.grid.nx - 2) - 2

    def rows_on(self, args, j0, j1, width, stream=None):
        if isinstance(stream, _OrderedStream):
            if not stream.at_fork:
                launch_rows(self, *aside(self))
        else:
            launch_rows(self, args, j0, j1, width, stream)

    launch_edges = Solver._launch_edges
    if row_two_aside:  # (not with the edges)
        monkeypatch.setattr(Solver, "_launch_edges", lambda self, rows, cols, row_two: launch_edges(self, rows, cols, 0))

    def fork_point(self):
        if self._side.at_fork:
            launch_rows(self, *aside(self))

    monkeypatch.setattr(Solver, "_launch_rows", rows_on)
    monkeypatch.setattr(Solver, "_fork_point", fork_point)
    monkeypatch.setattr(Solver, "_fork_side", lambda self, fork: self._side)
    monkeypatch.setattr(Solver, "_join_side", lambda self: None)
    s = Solver(problem)
    s.use_graphs = False
    if at_fork is not None:
        s._two_streams, s._side = True, _OrderedStream(at_fork)
    sides = 0
    for _ in range(s.n_steps):
        s.step()
        sides += s.overlapped()
    monkeypatch.undo()
    return sides, s.n_steps, s.displacement(), s.contact.history if s.contact else None


def test_two_stream_step_does_not_depend_on_the_order_of_its_branches(monkeypatch):
    """On CUDA the interior below row 2 runs on a second stream beside the face solve and the contact search
    (``Solver.overlapped``; row 2 with the edges, ``advance_edges``' last threads), so nothing either branch
    writes may be read by the other. Run here in either
    order, the interior before the edges and the search (it must not read what they write) or after them (the
    search must not read the interior below row 2: the face stress reads row 2, which stays on the step's stream),
    the step is bitwise that of one stream, for a contact run (free bottom: both faces) and a pressure load."""
    from warpplate.scenes import lamb_problem

    cases = [paper_case("sphere", "free", cells_per_h=16, t_end=1.5, device="cpu"),
             lamb_problem(cells_per_h=12, t_end=1.0, device="cpu")]
    for problem in cases:
        ref = _run_two_streams(monkeypatch, problem, None)
        assert ref[0] == 0 and np.abs(ref[2][1]).max() > 0
        for at_fork in (True, False):
            sides, steps, (u, w), history = _run_two_streams(monkeypatch, problem, at_fork)
            assert sides >= steps - 2  # the two-stream path ran (all but the first steps of the active region)
            assert np.array_equal(u, ref[2][0]) and np.array_equal(w, ref[2][1])
            if history is not None:
                assert [(c.force, c.contact_radius, c.trials, c.max_sigma_xx) for c in history] == \
                       [(c.force, c.contact_radius, c.trials, c.max_sigma_xx) for c in ref[3]]


def test_the_branch_order_check_sees_the_search_reading_row_two(monkeypatch):
    """The check above can fail: with row 2 on the second stream too, launched after the search, the contact
    history changes (the face stress' one-sided depth derivative reads row 2 of the new level), the force not."""
    problem = paper_case("sphere", "free", cells_per_h=16, t_end=1.5, device="cpu")
    ref = _run_two_streams(monkeypatch, problem, None)
    moved = _run_two_streams(monkeypatch, problem, False, row_two_aside=True)
    assert moved[0] >= moved[1] - 2
    assert [c.max_sigma_xx for c in moved[3]] != [c.max_sigma_xx for c in ref[3]]
    assert [c.force for c in moved[3]] == [c.force for c in ref[3]]


def test_the_split_starts_at_cpu_split_points(monkeypatch):
    """``Solver.row_blocks``: one row block a core from ``cpu_split_points`` points of the box on (None:
    CPU_SPLIT_POINTS), one block below it; on a machine of one core, or one launch, one block always."""
    monkeypatch.setattr(solver_module.os, "cpu_count", lambda: 2)
    s = Solver(paper_case("sphere", "free", cells_per_h=24, t_end=0.5, device="cpu"))
    split = solver_module.CPU_SPLIT_POINTS
    assert s.cpu_split_points is None and s.grid.ny > 22
    assert len(s.row_blocks(20, split // 20)) == 2 and len(s.row_blocks(20, split // 20 - 1)) == 1
    s.cpu_split_points = 0
    assert s.row_blocks(20, 10) == [(2, 11), (11, 20)]
    monkeypatch.setattr(solver_module.os, "cpu_count", lambda: 1)
    assert len(Solver(s.problem).row_blocks(20, split // 20)) == 1


def test_interior_rows_shorter_beside_the_chain_at_the_higher_priority(monkeypatch):
    """Below PRIORITY_ROWS_BELOW grid points on CUDA, beside the step's chain at the higher priority, a thread of
    the interior marches at most PRIORITY_ROWS[precision] rows (``priority_rows_for``; 0: no limit elsewhere);
    ``interior_rows`` takes that as its ``most``, and the solver's launch passes it on: a CPU solver whose
    ``priority_rows_for`` is told it runs on CUDA (the march, not the CPU's rows) launches the short rows with
    the chain at the higher priority and its own without."""
    from warpplate.solver import (INTERIOR_ROWS_CPU, PRIORITY_FROM, PRIORITY_ROWS, PRIORITY_ROWS_BELOW,
                                  interior_rows, priority_rows_for)

    for precision, rows in PRIORITY_ROWS.items():
        assert PRIORITY_FROM[precision] < PRIORITY_ROWS_BELOW
        assert priority_rows_for(True, PRIORITY_FROM[precision], precision, True) == rows
        assert priority_rows_for(True, PRIORITY_ROWS_BELOW - 1, precision, True) == rows
        assert priority_rows_for(True, PRIORITY_ROWS_BELOW, precision, True) == 0
        assert priority_rows_for(True, PRIORITY_FROM[precision], precision, False) == 0
        assert priority_rows_for(False, PRIORITY_FROM[precision], precision, True) == 0
    assert interior_rows(False, 1996, 3998, False, True, 3) == 3  # 1.6e7 points, two columns: 8 -> 3
    assert interior_rows(False, 1996, 7996, False, False, 8) == 8  # one column: 16 -> 8
    assert interior_rows(False, 1996, 7996, True, False, 8) == 8  # (long rows too)
    assert interior_rows(False, 46, 196, most=3) == 1  # a small launch keeps its fewer rows
    assert interior_rows(False, 1996, 3998, False, True) == 8 and interior_rows(True, 1996, 3998, most=3) == 3

    real = solver_module.priority_rows_for
    monkeypatch.setattr(solver_module, "priority_rows_for", lambda cuda, points, precision, priority:
                        real(True, points, precision, priority))
    monkeypatch.setattr(solver_module, "PRIORITY_ROWS_BELOW", 10**9)
    monkeypatch.setattr(solver_module, "PRIORITY_ROWS", {"float32": 5, "float64": 5})  # (neither the CPU's 8)
    used = {}
    for priority in (True, False):
        s = Solver(paper_case("sphere", "free", cells_per_h=16, t_end=0.2, device="cpu"))
        s.interior_by_rows, s.search_priority, s.cpu_split_points = False, priority, 10**9
        s.step()
        used[priority] = s.interior_rows_used
    assert used == {True: 5, False: INTERIOR_ROWS_CPU}
