"""Quick checks of the hard cases of issue 6 (docs/stability.md has the full sweeps, from
benchmarks/hard_cases.py, whose helpers these tests use). CPU, float64 unless stated. Tolerances are set from
the measurements quoted in each docstring (2 shared CPU cores).
"""

import math

import numpy as np
import pytest

from warpplate.problem import Drive, Indenter, Material, Numerics, Plate, Problem
from warpplate.scenes import lamb_problem, paper_case, run_contact, run_lamb
from warpplate.solver import BoundaryNotConverged, face_relaxation

from benchmarks import hard_cases as hc


def test_nearly_incompressible_plate_conserves_energy():
    """nu = 0.49 ((c2/c1)^2 = 0.0196), free plate, plane strain, 12 cells/H, 2 H wide, from the smooth pulse of
    test_energy, 135 steps to c1 t/H = 10. Measured over 811 steps (t = 60, benchmarks/hard_cases.py --case
    incompressible): energy drift 8.3e-12, face sweeps 70.7 mean / 74 max per step (19-20 at nu = 1/4, 34-38 at
    nu = 0.45, 217-228 at nu = 0.499). Here: drift < 1e-10; sweeps max within 60 .. 90 (a wrong relaxation
    factor, e.g. omega = 1, needs several times more; a much smaller count would mean the solve stopped early)."""
    s = hc.plate("plane", "free", nu=0.49, cells=12, t_end=10.0, nx=25, max_sweeps=500)
    assert s.omega == pytest.approx(face_relaxation(Material(poisson=0.49).k2)) and 1.6 < s.omega < 1.7
    s.set_initial(*hc.gaussian_pulse(s.grid))
    r = hc.free_run(s)
    print(f"drift {r['drift']:.2e}, sweeps mean {r['sweeps_mean']:.1f} max {r['sweeps_max']}")
    assert r["drift"] < 1e-10
    assert 60 <= r["sweeps_max"] <= 90


@pytest.mark.parametrize("nu", [0.49, 0.499])
def test_nearly_incompressible_plate_direct_face_solve(nu):
    """The same plate with the faces solved directly (the default): no sweeps, and the energy conserved to
    rounding, since the solve is exact (measured over 135 steps: drift 1.3e-15 at nu = 0.49, 1.1e-15 at 0.499;
    the sweeps leave 8.3e-12 at 0.49, their 1e-12 tolerance). Drift < 1e-13."""
    s = hc.plate("plane", "free", nu=nu, cells=12, t_end=10.0, nx=25)
    s.set_initial(*hc.gaussian_pulse(s.grid))
    r = hc.free_run(s)
    print(f"nu {nu}: drift {r['drift']:.2e}")
    assert r["sweeps_max"] == 0 and r["drift"] < 1e-13 and r["steps"] > 100


def test_nu_0499_needs_more_than_200_sweeps_but_fits_the_default():
    """nu = 0.499 ((c2/c1)^2 = 0.002): the face solve needs 217-228 sweeps per step (measured over 805 steps,
    free and clamped, plane strain, 12 cells/H): within the default boundary_max_sweeps = 500, and a limit of 150
    raises BoundaryNotConverged (never a silent stop). 10 steps each."""
    s = hc.plate("plane", "free", nu=0.499, cells=12, t_end=1.0, nx=25, face_solve="sweeps")
    s.set_initial(*hc.gaussian_pulse(s.grid))
    worst = 0
    for _ in range(10):
        s.step()
        worst = max(worst, s.last_sweeps)
    print(f"sweeps max {worst}")
    assert 180 <= worst <= 500
    tight = hc.plate("plane", "free", nu=0.499, cells=12, t_end=1.0, nx=25, max_sweeps=150)
    tight.set_initial(*hc.gaussian_pulse(tight.grid))
    with pytest.raises(BoundaryNotConverged, match="boundary_max_sweeps = 150"):
        for _ in range(10):
            tight.step()


