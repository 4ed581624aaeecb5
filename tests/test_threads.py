"""The CPU row-block split of the interior update (one block per core from parallel threads) gives bitwise the
same result as one launch: each node reads level n around it and writes only its own level n+1."""

import numpy as np

import warpplate.solver as solver_module
from warpplate.scenes import paper_case
from warpplate.solver import Solver


def _run(monkeypatch, cores: int, split_points: int):
    monkeypatch.setattr(solver_module.os, "cpu_count", lambda: cores)
    monkeypatch.setattr(solver_module, "CPU_SPLIT_POINTS", split_points)
    s = Solver(paper_case("sphere", "free", cells_per_h=24, t_end=0.5, device="cpu"))
    for _ in range(s.n_steps):
        s.step()
    return len(s._row_blocks), s.displacement(), [c.force for c in s.contact.history]


def test_row_blocks_are_bitwise_equal_to_one_launch(monkeypatch):
    blocks1, (u1, w1), f1 = _run(monkeypatch, 1, 0)
    blocks3, (u3, w3), f3 = _run(monkeypatch, 3, 0)
    assert blocks1 == 1 and blocks3 == 3
    assert np.array_equal(u1, u3) and np.array_equal(w1, w3) and f1 == f3


def test_a_failed_graph_capture_falls_back_to_eager_launches(monkeypatch):
    """If the device cannot capture the step (a driver without conditional nodes, a capture error), the solver
    warns once and runs the same launches eagerly: the same history bit for bit."""
    import pytest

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
    R = 1 ... 16 by grid size, the CPU 8): every R gives the same step bit for bit, including R that do not
    divide the rows and R = 1 (no reuse of the neighbourhood)."""
    runs = []
    for rows in (1, 3, 8, 16):
        monkeypatch.setattr(solver_module, "INTERIOR_ROWS_CPU", rows)
        runs.append(_run(monkeypatch, 1, 0))
    for blocks, (u, w), f in runs[1:]:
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
