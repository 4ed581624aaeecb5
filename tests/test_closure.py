"""Why warpplate's face closure differs from the paper's, and that ours is sound.

The paper writes the free-surface conditions with one-sided second-order differences into the body,
    sigma_xy:  -3 u0 + 4 u1 - u2 = -(w[i+1] - w[i-1]),    sigma_yy:  -3 w0 + 4 w1 - w2 = -kappa (u[i+1] - u[i-1]),
and keeps the standard interior stencil on the row below. With the face eliminated, the semi-discrete operator
u'' = A u is not symmetric and A has complex eigenvalue pairs: modes that grow like exp(|Im omega| t) at any time
step. The first test builds A for that closure (plane strain, nu = 1/4, clamped bottom, 14 x 10 nodes) in numpy
and finds max |Im omega| h ~ 7e-3 (growth by e every ~140 h / c1 of time: at 40 cells/H, every 3.5 H/c1).

warpplate instead takes the face conditions from a discrete energy (``warpplate.kernels.elastodynamics``):
K is symmetric and positive definite, so the leapfrog is stable below its CFL limit and conserves energy. The
remaining tests check the symmetry and positivity of K with the solver's own kernels.
"""

import numpy as np
import pytest

from warpplate.problem import Material, Numerics, Plate, Problem


def _paper_closure_operator(nu: float, nx: int, ny: int) -> np.ndarray:
    """A = d^2/dt^2 of the interior unknowns (times h^2), plane strain, mirror at x = 0, fixed at x = L and at
    the bottom, the top face eliminated by the paper's one-sided second-order conditions (solved exactly)."""
    k2 = (1 - 2 * nu) / (2 * (1 - nu))
    lm, kap = 1 - k2, 1 - 2 * k2

    def face(U, W):
        for _ in range(2000):  # Gauss-Seidel to convergence: the conditions hold exactly
            U0, W0 = U[0].copy(), W[0].copy()
            for i in range(nx - 1):
                wl = W[0, i - 1] if i > 0 else W[0, 1]
                ul = U[0, i - 1] if i > 0 else -U[0, 1]
                if i > 0:
                    U[0, i] = (4 * U[1, i] - U[2, i] + (W[0, i + 1] - wl)) / 3
                W[0, i] = (4 * W[1, i] - W[2, i] + kap * (U[0, i + 1] - ul)) / 3
            if max(abs(U[0] - U0).max(), abs(W[0] - W0).max()) < 1e-15:
                return U, W
        raise AssertionError("face iteration did not converge")

    def interior(U, W):
        Ue = np.concatenate([-U[:, 1:2], U], axis=1)  # mirror ghosts: u odd, w even
        We = np.concatenate([W[:, 1:2], W], axis=1)

        def d2x(F):
            return F[1:-1, 2:] - 2 * F[1:-1, 1:-1] + F[1:-1, :-2]

        def d2y(F):
            return F[2:, 1:-1] - 2 * F[1:-1, 1:-1] + F[:-2, 1:-1]

        def dxy(F):
            return 0.25 * (F[2:, 2:] - F[:-2, 2:] - F[2:, :-2] + F[:-2, :-2])

        LU, LW = np.zeros_like(U), np.zeros_like(W)
        LU[1:-1, :-1] = d2x(Ue) + k2 * d2y(Ue) + lm * dxy(We)
        LW[1:-1, :-1] = k2 * d2x(We) + d2y(We) + lm * dxy(Ue)
        LU[:, 0] = 0
        return LU, LW

    unknowns = [(c, j, i) for j in range(1, ny - 1) for i in range(nx - 1) for c in (0, 1) if c == 1 or i > 0]
    A = np.zeros((len(unknowns), len(unknowns)))
    for col, (c, j, i) in enumerate(unknowns):
        U, W = np.zeros((ny, nx)), np.zeros((ny, nx))
        (U if c == 0 else W)[j, i] = 1.0
        LU, LW = interior(*face(U, W))
        A[:, col] = [(LU if c2 == 0 else LW)[j2, i2] for (c2, j2, i2) in unknowns]
    return A


def test_paper_closure_has_growing_modes():
    A = _paper_closure_operator(0.25, nx=14, ny=10)
    omega = np.sqrt(-np.linalg.eigvals(A).astype(complex))  # u ~ exp(i omega t / h)
    growth = np.abs(omega.imag).max()
    assert not np.allclose(A, A.T)
    assert growth > 3e-3, growth  # measured 7.1e-3


def _random_fields(solver, rng):
    fixed = solver.fixed_mask()
    a = [np.where(fixed, 0.0, rng.standard_normal(solver.grid.shape)) for _ in range(2)]
    a[0][:, 0] = 0.0  # u = 0 on the axis / mirror
    return a


