"""Eigenvalues of the full scheme's one-step operator (issue 6, stability): the linear map (x^n, x^{n-1}) ->
(x^{n+1}, x^n) of the interior degrees of freedom, built column by column from Solver.step() (interior update
plus the surface Gauss-Seidel solve to 1e-14, float64) on an 8 x 12 plate, for plane strain and axisymmetric,
clamped and free bottom, nu = 0.25 and 0.49, at dt = the solver's own dt_limit. benchmarks/one_step_eigen.py
builds the operators (and prints the 12 x 10 table of docs/stability.md section 7).

The leapfrog of a symmetric positive definite K (mass M) is stable with all eigenvalues on the unit circle iff
dt^2 lambda_max(M^-1 K) <= 4: so K = M A must be symmetric positive definite and |z| = 1 to rounding.
"""


import numpy as np
import pytest

from benchmarks import one_step_eigen as ose
NX, CELLS = 8, 11  # 8 x 12 nodes: 130 DOFs (deep enough that the axis mode is the highest, axisymmetric)
CASES = [(g, b, nu) for nu in (0.25, 0.49) for g in ("plane", "axisymmetric") for b in ("clamped", "free")]
_CACHE = {}


def analysed(geometry, bottom, nu):
    """(operator, analysis) of a case, built once per session. The solver that reports dt_limit runs its power
    iteration with a face tolerance of 1e-8 (the same limit as the default 1e-12 to 1e-14 relative, 2x faster at
    nu = 0.49); the operator itself is built at 1e-14."""
    key = (geometry, bottom, nu)
    if key not in _CACHE:
        op = ose.build_operator(geometry, bottom, nu, nx=NX, cells=CELLS, limit_tol=1e-8)
        _CACHE[key] = op, ose.analyse(op, factors=(1.0, 1.01))
    return _CACHE[key]


@pytest.mark.parametrize("geometry,bottom,nu", CASES)
def test_one_step_eigenvalues_on_the_unit_circle(geometry, bottom, nu):
    """At dt = dt_limit every eigenvalue of the one-step operator has |z| = 1 to rounding: asserted within 1e-9
    (measured |z| - 1 within -1.1e-14 .. +1.1e-14 on 8 x 12 and +-1.6e-14 on 12 x 10: no growing and no damped
    mode). The x^{n-1} block is exactly -I (the face solve of the new level does not remember its first guess),
    and the tolerance-based face solve makes step() linear to 1e-12 (measured <= 3.1e-15 against T x for a random
    state)."""
    op, r = analysed(geometry, bottom, nu)
    print(f"{geometry}-{bottom} nu={nu}: |z|-1 in [{r['min_m1']:.1e}, {r['rho_m1']:.1e}], dt^2 lam_max "
          f"{r['dt2_lmax']:.5f}, linearity {r['linearity']:.1e}")
    assert op.n == (CELLS - 1) * (2 * NX - 3)  # rows 1 .. ny-2, columns 0 .. nx-2, no u on the axis / mirror
    assert r["rho_m1"] <= 1e-9
    assert r["min_m1"] >= -1e-9
    assert r["prev_block"] == 0.0
    assert r["linearity"] <= 1e-12
    assert r["dt2_lmax"] < 4.0


@pytest.mark.parametrize("geometry,bottom,nu", CASES)
def test_stiffness_symmetric_positive_definite(geometry, bottom, nu):
    """K = M A (A = M^-1 K recovered from the steps, M = Solver.node_mass on the DOFs) is symmetric to 1e-12
    relative (measured <= 2.1e-15) and positive definite: every eigenvalue of its symmetric part > 0 (the far
    lateral edge is fixed, so no rigid mode; measured lam_min h^2 of M^-1 K >= 9.4e-4, the free plane plate at
    nu = 0.49)."""
    op, r = analysed(geometry, bottom, nu)
    K = op.stiffness()
    assert r["asym"] <= 1e-12
    ev = np.linalg.eigvalsh(0.5 * (K + K.T))
    assert ev.min() > 0.0
    assert r["lmin"] > 0.0


@pytest.mark.parametrize("geometry,bottom,nu", [c for c in CASES if c[0] == "axisymmetric" and c[2] == 0.25])
def test_axis_mode_sets_the_limit(geometry, bottom, nu):
    """Axisymmetric at nu = 1/4 the highest mode lives on the axis (>= 80% of its mass-weighted energy in the
    columns i = 0, 1; measured 0.943) and lies above the interior (von Neumann) bound 4 (1 + k2) / h^2 (measured
    1.036 / 1.034 of it, clamped / free), so dt_limit is the spectral one, below von Neumann (0.977 / 0.979),
    and the scheme forced to 1.01 x dt_limit (the operator built from K: Numerics refuses that step) has a
    growing mode with |z| - 1 > 0.1 (measured 0.221, as predicted by dt^2 lam_max = 4 x 1.0201 / 1.01: on this
    small grid the estimate finds lambda_max; on deep grids see test_axis_mode_limit.py)."""
    op, r = analysed(geometry, bottom, nu)
    assert r["mode"]["cols01"] >= 0.8
    assert r["lmax_h2_bound"] > 1.0
    assert r["limit_ratio"] < 1.0
    assert r["rho_m1@1.01"] > 0.1 and r["growing@1.01"] >= 1
