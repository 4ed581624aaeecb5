"""Stresses and energies from the displacement field (diagnostics, not part of the time step).

Stress (units lambda + 2 mu; lambda = 1 - 2 k2, mu = k2), g = 1 axisymmetric, hoop = u / r (-> u_r on the axis):
    sigma_xx = u_x + lambda w_y + g lambda hoop        sigma_yy = lambda u_x + w_y + g lambda hoop
    sigma_xy = mu (u_y + w_x)                          sigma_tt = lambda (u_x + w_y) + g hoop
(plane strain: sigma_tt is the out-of-plane sigma_zz = lambda (u_x + w_y)). Derivatives are central inside,
one-sided second order on the faces y = 0, H, as in the surface conditions.

Energy, exactly the one the scheme conserves: kinetic (1/2) m |u^{n+1} - u^n|^2 / dt^2 with the lumped masses,
strain (1/2) u^{n+1}.K u^n = -(1/2) u^{n+1}.F(u^n), summed as the bilinear form of the energy whose gradient F is
(each node's gradients once, not the force's five node terms). Sums accumulate in float64.
"""

from typing import Any

import warp as wp

from .elastodynamics import (depth_coef, edge_weight, is_fixed, lateral_weight, node_gradients, radial_coef, row_mass,
                             row_weight)

wp.set_module_options({"enable_backward": False})  # no adjoints: compile the forward kernels only


@wp.func
def d_lateral(a: wp.array2d(dtype=Any), j: int, i: int, odd: Any, mirror: int):
    # h * d/dx at node (j, i); at a mirror i = 0 the field is odd (odd = 1) or even (odd = 0)
    nx = a.shape[1]
    half = a.dtype(0.5)
    if i == 0:
        if mirror == 1:
            return odd * a[j, 1]
        return half * (-a[j, 2] + a.dtype(4.0) * a[j, 1] - a.dtype(3.0) * a[j, 0])
    if i == nx - 1:
        return half * (a.dtype(3.0) * a[j, i] - a.dtype(4.0) * a[j, i - 1] + a[j, i - 2])
    return half * (a[j, i + 1] - a[j, i - 1])


@wp.func
def d_depth(a: wp.array2d(dtype=Any), j: int, i: int):
    # h * d/dy at node (j, i), one-sided second order on the faces
    ny = a.shape[0]
    half = a.dtype(0.5)
    if j == 0:
        return half * (-a[2, i] + a.dtype(4.0) * a[1, i] - a.dtype(3.0) * a[0, i])
    if j == ny - 1:
        return half * (a.dtype(3.0) * a[j, i] - a.dtype(4.0) * a[j - 1, i] + a[j - 2, i])
    return half * (a[j + 1, i] - a[j - 1, i])


@wp.func
def stress_at(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), j: int, i: int, k2: Any, h: Any,
              axisymmetric: int, mirror: int):
    # (sigma_xx, sigma_yy, sigma_xy, sigma_tt) at node (j, i) from the formulas above
    one = u.dtype(1.0)
    zero = u.dtype(0.0)
    lam = one - u.dtype(2.0) * k2
    ux = d_lateral(u, j, i, one, mirror) / h
    wx = d_lateral(w, j, i, zero, mirror) / h
    uy = d_depth(u, j, i) / h
    wy = d_depth(w, j, i) / h
    hoop = zero
    if axisymmetric == 1:
        if i == 0:
            hoop = ux
        else:
            hoop = u[j, i] / (u.dtype(i) * h)
    return (ux + lam * wy + lam * hoop, lam * ux + wy + lam * hoop, k2 * (uy + wx),
            lam * (ux + wy) + hoop)


@wp.kernel
def face_stress(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    k2: Any,
    h: Any,
    axisymmetric: int,
    mirror: int,
    out: wp.array2d(dtype=Any),
):
    # the top face only: out[0] sigma_xx (sigma_rr), out[1] sigma_tt, out[2] sigma_xy, out[3] w
    i = wp.tid()
    sxx, syy, sxy, stt = stress_at(u, w, 0, i, k2, h, axisymmetric, mirror)
    out[0, i] = sxx
    out[1, i] = stt
    out[2, i] = sxy
    out[3, i] = w[0, i]