@pytest.mark.parametrize("nu,cells,measured,tol", [(0.45, 20, 2.812e-2, 3.5e-2), (0.49, 40, 3.967e-2, 5e-2)])
def test_lamb_nearly_incompressible(nu, cells, measured, tol):
    """Lamb's problem (plane strain, strip load a = 0.5 H, rise 0.5 H/c1, to c1 t/H = 2) at nu = 0.45 and 0.49
    against the exact solution. Measured (benchmarks/hard_cases.py --case lamb --cells 20 40): nu = 0.45:
    2.812e-2 (20 cells/H), 8.93e-3 (40); nu = 0.49: 1.072e-1 (20), 3.967e-2 (40); nu = 1/4: 1.07e-2, 3.1e-3.
    Tolerance ~1.25x the measurement (the value at half the resolution is 3x larger, so a loss of resolution
    fails)."""
    cmp, _ = run_lamb(lamb_problem("plane", poisson=nu, cells_per_h=cells, device="cpu"))
    print(f"nu {nu} cells {cells}: error {cmp.error():.3e}")
    assert cmp.error() < tol


def test_long_run_near_the_axis_is_bounded():
    """Axisymmetric clamped plate, 8 cells/H, 2 H wide, from a small random disturbance (1e-6, times
    exp(-r^2 / (2 (0.15 H)^2)): concentrated at the axis) to c1 t/H = 100 (1042 steps). Measured: energy drift
    2.1e-14, max|u| at most 1.30x its start, 0.64x at the end, fitted growth rate of log max|u| -3.2e-3 per
    H/c1 over the second half (noise: |rate| < 5e-3 in every long run measured). Tolerances: drift < 1e-11,
    max|u| < 3x start, |rate| < 0.02 (a growth by e per 50 H/c1 would fail)."""
    s = hc.plate("axisymmetric", "clamped", nu=0.25, cells=8, t_end=100.0, nx=17)
    rng = np.random.default_rng(6)
    env = np.exp(-(s.grid.x[None, :] ** 2) / (2 * 0.15**2))
    s.set_initial(1e-6 * rng.standard_normal(s.grid.shape) * env, 1e-6 * rng.standard_normal(s.grid.shape) * env)
    a0 = hc.max_abs(s)
    r = hc.free_run(s)
    rate = hc.growth_rate(r["times"], r["amps"])
    print(f"drift {r['drift']:.2e}, max {r['amps'].max() / a0:.2f}x, rate {rate:+.1e}")
    assert s.state.time == pytest.approx(100.0)
    assert r["drift"] < 1e-11
    assert r["amps"].max() < 3 * a0
    assert abs(rate) < 0.02


def test_time_step_limit_is_sharp_at_nu_049():
    """Axisymmetric clamped plate, nu = 0.49, 12 cells/H, 25 x 13 nodes, i.i.d. random initial data. dt_limit is
    about 0.994 of the von Neumann limit h / sqrt(1 + k2) (0.970 at nu = 1/4). Measured over 400 steps: growth of
    max|u| 10x at dt_limit (the axis node's small mass), 2.6e12 at 1.005 dt_limit. Here 150 steps: at the
    limit < 100x; 1.01 above (forced after construction, bypassing the refusal) > 1e4."""
    s = hc.plate("axisymmetric", "clamped", nu=0.49, cells=12, t_end=1.0, nx=25)
    limit = s.dt_limit
    ratio = limit / (s.grid.h / math.sqrt(1 + Material(poisson=0.49).k2))
    assert 0.99 < ratio <= 1.0
    growth = {}
    for f in (1.0, 1.01):
        rng = np.random.default_rng(2024)
        s.set_initial(rng.standard_normal(s.grid.shape), rng.standard_normal(s.grid.shape))
        s.dt = f * limit
        s._dt2 = s.dtype(s.dt**2)
        a0 = hc.max_abs(s)
        for _ in range(150):
            s.step()
        growth[f] = hc.max_abs(s) / a0
    print(growth)
    assert growth[1.0] < 100
    assert not np.isfinite(growth[1.01]) or growth[1.01] > 1e4


