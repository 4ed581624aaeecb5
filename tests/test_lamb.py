"""Lamb's problem: the solver against the exact half-space solution, and its convergence order.

The reference is independent of the solver: the Cagniard-de Hoop solution for a suddenly applied normal load
on a half-space (Lamb 1904 for the line load; Pekeris 1955 / Abel inversion for the point load), integrated
over the smooth load profile and the C3 ramp (``warpplate.analytic``). Surface displacement w(x, 0, t) at
receivers 0 <= x <= 2 H, times 0.1 <= c1 t/H <= 2, nu = 1/4, load half-width 0.5 H, rise time 0.5 H/c1.

Measured (float64, CPU), max |w - w_exact| / max |w_exact|:
    plane strain   20: 1.07e-2   40: 3.12e-3   80: 8.4e-4    orders 1.78, 1.90
    axisymmetric   20: 2.96e-2   40: 8.45e-3   80: 1.97e-3   orders 1.81, 2.10
The same figures hold with the Rayleigh-arrival window |t - x/c_R| < 0.3 left out (the largest error sits
under the load, at x = 0, near the end of the rise). The tolerances are the measured errors plus 25%.
"""

import math

import numpy as np
import pytest

from warpplate.scenes import lamb_problem, run_lamb

MEASURED = {
    "plane": {20: 1.07e-2, 40: 3.12e-3, 80: 8.4e-4},
    "axisymmetric": {20: 2.96e-2, 40: 8.45e-3, 80: 1.97e-3},
}


@pytest.fixture(scope="module", params=["plane", "axisymmetric"])
def lamb_runs(request):
    geometry = request.param
    runs = {}
    for cells in (20, 40, 80):
        cmp, summary = run_lamb(lamb_problem(geometry, cells_per_h=cells, device="cpu"))
        runs[cells] = (cmp, summary)
    return geometry, runs


def test_error_against_exact_solution(lamb_runs):
    geometry, runs = lamb_runs
    for cells, (cmp, _) in runs.items():
        assert cmp.error() <= 1.25 * MEASURED[geometry][cells], (geometry, cells, cmp.error())


def test_second_order_convergence(lamb_runs):
    geometry, runs = lamb_runs
    for exclude in (0.0, 0.3):  # everywhere, and away from the Rayleigh-wave arrival
        e = [runs[c][0].error(exclude) for c in (20, 40, 80)]
        orders = [math.log2(e[0] / e[1]), math.log2(e[1] / e[2])]
        assert orders[0] > 1.6 and orders[1] > 1.8, (geometry, exclude, e, orders)
        assert orders[1] < 2.4, (geometry, exclude, orders)  # not suspiciously fast either


def test_causality_of_the_reference_and_the_solver(lamb_runs):
    """Before the P wave from the nearest loaded point arrives, both the exact and the computed displacement
    are (numerically) zero: |w| < 1e-6 max |w| (the scheme's precursor is far smaller; measured < 1e-9)."""
    geometry, runs = lamb_runs
    cmp, _ = runs[40]
    half_width = 0.5
    before = cmp.times[:, None] < (cmp.receivers[None, :] - half_width) - 0.05
    assert before.any()
    scale = np.abs(cmp.exact).max()
    assert np.all(cmp.exact[before] == 0.0)
    assert np.abs(cmp.computed[before]).max() < 1e-6 * scale


def test_run_summary_reports_work(lamb_runs):
    _, runs = lamb_runs
    cmp, summary = runs[20]
    assert summary.steps > 0 and summary.face_solve == "direct" and summary.sweeps_max == 0  # solved directly
    assert any("solved directly" in line for line in summary.lines())
    assert math.isclose(summary.time, 2.0, rel_tol=1e-12)
    assert summary.dt <= summary.dt_limit