@wp.kernel
def compute_stress(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    k2: Any,
    h: Any,
    axisymmetric: int,
    mirror: int,
    sxx: wp.array2d(dtype=Any),
    syy: wp.array2d(dtype=Any),
    sxy: wp.array2d(dtype=Any),
    stt: wp.array2d(dtype=Any),
):
    j, i = wp.tid()
    a, b, c, d = stress_at(u, w, j, i, k2, h, axisymmetric, mirror)
    sxx[j, i] = a
    syy[j, i] = b
    sxy[j, i] = c
    stt[j, i] = d


@wp.kernel
def flag_not_finite(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), flag: wp.array(dtype=wp.int32)):
    # flag[0] = 1 where u or w is NaN or infinite at some node (a blown-up field)
    j, i = wp.tid()
    if not (wp.isfinite(u[j, i]) and wp.isfinite(w[j, i])):
        flag[0] = 1


@wp.kernel
def kinetic_energy(
    u_new: wp.array2d(dtype=Any),
    w_new: wp.array2d(dtype=Any),
    u_old: wp.array2d(dtype=Any),
    w_old: wp.array2d(dtype=Any),
    dt: Any,
    h: Any,
    axisymmetric: int,
    mirror: int,
    bottom_free: int,
    rows: int,
    total: wp.array(dtype=wp.float64),
):
    # (1/2) m |u^{n+1} - u^n|^2 / dt^2 with the scheme's lumped masses; a thread sums ``rows`` rows of a column
    t, i = wp.tid()
    ny = u_new.shape[0]
    nx = u_new.shape[1]
    acc = wp.float64(0.0)
    for j in range(t * rows, wp.min(ny, t * rows + rows)):
        if not is_fixed(j, i, ny, nx, mirror, bottom_free):
            m = row_mass(j, ny, bottom_free, h) * lateral_weight(i, h, axisymmetric)
            vx = (u_new[j, i] - u_old[j, i]) / dt
            vy = (w_new[j, i] - w_old[j, i]) / dt
            acc += wp.float64(h.dtype(0.5) * m * (vx * vx + vy * vy))
    wp.atomic_add(total, 0, acc)


@wp.func
def moving(a: wp.array2d(dtype=Any), j: int, i: int, mirror: int, bottom_free: int):
    # a at node (j, i), 0 on a fixed node (which the force does not see as an unknown; a far-field edge moves it)
    if is_fixed(j, i, a.shape[0], a.shape[1], mirror, bottom_free):
        return a.dtype(0.0)
    return a[j, i]


@wp.func
def moving_gradients(a_u: wp.array2d(dtype=Any), a_w: wp.array2d(dtype=Any), j: int, i: int, mirror: int,
                     bottom_free: int, axisymmetric: int, h: Any):
    # ``node_gradients`` of a taken as 0 on the fixed nodes: less coef x value for each fixed neighbour
    # (a node beside the axis or mirror is never fixed, so i = 0 needs none)
    ny = a_u.shape[0]
    nx = a_u.shape[1]
    gru, grw, gzu, gzw, hoop = node_gradients(a_u, a_w, j, i, bottom_free, axisymmetric, h)
    if i > 0:
        for t in range(i - 1, i + 2, 2):
            if is_fixed(j, t, ny, nx, mirror, bottom_free):
                c = radial_coef(i, t, 0, axisymmetric, h)
                gru = gru - c * a_u[j, t]
                grw = grw - c * a_w[j, t]
    for t in range(j - 1, j + 2, 2):
        if t >= 0 and t < ny:
            if is_fixed(t, i, ny, nx, mirror, bottom_free):
                c = depth_coef(j, t, ny, bottom_free, h)
                gzu = gzu - c * a_u[t, i]
                gzw = gzw - c * a_w[t, i]
    return gru, grw, gzu, gzw, hoop


