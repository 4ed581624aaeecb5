"""The stability limit of the leapfrog: Solver.dt_limit is the von Neumann limit h / sqrt(1 + k2) in plane strain
and at most that axisymmetric (the spectral estimate of the scheme's own operator); the scheme is stable at
the limit and unstable 0.5% .. 3% above it, so the stated limit is sharp.
"""

import dataclasses
import math

import numpy as np
import pytest

from warpplate.grid import Grid
from warpplate.problem import Material, Numerics, Plate, Problem
from warpplate.solver import Solver, spectral_time_step, stable_time_step

CELLS, NX = 12, 25  # the grids of test_energy: the spectral limit is computed once per configuration


def problem(geometry, bottom, dt=None, t_end=1.0):
    return Problem(material=Material(poisson=0.25), plate=Plate(bottom=bottom), geometry=geometry, t_end=t_end,
                   observe=1.0, numerics=Numerics(cells_per_h=CELLS, cfl=1.0, dt=dt, device="cpu"))


def grid(p):
    return dataclasses.replace(Grid.for_problem(p), nx=NX)


@pytest.mark.parametrize("bottom", ["free", "clamped", "halfspace"])
@pytest.mark.parametrize("geometry", ["plane", "axisymmetric"])
def test_dt_limit_matches_von_neumann(geometry, bottom):
    """dt_limit = min(von Neumann, spectral). Plane strain: equal to stable_time_step(h, k2) = h / sqrt(1 + k2)
    within the spectral estimate's 1% margin on lambda_max (0.5% on dt): the Lanczos Ritz value of a plate
    reaches 4 (1 + k2) / h^2, the interior bound, so the ratio is ~0.996. Axisymmetric: at most the von Neumann
    limit; measured ~0.970 (the axis mode lies 5% above the interior bound at nu = 1/4)."""
    p = problem(geometry, bottom)
    g = grid(p) if bottom != "halfspace" else Grid.for_problem(p)
    s = Solver(p, g)
    vn = stable_time_step(g.h, p.material.k2)
    assert vn == pytest.approx(g.h / math.sqrt(1.0 + 1.0 / 3.0), rel=1e-15)
    assert s.dt_limit == min(vn, spectral_time_step(p, g))
    ratio = s.dt_limit / vn
    print(f"{geometry}-{bottom}: dt_limit / von Neumann = {ratio:.5f}")
    if geometry == "plane":
        assert 1.0 / math.sqrt(1.01) - 1e-9 <= ratio <= 1.0
    else:
        assert 0.9 <= ratio <= 1.0


def _mass_norm(s):
    m = s.node_mass()
    u, w = s.displacement()
    return math.sqrt(float(np.sum(m * (u * u + w * w))))


def _max_abs(s):
    u, w = s.displacement()
    return max(np.abs(u).max(), np.abs(w).max())


@pytest.mark.parametrize("bottom", ["free", "clamped"])
@pytest.mark.parametrize("geometry", ["plane", "axisymmetric"])
def test_stable_at_the_limit_unstable_above(geometry, bottom):
    """Random initial displacements (i.i.d. normal at every node: all modes, the highest included) on a 25 x 13
    plate at 12 cells/H.

    (1) At dt = dt_limit exactly (Numerics(dt=dt_limit), accepted: the refusal is strict, dt > limit), 250
        steps: the discrete energy is conserved to 1e-10 relative (measured 8.5e-15 .. 2.8e-14) and the field
        stays bounded: the mass-weighted norm within 3x its start (measured <= 1.19x), the max norm within 50x
        (measured 6x axisymmetric: the axis node has a tiny mass pi h^2/4, so the energy allows large values
        there, up to ~17x in a 1500-step run; 1.2 .. 2x plane).
    (2) Forced 3% above dt_limit (bypassing the refusal on purpose), 60 steps: the max norm grows by > 1e6
        (measured 1.4e10 .. 2.5e11): the highest mode's amplification |z| ~ 1.6 per step. The stated limit is thus
        sharp to 3%. (Measured also: at 1.005 x dt_limit the max norm grows ~100x in 100 steps; at 1.01 x ~1e8.)
    """
    base = problem(geometry, bottom)
    g = grid(base)
    limit = Solver(base, g).dt_limit
    s = Solver(problem(geometry, bottom, dt=limit, t_end=250 * limit), g)
    assert s.dt == limit and s.n_steps == 250
    rng = np.random.default_rng(2024)
    s.set_initial(rng.standard_normal(g.shape), rng.standard_normal(g.shape))
    s.step()  # the reference after the first step (set_initial does not equilibrate the massless faces)
    e_ref, n_ref, m_ref = s.energy()["total"], _mass_norm(s), _max_abs(s)
    drift = grow_n = grow_m = 0.0
    for n in range(1, s.n_steps):
        s.step()
        if n % 5 == 0:
            drift = max(drift, abs(s.energy()["total"] / e_ref - 1.0))
            grow_n, grow_m = max(grow_n, _mass_norm(s) / n_ref), max(grow_m, _max_abs(s) / m_ref)
    print(f"{geometry}-{bottom}: at the limit drift {drift:.1e}, norm x{grow_n:.2f}, max x{grow_m:.1f}", end="; ")
    assert drift < 1e-10
    assert grow_n < 3.0 and grow_m < 50.0

    # above the limit: overwrite the step after construction, bypassing the ValueError on purpose
    s.set_initial(rng.standard_normal(g.shape), rng.standard_normal(g.shape))
    s.dt = 1.03 * limit
    s._dt2 = s.dtype(s.dt**2)
    start = _max_abs(s)
    for _ in range(60):
        s.step()
    growth = _max_abs(s) / start
    print(f"3% above: growth {growth:.1e}")
    assert np.isfinite(growth) and growth > 1e6


@pytest.mark.parametrize("geometry", ["plane", "axisymmetric"])
def test_requested_dt_above_limit_is_refused(geometry):
    """Numerics(dt = 1.01 x dt_limit) is refused by the Solver with a ValueError naming dt and the limit; dt =
    dt_limit itself is accepted."""
    g = grid(problem(geometry, "clamped"))
    limit = Solver(problem(geometry, "clamped"), g).dt_limit
    with pytest.raises(ValueError, match=r"^dt = .* is out of range: allowed 0 < dt <= "):
        Solver(problem(geometry, "clamped", dt=1.01 * limit), g)
    assert Solver(problem(geometry, "clamped", dt=limit), g).dt == limit
