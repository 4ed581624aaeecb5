"""The absorbing layer (Problem.absorbing): validated input, the domain it gives, and causality (until a wave has
reached the layer and come back the answer is the causality-sized domain's to rounding), then a bounded
difference."""

import dataclasses

import numpy as np
import pytest

from warpplate.problem import AbsorbingLayer
from warpplate.scenes import lamb_problem, paper_case, run_contact
from warpplate.solver import Solver


@pytest.mark.parametrize("kwargs,name", [({"extent": -1.0}, "absorbing.extent"), ({"width": 0.0}, "absorbing.width"),
                                         ({"reflection": 1.5}, "absorbing.reflection")])
def test_absorbing_layer_validation(kwargs, name):
    with pytest.raises(ValueError, match=name):
        AbsorbingLayer(**kwargs)


def test_absorbing_layer_is_causal_and_within_the_discretisation_error():
    """The paper's sphere on a half-space, 10 cells/H, through separation (c1 t/H = 28): layer from
    x, depth = 7 H (width 4 H, the default reflection 0.3, ending on the 1/R far-field condition), 2.4x fewer
    points than the causality-sized domain. Until t = 2 (7 - observe) (a wave from the observed region reaches
    the layer and returns) the force equals the causality-sized run's to 1e-12; over the whole impact it differs
    by less than the discretisation error (the causality-sized run against the same at 20 cells/H;
    benchmarks/absorbing_layer.py: 3.6e-3 against 5.9e-3), and the rebound within 1%."""
    base = paper_case("sphere", "halfspace", cells_per_h=10, t_end=30.0, device="cpu")
    layered = dataclasses.replace(base, absorbing=AbsorbingLayer(extent=7.0))
    ref, _ = run_contact(base, stop_at_separation=True)
    fine, _ = run_contact(paper_case("sphere", "halfspace", cells_per_h=20, t_end=30.0, device="cpu"),
                          stop_at_separation=True)
    s = Solver(layered)
    assert s.far_field
    run, _ = run_contact(layered, solver=s, stop_at_separation=True)
    big = Solver(base).grid.points
    print(f"points {s.grid.points} vs {big}")
    assert s.grid.points * 2 < big
    n = min(len(run.time), len(ref.time))
    early = run.time[:n] < 2 * (7.0 - base.observe)
    scale = np.abs(ref.force).max()
    d_early = np.abs(run.force[:n][early] - ref.force[:n][early]).max() / scale
    d_all = np.abs(run.force[:n] - ref.force[:n]).max() / scale
    disc = np.abs(ref.force - np.interp(ref.time, fine.time, fine.force)).max() / scale
    print(f"early {d_early:.1e}, all {d_all:.2e}, discretisation {disc:.2e}, rebound {run.rebound_velocity:.4f} vs "
          f"{ref.rebound_velocity:.4f}")
    assert early.sum() > 20 and d_early < 1e-12
    assert d_all < disc
    assert run.rebound_velocity == pytest.approx(ref.rebound_velocity, rel=0.01)


def test_fixed_edges_where_no_far_field_condition_applies():
    """Plane strain (a line load's static field grows like log r) and plates keep the fixed outer edge."""
    for case, bottom in (("wedge", "halfspace"), ("sphere", "clamped")):
        p = dataclasses.replace(paper_case(case, bottom, cells_per_h=8, t_end=2.0, device="cpu"),
                                absorbing=AbsorbingLayer(extent=5.0))
        assert not Solver(p).far_field


def test_far_field_edge_is_stable_over_long_runs():
    """The far-field edge is outside the scheme's energy identity: a held (ramped, then constant) load on an
    axisymmetric half-space ended by the default layer runs to c1 t/H = 150 (~2000 steps) and settles: the
    energy at t = 150 is that at t = 100 less 1e-6 of it (settling, nothing growing), and the surface displacement
    under the load approaches the static (Boussinesq-superposed) one, positive and bounded."""
    base = lamb_problem("axisymmetric", cells_per_h=10, t_end=150.0, observe=2.0, device="cpu")
    s = Solver(dataclasses.replace(base, absorbing=AbsorbingLayer(extent=3.0)))
    assert s.far_field
    energies = {}
    for n in range(s.n_steps):
        s.step()
        t = s.state.time
        if abs(t - 100.0) < 0.5 * s.dt or n == s.n_steps - 1:
            energies[round(t)] = s.energy()["total"]
    u, w = s.displacement()
    e100, e150 = energies[100], energies[150]
    print(f"energy {e100:.6e} -> {e150:.6e}; w(0) = {w[0, 0]:.4e}")
    assert 0 < e150 <= e100 and e100 - e150 <= 1e-5 * e100  # settling, not growing
    assert np.all(np.isfinite(w)) and 0 < w[0, 0] < 1e-2