def test_sphere_impact_through_separation_clamped():
    """The paper's sphere (paraboloid R0 = 5 H, m = R0^3, V/c1 = 0.05, nu = 1/4) on a clamped plate at
    10 cells/H, stop_at_separation. Measured (benchmarks/hard_cases.py --case impact --cells 10): separation at
    c1 t/H = 17.752 (233 steps), rebound -0.9982 V, max |F| 1.473 at t = 8.69, max S = 1.55, largest tensile
    sigma_rr 4.01e-2 at r = 1.70, t = 8.99, max |(E_plate + m v^2/2) / (m V^2/2) - 1| = 1.3e-4, trials <= 2,
    no chatter, no tension in an accepted contact. Tolerances: duration 1%, rebound within 0.99 .. 1.0 V,
    energy 5e-4, max |F| 1%, tension 2%."""
    p = paper_case("sphere", "clamped", cells_per_h=10, t_end=40.0, device="cpu")
    run, _, total, _ = hc.impact(p)
    m, V = p.drive.mass, p.drive.velocity
    gone = np.nonzero(run.outcome == "separated")[0]
    assert gone.size == 1 and gone[0] == len(run.time) - 1
    assert run.time[gone[0]] == pytest.approx(17.752, rel=0.01)
    assert -0.9999 < run.rebound_velocity / V < -0.99
    assert np.abs(total / (0.5 * m * V * V) - 1).max() < 5e-4
    assert -run.force.min() == pytest.approx(1.473, rel=0.01)
    assert run.max_tension[0] == pytest.approx(4.014e-2, rel=0.02)
    assert set(run.outcome[:-1]) == {"converged"} and run.trials.max() <= 3
    assert np.all(run.tension[:-1] <= 0.0)


def test_fast_impact_v03_converges_every_step():
    """The paper's sphere hitting a half-space at V/c1 = 0.3 (the intersection edge sqrt(2 R0 V t) is faster
    than c1 until t = R0 V / 2 = 0.75), 10 cells/H to c1 t/H = 1.5 (20 steps). Measured: every step converged,
    trials max 2 (mean 1.70), no chatter, no tension, energy error 1.1e-3 (4.8e-4 at 20 cells/H: it halves with
    h), max |F| 3.765 (3.754 at 20 cells/H). Tolerances: trials <= 3, energy 2e-3, max |F| 2% of 3.76."""
    base = paper_case("sphere", "halfspace", cells_per_h=10, t_end=1.5, device="cpu")
    import dataclasses

    V = 0.3
    p = dataclasses.replace(base, drive=Drive(velocity=V, mass=base.drive.mass),
                            observe=1.3 * math.sqrt(2 * 5.0 * V * 1.5))
    run, _, total, _ = hc.impact(p, stop_at_separation=False)
    assert set(run.outcome) == {"converged"} and run.trials.max() <= 3
    assert np.all(run.tension <= 0.0)
    assert np.abs(total / (0.5 * p.drive.mass * V * V) - 1).max() < 2e-3
    assert -run.force.min() == pytest.approx(3.76, rel=0.02)


def test_thin_free_plate_releases_tensile_contact_nodes_and_counts_them():
    """Waves and bending pull a thin free plate (H/R0 = 0.02: paraboloid R0 = 50 H, m = 40, V = 0.05 c1, 10
    cells/H, to c1 t/H = 12) away from the middle of the sphere: contact nodes go into tension, which no move of
    the edge can cure. The iteration releases them (the plate may leave the indenter anywhere) so the accepted
    contact never carries tension, the contact becomes a ring, and every release is counted in the history and
    the CSV (``released``). Measured: 157 steps, 103 with releases, 2914 nodes released in all, 62 ring steps
    (innermost contact node up to r = 4.4 H), trials <= 4, no chatter, max tension 0."""
    p = Problem(material=Material(poisson=0.25), plate=Plate(bottom="free"), geometry="axisymmetric", t_end=12.0,
                observe=8.0, indenter=Indenter("paraboloid", radius=50.0), drive=Drive(velocity=0.05, mass=40.0),
                numerics=Numerics(cells_per_h=10, device="cpu"))
    run, _ = run_contact(p)
    ring = (run.inner_radius > 0) | (run.zones > 1)
    assert (run.released > 0).sum() > 50 and ring.sum() > 30
    assert run.tension.max() <= 0.0 and "chatter" not in set(run.outcome)
    assert run.trials.max() <= 6