def _force_product_kernel():
    """-(1/2) sum over the nodes that are not fixed of a . F(b), F the solver's force (``nodal_force``): the
    product through the force, against which ``diagnostics.strain_product`` (the energy's bilinear form) is
    checked, and whose symmetry is K's."""
    from typing import Any

    import warp as wp

    from warpplate.kernels.elastodynamics import is_fixed, nodal_force

    @wp.kernel(enable_backward=False)
    def force_product(a_u: wp.array2d(dtype=Any), a_w: wp.array2d(dtype=Any), b_u: wp.array2d(dtype=Any),
                      b_w: wp.array2d(dtype=Any), k2: Any, h: Any, axisymmetric: int, mirror: int, bottom_free: int,
                      total: wp.array(dtype=wp.float64)):
        j, i = wp.tid()
        if is_fixed(j, i, a_u.shape[0], a_u.shape[1], mirror, bottom_free):
            return
        fu, fw = nodal_force(b_u, b_w, j, i, k2, h, axisymmetric, mirror, bottom_free)
        wp.atomic_add(total, 0, wp.float64(-h.dtype(0.5) * (a_u[j, i] * fu + a_w[j, i] * fw)))

    return force_product


_CASES = [("plane", "free", True), ("plane", "clamped", True), ("plane", "free", False),
          ("axisymmetric", "free", True), ("axisymmetric", "clamped", True), ("axisymmetric", "halfspace", True)]


def _products(geometry, bottom, symmetric, kernel, rows=None, moved_edges=False):
    """(a.K b, b.K a, a.K a) / 2 for two random fields, through ``kernel`` (``rows``: strain_product's rows a
    thread; ``moved_edges``: the fixed nodes not zero, as a far-field edge sets them)."""
    import warp as wp

    from warpplate.solver import Solver

    p = Problem(material=Material(poisson=0.3), plate=Plate(bottom=bottom), geometry=geometry, t_end=0.3,
                observe=0.4, symmetric=symmetric, numerics=Numerics(cells_per_h=6, device="cpu"))
    s = Solver(p)
    rng = np.random.default_rng(7)
    fields = [_random_fields(s, rng) for _ in range(2)]
    if moved_edges:
        for f in fields:
            for c in f:
                c[s.fixed_mask()] = rng.standard_normal(int(s.fixed_mask().sum()))
            if s.grid.mirror:
                f[0][:, 0] = 0.0  # (u = 0 on the axis / mirror: not a fixed node)
    a, b = ([wp.array(x, dtype=wp.float64) for x in f] for f in fields)
    axi, mirror = int(s.grid.axisymmetric), int(s.grid.mirror)
    out = wp.zeros(3, dtype=wp.float64)
    common = [s._k2, s._h, axi, mirror, s._bottom_free] + ([] if rows is None else [rows])
    ny, nx = s.grid.shape
    dim = s.grid.shape if rows is None else (-(-ny // rows), nx)
    for k, (x, y) in enumerate(((a, b), (b, a), (a, a))):
        wp.launch(kernel, dim=dim, inputs=[*x, *y, *common, out[k:k + 1]])
    return out.numpy()


@pytest.mark.parametrize("geometry,bottom,symmetric", _CASES)
def test_warpplate_stiffness_is_symmetric_positive(geometry, bottom, symmetric):
    """K from the solver's force: a.K b = b.K a and a.K a > 0 for random fields."""
    ab, ba, aa = _products(geometry, bottom, symmetric, _force_product_kernel())
    assert abs(ab - ba) <= 1e-13 * abs(aa)  # measured ~1e-15
    assert aa > 0


@pytest.mark.parametrize("geometry,bottom,symmetric", _CASES)
def test_strain_product_is_the_force_product(geometry, bottom, symmetric):
    """``diagnostics.strain_product`` sums the energy's bilinear form term by term (each node's gradients once);
    it equals the product through the force, -(1/2) a.F(b), to rounding, whatever the rows a thread sums (one,
    three, a whole column), and also where the fixed nodes are not zero (a far-field edge moves them: the force
    reads b there but no a). A wrong weight or sign in any of its terms would differ at O(1)."""
    from warpplate.kernels import diagnostics

    for moved in (False, True):
        ref = _products(geometry, bottom, symmetric, _force_product_kernel(), moved_edges=moved)
        for rows in (1, 3, 1000):
            got = _products(geometry, bottom, symmetric, diagnostics.strain_product, rows=rows, moved_edges=moved)
            np.testing.assert_allclose(got, ref, rtol=1e-12, atol=1e-13 * abs(ref[2]))