@wp.func
def node_product(a_u: wp.array2d(dtype=Any), a_w: wp.array2d(dtype=Any), b_u: wp.array2d(dtype=Any),
                 b_w: wp.array2d(dtype=Any), j: int, i: int, k2: Any, h: Any, axisymmetric: int, mirror: int,
                 bottom_free: int):
    # B(a', b) of the energy's terms that node (j, i) owns, a' = a with 0 on the fixed nodes: its node term
    #   omega [lam Gr u Gz w + k2 Gr w Gz u + g ((u/r)^2 / 2 + lam (u/r) (Gr u + Gz w))]
    # (``elastodynamics.node_contribution`` is minus its gradient), its x-edge to (j, i+1)
    #   (1/2) row_weight edge_weight / h^2 [(du)^2 + k2 (dw)^2], and its depth edge to (j+1, i)
    #   (1/2) h lateral_weight / h^2 [k2 (du)^2 + (dw)^2], each quadratic form made bilinear in a' and b
    ny = a_u.shape[0]
    nx = a_u.shape[1]
    half = h.dtype(0.5)
    hh = h * h
    out = h.dtype(0.0)
    au = moving(a_u, j, i, mirror, bottom_free)
    aw = moving(a_w, j, i, mirror, bottom_free)
    if not is_fixed(j, i, ny, nx, mirror, bottom_free):
        lam = h.dtype(1.0) - h.dtype(2.0) * k2
        g = h.dtype(axisymmetric)
        ar, awr, az, awz, ah = moving_gradients(a_u, a_w, j, i, mirror, bottom_free, axisymmetric, h)
        br, bwr, bz, bwz, bh = node_gradients(b_u, b_w, j, i, bottom_free, axisymmetric, h)
        e = half * lam * (ar * bwz + br * awz) + half * k2 * (awr * bz + bwr * az)
        e = e + g * (half * ah * bh + half * lam * (ah * (br + bwz) + bh * (ar + awz)))
        out = row_weight(j, ny, bottom_free, h) * lateral_weight(i, h, axisymmetric) * e
    if i < nx - 1:
        we = row_weight(j, ny, bottom_free, h) * edge_weight(i, h, axisymmetric) / hh
        du = (moving(a_u, j, i + 1, mirror, bottom_free) - au) * (b_u[j, i + 1] - b_u[j, i])
        dw = (moving(a_w, j, i + 1, mirror, bottom_free) - aw) * (b_w[j, i + 1] - b_w[j, i])
        out = out + half * we * (du + k2 * dw)
    if j < ny - 1:
        wz = h * lateral_weight(i, h, axisymmetric) / hh
        du = (moving(a_u, j + 1, i, mirror, bottom_free) - au) * (b_u[j + 1, i] - b_u[j, i])
        dw = (moving(a_w, j + 1, i, mirror, bottom_free) - aw) * (b_w[j + 1, i] - b_w[j, i])
        out = out + half * wz * (k2 * du + dw)
    return out


@wp.kernel
def strain_product(
    a_u: wp.array2d(dtype=Any),
    a_w: wp.array2d(dtype=Any),
    b_u: wp.array2d(dtype=Any),
    b_w: wp.array2d(dtype=Any),
    k2: Any,
    h: Any,
    axisymmetric: int,
    mirror: int,
    bottom_free: int,
    rows: int,
    total: wp.array(dtype=wp.float64),
):
    # -(1/2) sum a . F(b) over the nodes that are not fixed = B(a', b), B the symmetric bilinear form of the
    # discrete strain energy E (E(u) = B(u, u)), a' = a with 0 on the fixed nodes, summed over each node's own
    # terms (``node_product``): the scheme's strain energy (a = b) or its two-level form (u on the axis /
    # mirror is 0 in the solver's fields, as F takes it); a thread sums ``rows`` rows of a column
    t, i = wp.tid()
    ny = a_u.shape[0]
    acc = wp.float64(0.0)
    for j in range(t * rows, wp.min(ny, t * rows + rows)):
        acc += wp.float64(node_product(a_u, a_w, b_u, b_w, j, i, k2, h, axisymmetric, mirror, bottom_free))
    wp.atomic_add(total, 0, acc)
