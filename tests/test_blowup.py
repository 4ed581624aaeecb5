"""Failing safely: a blow-up stops the run with a message naming the step, the time and the likely cause, and
what was computed so far stays readable (recording and CSV)."""

import numpy as np
import pytest

from warpplate.output.readback import read_series
from warpplate.output.runner import run_with_outputs
from warpplate.output.table import read_history_csv
from warpplate.scenes import paper_case
from warpplate.simulation import Simulation, SolutionBlewUp
from warpplate.solver import Solver


def _unstable_solver(case="sphere"):
    """The paper's case with the time step forced 10% above the stability limit (bypassing the refusal on
    purpose): it must blow up within a few hundred steps."""
    s = Solver(paper_case(case, "clamped", cells_per_h=10, t_end=20.0, device="cpu"))
    s.dt = 1.10 * s.dt_limit
    s._dt2 = s.dtype(s.dt**2)
    return s


def test_blow_up_is_detected_with_step_time_and_cause():
    s = _unstable_solver()
    with pytest.raises(SolutionBlewUp) as err:
        Simulation(s, check_every=10).run()
    msg = str(err.value)
    assert "at step" in msg and "c1 t/H" in msg and "likely causes: the time step" in msg
    assert "1.100 of the stability limit" in msg


def test_blow_up_keeps_readable_outputs(tmp_path):
    rr = pytest.importorskip("rerun")
    rr.set_strict_mode(True)
    s = _unstable_solver()
    rec, csv = tmp_path / "run.rrd", tmp_path / "run.csv"
    result = run_with_outputs(s.problem, record=rec, csv=csv, solver=s)
    assert result.status == "blew up" and "likely causes" in result.failure
    assert rec.exists() and csv.exists()
    table = read_history_csv(csv)
    assert len(table["t"]) == result.steps > 0
    steps, force = read_series(rec, "contact/force")
    assert len(steps) == result.steps
    np.testing.assert_array_equal(np.asarray(force, dtype=float).ravel(), table["force"])


def test_a_stable_run_passes_the_checks():
    s = Solver(paper_case("sphere", "clamped", cells_per_h=10, t_end=3.0, device="cpu"))
    summary = Simulation(s, check_every=1).run()  # the energy bound is checked at every step
    assert summary.steps == s.n_steps


@pytest.mark.parametrize("level", ["u", "w"])
@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_a_value_that_is_not_finite_anywhere_fails_the_check(level, bad):
    """``Solver.finite`` sees one NaN or infinity at any node of the current level, and the run's check names
    it; the same field without it passes."""
    s = Solver(paper_case("sphere", "clamped", cells_per_h=10, t_end=3.0, device="cpu"))
    for _ in range(5):
        s.step()
    assert s.finite()
    field = getattr(s.state, level)
    values = field.numpy()  # (a view on the CPU)
    j, i = values.shape[0] - 2, values.shape[1] // 3
    values[j, i] = bad
    assert not s.finite()
    with pytest.raises(SolutionBlewUp, match="the displacement is not finite at step 5"):
        Simulation(s)._check(s.state.step)
    values[j, i] = 0.0
    assert s.finite()


def test_the_not_finite_kernel_flags_one_bad_node():
    """``diagnostics.flag_not_finite`` (CUDA's check, run here on the CPU): one NaN or infinity in either field
    sets the flag; finite fields leave it 0."""
    import warp as wp

    from warpplate.kernels import diagnostics

    shape = (7, 11)
    for k in range(2):
        for bad in (np.nan, np.inf, -np.inf, None):
            fields = [np.zeros(shape) for _ in range(2)]
            if bad is not None:
                fields[k][3, 5] = bad
            flag = wp.zeros(1, dtype=wp.int32, device="cpu")
            wp.launch(diagnostics.flag_not_finite, dim=shape, device="cpu",
                      inputs=[*(wp.array(a, dtype=wp.float64, device="cpu") for a in fields), flag])
            assert int(flag.numpy()[0]) == (bad is not None)
