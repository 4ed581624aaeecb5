"""Updating only the active region (from rest: x <= source extent + c1 t + margin, depth <= c1 t + margin) gives
the answer of the full update to rounding: outside it the displacement is exactly zero in the full update too, up
to the scheme's exponentially small signal ahead of c1 t, which ACTIVE_MARGIN_CELLS = 24 cells keep below 1e-12 (measured 1e-13)."""

import numpy as np
import pytest

from warpplate.problem import Material, Numerics, Plate, PressureLoad, Problem
from warpplate.scenes import paper_case
from warpplate.solver import Solver


def _both(problem, monkeypatch):
    import warpplate.solver as solver_module

    monkeypatch.setattr(solver_module, "ACTIVE_MIN_POINTS", 0)  # small grids exercise it too
    out = []
    for active in (True, False):
        s = Solver(problem)
        s.use_active_region = active
        sizes = set()
        for _ in range(s.n_steps):
            sizes.add(s.active_region(s.state.step))
            s.step()
        out.append((s, sizes))
    return out


@pytest.mark.parametrize("case,bottom", [("cone", "halfspace"), ("sphere", "free")])
def test_active_region_equals_full_update_in_contact(case, bottom, monkeypatch):
    problem = paper_case(case, bottom, cells_per_h=48, t_end=2.0, device="cpu")
    (a, sizes), (f, _) = _both(problem, monkeypatch)
    fa = np.array([c.force for c in a.contact.history])
    ff = np.array([c.force for c in f.contact.history])
    ua, wa = a.displacement()
    uf, wf = f.displacement()
    dF = np.abs(fa - ff).max() / np.abs(ff).max()
    dw = max(np.abs(ua - uf).max(), np.abs(wa - wf).max()) / np.abs(wf).max()
    print(f"{case} {bottom}: {len(sizes)} region sizes, first {min(sizes)} of {a.grid.shape}; "
          f"force {dF:.1e}, field {dw:.1e}")
    assert len(sizes) > 2 and min(sizes)[1] < a.grid.nx  # the region did grow
    assert dF < 1e-12 and dw < 1e-12


def test_active_region_equals_full_update_under_a_load(monkeypatch):
    problem = Problem(material=Material(poisson=0.25), plate=Plate(bottom="halfspace"), geometry="plane", t_end=3.0,
                      observe=1.0, load=PressureLoad(half_width=0.25, rise_time=0.25, amplitude=1e-3),
                      numerics=Numerics(cells_per_h=20, device="cpu"))
    (a, sizes), (f, _) = _both(problem, monkeypatch)
    ua, wa = a.displacement()
    uf, wf = f.displacement()
    dw = max(np.abs(ua - uf).max(), np.abs(wa - wf).max()) / np.abs(wf).max()
    print(f"load: {len(sizes)} region sizes; field {dw:.1e}")
    assert len(sizes) > 2 and dw < 1e-12
