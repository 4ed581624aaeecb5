"""The probed edge stencil (``Solver._edge_stencil``) against the general force it replaces in the step
(``nodal_force``, evaluated by ``edge_force``):

* ``edge_coordinates`` lists the nodes in ``edge_node``'s order and ``edge_index`` inverts it;
* ``advance_edges`` (stencil) moves every edge node of a random field as the leapfrog with the general force,
  F / m, does (to rounding), the faces get their extrapolated first guess, and in a box smaller than the grid
  (the active region) nothing outside the box is touched;
on plane strain and axisymmetric grids, clamped and free bottoms, half (mirror) and full-width grids.
"""

import numpy as np
import pytest
import warp as wp

from tests.test_surface_solve import CASES, make_solver, random_field, to_device
from warpplate.kernels.elastodynamics import edge_index, edge_node


@wp.kernel
def _order(rows: int, cols: int, ny: int, nx: int, out: wp.array2d(dtype=wp.int32)):
    k = wp.tid()
    j, i = edge_node(k, rows, cols, ny, nx)
    out[0, k] = j
    out[1, k] = i
    out[2, k] = edge_index(j, i, ny, nx)


@pytest.mark.parametrize("geometry,bottom,symmetric", CASES)
def test_edge_order(geometry, bottom, symmetric):
    s = make_solver(geometry, bottom, symmetric)
    ny, nx = s.grid.shape
    j, i = s.edge_coordinates()
    n = s._edge_nodes(ny, nx)
    assert j.size == n == len(set(zip(j.tolist(), i.tolist())))
    inside = (j >= 2) & (j < ny - 2) & (i >= 2) & (i < nx - 2)
    assert not inside.any() and n == ny * nx - (ny - 4) * (nx - 4)
    out = wp.zeros((3, n), dtype=wp.int32, device=s.device)
    wp.launch(_order, dim=n, inputs=[ny, nx, ny, nx, out], device=s.device)
    o = out.numpy()
    assert np.array_equal(o[0], j) and np.array_equal(o[1], i) and np.array_equal(o[2], np.arange(n))
    rows, cols = ny // 2, nx // 3  # a box: its edge nodes are edge nodes of the grid
    m = s._edge_nodes(rows, cols)
    box = wp.zeros((3, m), dtype=wp.int32, device=s.device)
    wp.launch(_order, dim=m, inputs=[rows, cols, ny, nx, box], device=s.device)
    b = box.numpy()
    assert np.array_equal(j[b[2]], b[0]) and np.array_equal(i[b[2]], b[1])
    assert b[0].max() < rows and b[1].max() < cols


@pytest.mark.parametrize("geometry,bottom,symmetric", CASES)
@pytest.mark.parametrize("boxed", [False, True])
def test_stencil_step_is_the_general_force(geometry, bottom, symmetric, boxed):
    s = make_solver(geometry, bottom, symmetric)
    ny, nx = s.grid.shape
    u, w = random_field(s, 5)
    u_old, w_old = random_field(s, 6)
    st = s.state
    for dst, src in ((st.u, u), (st.w, w), (st.u_prev, u_old), (st.w_prev, w_old)):
        dst.assign(src.astype(s.np_dtype))
    rows, cols = (ny // 2, nx // 3) if boxed else (ny, nx)
    axi, mirror = s._flags
    with wp.ScopedDevice(s.device):
        s._launch_edges(rows, cols, 0)
    new = (st.u_prev.numpy(), st.w_prev.numpy())
    # the same nodes by the general force: F / m and the undamped leapfrog (no absorbing layer here)
    out = wp.zeros((2, s._edge_nodes(ny, nx)), dtype=s.dtype, device=s.device)
    wp.launch(s._k_elasto.edge_force, dim=out.shape[1], device=s.device,
              inputs=[to_device(s, u), to_device(s, w), s._k2, s._h, axi, mirror, s._bottom_free, out])
    f = out.numpy()
    j, i = s.edge_coordinates()
    mass = s.node_mass()[j, i]
    fixed = s.fixed_mask()[j, i]
    in_box = (j < rows) & (i < cols)
    moving = in_box & ~fixed & (mass > 0)
    face = in_box & ~fixed & (mass == 0)
    dt2 = float(s._dt2)
    for c, (cur, old) in enumerate(((u, u_old), (w, w_old))):
        expect = 2 * cur[j, i] - old[j, i] + dt2 * np.where(moving, f[c], 0.0) / np.where(moving, mass, 1.0)
        got = new[c][j, i]
        scale = np.abs(dt2 * f[c][moving] / mass[moving]).max()
        assert scale > 0.1
        assert np.abs(got[moving] - expect[moving]).max() <= 1e-12 * scale
        assert np.array_equal(got[face], (2 * cur[j, i] - old[j, i])[face])
        assert np.array_equal(got[~in_box | fixed], old[j, i][~in_box | fixed])  # not touched
