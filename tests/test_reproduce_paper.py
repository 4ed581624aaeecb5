"""CI-size check of benchmarks/reproduce_paper.py: the paper's cone (nu = 1/4, V/c2 = 0.06, tan theta = 0.1) on
a half-space, a clamped and a traction-free plate at 16 and 24 cells/H to c1 t/H = 3.75, through the script's own
functions (the three bottoms of one resolution share one time step, which lands on 1.25, 2.5, 3.75).

Measured (float64, CPU; about 12 s for all six runs):
* causality: the plate forces equal the half-space force bit for bit before c1 t/H = 1.389 (16, free) .. 1.5
  (24, clamped); the first departure above 1e-9 is at 1.48 (16 free) .. 1.66 (24 clamped); the explicit stencil's
  domain of dependence needs 2 (H/h) dt = 1.48 (16) / 1.50 (24) to reach the bottom and come back. Over
  t < 1.5 the largest relative difference is 6.3e-9 (16 free), hence the margin 0.6 (t < 1.4) for 1e-9.
* self-similarity: half-space F/t^2 over every step with 1.25 <= t <= 3.75, (max - min)/|mean| = 3.8% (16) and
  2.0% (24) (the contact grows node by node, so F wiggles at the grid scale); at the three table times only
  2.1% / 0.68%.
* Table I: half-space F(2.5) = -0.08233 (16) / -0.08245 (24): +3.1% / +3.0% from the paper's -0.085 (ours is
  smaller in magnitude); clamped F(3.75) = -0.25866 / -0.25797: -4.7% / -4.4% from -0.247 (ours larger).
* every step of every run: outcome 'converged' (no chatter), at most 2 trials.
"""


import numpy as np
import pytest

from benchmarks import reproduce_paper as rp

CELLS = (16, 24)
T_END = 3.75


@pytest.fixture(scope="module")
def cone_runs():
    return {n: rp.run_bottoms("cone", n, T_END, device="cpu", profile_times=(), log=lambda *a: None)
            for n in CELLS}


@pytest.mark.parametrize("cells", CELLS)
@pytest.mark.parametrize("bottom", ["clamped", "free"])
def test_plate_force_equals_halfspace_before_bottom_echo(cone_runs, cells, bottom):
    """No signal can come back from the bottom (depth H) before c1 t/H = 2: for t < 2 - 0.6 the plate force is
    the half-space force to 1e-9 relative (measured: bit for bit before >= 1.389), and at the paper's first table
    time 1.25 exactly (the paper's Table I gives three different values there)."""
    half, plate = cone_runs[cells]["halfspace"], cone_runs[cells][bottom]
    c = rp.causality(half, plate, margins=(0.6,))
    assert c["max"][0.6] < 1e-9, c
    assert rp.at(plate, 1.25) == rp.at(half, 1.25)
    # ... and the bottom does matter later (so the check is not vacuous)
    assert abs(rp.at(plate, 3.75) - rp.at(half, 3.75)) > 0.2 * abs(rp.at(half, 3.75))


@pytest.mark.parametrize("cells,tol", [(16, 0.05), (24, 0.03)])
def test_halfspace_force_is_self_similar(cone_runs, cells, tol):
    """The half-space cone has no length scale, so F/t^2 is constant: spread over all steps in [1.25, 3.75] below
    5% (16) / 3% (24) (measured 3.8% / 2.0%), and below 2.5% at the table times (measured 2.1% / 0.68%)."""
    run = cone_runs[cells]["halfspace"]
    sel = (run.time >= 1.25 - 1e-9) & (run.time <= T_END + 1e-9)
    q = run.force[sel] / run.time[sel] ** 2
    assert (q.max() - q.min()) / abs(q.mean()) < tol
    qt = np.array([rp.at(run, t) / t**2 for t in (1.25, 2.5, 3.75)])
    assert (qt.max() - qt.min()) / abs(qt.mean()) < 0.025
    s = np.array([rp.at(run, t, "contact_radius") / t for t in (1.25, 2.5, 3.75)])
    assert (s.max() - s.min()) <= 1.0 / (cells * 1.25) + 1e-12  # S/t constant to one node over t = 1.25


@pytest.mark.parametrize("cells", CELLS)
def test_table_i_values(cone_runs, cells):
    """Half-space F(2.5) within 10% of the paper's -0.085 (measured +3.1% / +3.0%) and clamped F(3.75) within
    10% of -0.247 (measured -4.7% / -4.4%)."""
    runs = cone_runs[cells]
    f_half = rp.at(runs["halfspace"], 2.5)
    f_clamped = rp.at(runs["clamped"], 3.75)
    assert abs(f_half - rp.PAPER_TABLE_I["halfspace"][1]) / 0.085 < 0.10
    assert abs(f_clamped - rp.PAPER_TABLE_I["clamped"][2]) / 0.247 < 0.10


@pytest.mark.parametrize("cells", CELLS)
@pytest.mark.parametrize("bottom", rp.BOTTOMS)
def test_contact_conditions_hold_every_step(cone_runs, cells, bottom):
    """Every step ends with both of the paper's contact conditions met (measured: all 'converged')."""
    run = cone_runs[cells][bottom]
    assert len(run.outcome) == len(run.time) > 0
    assert rp.outcome_counts(run) == {"converged": len(run.time)}
    assert np.all(run.force <= 0.0)
