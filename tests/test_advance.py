"""``Solver.advance``: many steps in graphs of several steps take the same steps as ``step()`` one at a time."""

import numpy as np
import pytest

from warpplate.scenes import paper_case
from warpplate.solver import GRAPH_STEPS, LOG_ROWS, Solver


def _history(s):
    return np.array([(h.force, h.contact_nodes, h.max_sigma_xx, h.trials) for h in s.contact.history])


@pytest.mark.parametrize("case,bottom", [("sphere", "free"), ("cone", "clamped")])
def test_advance_equals_single_steps(case, bottom, monkeypatch):
    """Bit for bit, over the active region's growing boxes (each graph within one box), more steps than the
    device log holds (the reads between), and to the end of a tabulated history (the cone's prescribed punch)."""
    import warpplate.solver as solver_module

    monkeypatch.setattr(solver_module, "ACTIVE_MIN_POINTS", 0)
    problem = paper_case(case, bottom, cells_per_h=24, t_end=10.0, device="cpu")
    one, many = Solver(problem), Solver(problem)
    many.steps_per_graph = GRAPH_STEPS  # (the CPU's auto is one step a graph)
    assert one.n_steps > LOG_ROWS
    for _ in range(one.n_steps):
        one.step()
    many.advance(many.n_steps)
    assert many.state.step == one.state.step == one.n_steps
    sizes = {key[-1] for key in many._graphs}
    assert max(sizes) == GRAPH_STEPS[0] and len({key[0] for key in many._graphs}) > 1  # (batches, several boxes)
    np.testing.assert_array_equal(_history(many), _history(one))
    for a, b in zip(many.displacement(), one.displacement()):
        np.testing.assert_array_equal(a, b)
    if case == "cone":  # a prescribed history ends at t_end, as for step()
        with pytest.raises(ValueError, match="out of range"):
            many.advance(1)


def test_simulation_fires_writers_at_their_steps():
    """The run takes its steps in batches between the writers' steps, and each writer still sees its steps."""
    from warpplate.simulation import FaceMonitor, Simulation

    problem = paper_case("sphere", "clamped", cells_per_h=12, t_end=2.0, device="cpu")
    s = Solver(problem)
    faces = FaceMonitor(keep_every=37)
    summary = Simulation(s, [faces], check_every=1000).run()
    assert summary.steps == s.n_steps
    assert faces.kept_steps == [n for n in range(1, s.n_steps + 1) if n % 37 == 0]
    assert len(s.contact.history) == s.n_steps


def _cuda_available() -> bool:
    import warp as wp

    return wp.is_cuda_available()


@pytest.mark.parametrize("device", ["cpu", pytest.param("cuda", marks=pytest.mark.skipif(
    not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)"))])
@pytest.mark.parametrize("stop", ["separation", "error"])
def test_a_stop_inside_a_graph_skips_its_later_steps(stop, device):
    """A device stop (the requested stop at separation; a contact beyond observe, an error) inside a graph of
    several steps: the graph's later steps do nothing (``kernels.control``'s go slots), so the run ends at the
    same step, with the same field and history, as one step a call."""
    import dataclasses

    from warpplate.contact import ContactNotResolved

    problem = paper_case("sphere", "clamped", cells_per_h=10, t_end=40.0, device=device)
    if stop == "error":
        problem = dataclasses.replace(problem, observe=0.4)
    runs = []
    for batched in (False, True):
        s = Solver(problem)
        s.steps_per_graph = GRAPH_STEPS if batched else "auto"
        s.contact.stop_at_separation()
        error = None
        try:
            if batched:
                s.advance(s.n_steps)
            else:
                while s.state.step < s.n_steps and not s.stopped:
                    s.step()
        except ContactNotResolved as err:
            error = str(err)
        s.sync() if error is None else None
        runs.append((s, error))
    (one, e1), *batched = runs
    assert one.stopped and (e1 is not None) == (stop == "error")
    assert 0 < one.state.step < one.n_steps and one.state.step % GRAPH_STEPS[0] != 0  # (inside a graph of 32)
    for many, e2 in batched:
        assert many.stopped and e2 == e1
        assert max(key[-1] for key in many._graphs) == GRAPH_STEPS[0]
        assert many.state.step == one.state.step and int(many._ctl.numpy()[many._k_ctl.STEP]) == one.state.step
        np.testing.assert_array_equal(_history(many), _history(one))
        for a, b in zip(many.displacement(), one.displacement()):
            np.testing.assert_array_equal(a, b)


def test_graph_sizes_follow_the_steps_a_box_serves(monkeypatch):
    """``steps_per_graph = "auto"``: a size of GRAPH_STEPS only where the box serves GRAPH_AMORTIZE_CPU (CPU) or
    GRAPH_AMORTIZE_CUDA (CUDA) times as many more steps, else one step a graph. ``_box_end`` is the first level
    whose active region is larger (found by bisection), checked against a walk over every step."""
    import warpplate.solver as solver_module
    from warpplate.solver import GRAPH_AMORTIZE_CPU, GRAPH_AMORTIZE_CUDA, graph_steps_for

    smallest = min(GRAPH_STEPS)
    for cuda, amortize in ((False, GRAPH_AMORTIZE_CPU), (True, GRAPH_AMORTIZE_CUDA)):
        assert graph_steps_for(cuda, 10**9) == GRAPH_STEPS
        assert graph_steps_for(cuda, amortize * smallest - 1) == (1,)
        assert graph_steps_for(cuda, amortize * smallest) == (smallest,)
        assert graph_steps_for(cuda, amortize * max(GRAPH_STEPS) - 1) == tuple(g for g in GRAPH_STEPS
                                                                              if g < max(GRAPH_STEPS))
        assert graph_steps_for(cuda, 0) == (1,)

    monkeypatch.setattr(solver_module, "ACTIVE_MIN_POINTS", 0)
    s = Solver(paper_case("sphere", "free", cells_per_h=24, t_end=10.0, device="cpu"))
    regions = [s.active_region(n) for n in range(s.n_steps + 1)]
    assert len(set(regions)) > 2
    for n in sorted({regions.index(r) for r in set(regions)}):  # each box from the level it is first used
        s.state.step = n
        box = regions[n]
        end = next((m for m in range(n, s.n_steps) if regions[m] != box), s.n_steps)
        assert s._box_end(box) == end
    s.state.step = 0
    s.advance(s.n_steps)
    for key in s._graphs:  # each box's graphs as its steps left when it was first used allow
        box, k = key[0], key[-1]
        assert k == 1 or k in graph_steps_for(False, s._box_end(box) - regions.index(box))
