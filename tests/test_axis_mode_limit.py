"""The axisymmetric axis mode against the stated time-step limit (issue 6, stability; docs/stability.md section 7).

Solver.dt_limit = min(von Neumann, spectral), the spectral part now from a Lanczos iteration on a patch 16
columns wide and up to 64 rows deep plus a 1% margin on lambda_max (before: 300 power iterations on a patch of at
most 24 x 16 nodes). The highest mode of the axisymmetric scheme lives on the axis
(~94% of its energy in the columns i = 0, 1) and lies above the interior bound 4 (1 + k2) / h^2 by 5% at nu = 1/4
down to 0.4% at nu = 0.49; it is spread along the axis, so it grows with the number of rows (+0.8% from 16 rows
to a deep grid at nu = 1/4). For about 0.42 <= nu <= 0.48 the power iteration on the 24 x 16 patch does not
find it (dt_limit only 0.2-0.5% below von Neumann, while the axis mode needs 0.4% .. 1.6%), and the 1% margin
does not cover the growth with depth: at dt = dt_limit the axis mode grows (measured dt_limit^2 lambda_max up to
4.07 on 41 rows; benchmarks/one_step_eigen.py --case axis). The default cfl = 0.9 is safe (largest stable cfl
>= 0.99077 in every case measured). The first two tests documented that defect (they failed with the power
iteration) and pass since dt_limit covers the axis mode.
"""

from benchmarks import one_step_eigen as ose


def test_dt_limit_covers_the_axis_mode_eigen():
    """nu = 0.45, clamped: dt_limit of a grid of 24+ columns (patch 24 x 16) against lambda_max of M^-1 K (faces
    condensed, from Solver.step) of the same scheme on an 8 x 41 grid (the axis mode does not depend on the width:
    8, 12, 24 columns agree to 1e-5). Stable needs dt_limit^2 lambda_max <= 4. Measured with the power iteration:
    dt_limit / vN = 0.99759, lambda_max h^2 / 4(1 + k2) = 1.01628, dt_limit^2 lambda_max = 4.0455 (|z| = 1.24 per
    step); with Lanczos dt_limit / vN = 0.987."""
    wide = ose.wide_limit_ratio("clamped", 0.45)
    op = ose.build_operator("axisymmetric", "clamped", 0.45, nx=8, cells=9, ny=41, full=False, limit_tol=1e-8)
    lam, phi = ose.largest_eigen(op)
    ratio = lam * op.solver.grid.h ** 2 / (4.0 * (1.0 + op.k2))
    assert ose.mode_location(op, phi)["cols01"] > 0.9  # the axis mode
    x = 4.0 * ratio * wide**2
    print(f"dt_limit/vN {wide:.5f}, lam_max/bound {ratio:.5f}, dt_limit^2 lam_max {x:.5f}")
    assert x <= 4.0


def test_real_grid_at_cfl_1_stays_bounded():
    """The real solver on the grid of an axisymmetric clamped Problem (nu = 0.45, 40 cells/H, t_end 3: 77 x 41
    nodes, cfl = 1, so dt = 0.9947 vN <= dt_limit = 0.9976 vN, accepted), 126 steps from i.i.d. random data:
    max|u| should stay within 100x (the axis node's small mass allows ~10x). Measured: grows by 2.6e7, the largest
    value on the axis i = 0 at mid-depth."""
    r = ose.direct_run(0.45, "clamped", cells=40, t_end=3.0, cfl=1.0)
    print(r)
    assert r["dt_vn"] <= r["limit_vn"]
    assert r["growth"] < 100.0


def test_real_grid_at_cfl_099_stays_bounded():
    """The same run at cfl = 0.99 (dt = 0.9869 vN, below the axis mode's limit 0.9920 vN on 41 rows) and at nu =
    1/4 with cfl = 1 (where the power iteration finds the axis mode) stays bounded: max|u| within 100x (measured
    7.7x and 8.6x)."""
    for nu, cfl in ((0.45, 0.99), (0.25, 1.0)):
        r = ose.direct_run(nu, "clamped", cells=40, t_end=3.0, cfl=cfl)
        print(r)
        assert r["growth"] < 100.0
