"""Navier's equations in displacement form, discretised so that the scheme conserves a discrete energy.

Nondimensional: rho = 1, lambda + 2 mu = 1, mu = k2 = (c2/c1)^2, lambda = 1 - 2 k2. Arrays are indexed [j, i],
j the depth index (y or z, into the plate, rows 0 .. N) and i the lateral index (x or r), i contiguous. The
axisymmetric case carries the weight rho_i = r_i (plane strain rho = 1); g = 1 axisymmetric, 0 plane.

Discrete strain energy (second-order quadrature of the continuum one), per unit length or per radian * 2 pi:
    E = sum_x-edges  W (1/2) [(l+2m) (du/dx)^2 + m (dw/dx)^2]         (compact differences on edges)
      + sum_y-edges  W (1/2) [m (du/dy)^2 + (l+2m) (dw/dy)^2]
      + sum_nodes    W [l Gr(u) Gz(w) + m Gz(u) Gr(w) + g ((l+2m)/2 (u/r)^2 + l (u/r)(Gr(u) + Gz(w)))]
with node gradients Gr f = (rho+ f[i+1] - (rho+ - rho-) f[i] - rho- f[i-1]) / (2 rho_i h) (central for plane
strain; exact for f = r on the axis side) and Gz central inside, one-sided (f1 - f0)/h on a free face, and
trapezoid weights W (half on a free face; node 0 on the axis is the disc r < h/2). Away from the faces
-dE/du / (mass) is exactly the paper's central scheme in plane strain
    u_tt = u_xx + k2 u_yy + (1 - k2) w_xy,   w_tt = k2 w_xx + w_yy + (1 - k2) u_xy,
and in cylindrical coordinates u_rr + u_r/r - u/r^2 ... up to O(h^2 / r) terms. The scheme is
    m u^{n+1} = m (2 u^n - u^{n-1}) + dt^2 F(u^n),      F = -dE/du,
with the surface nodes massless (their mass lumped onto the next row, 3h/2: a second-order quadrature), so a
free face obeys dE/du_s = applied force at every level: the discretised traction condition (one-sided
difference into the body, central along the face), solved by red-black Gauss-Seidel in ``surfaces``.
Because F is the gradient of E, the leapfrog conserves  (1/2) m |u^{n+1} - u^n|^2 / dt^2 + (1/2) u^{n+1}.K u^n.
"""

from typing import Any

import warp as wp


@wp.func
def row_weight(j: int, ny: int, bottom_free: int, h: Any):
    # trapezoid weight in depth: half on a free face
    if j == 0 or (j == ny - 1 and bottom_free == 1):
        return h * h.dtype(0.5)
    return h


@wp.func
def row_mass(j: int, ny: int, bottom_free: int, h: Any):
    # depth mass: free faces are massless, their half cell lumped onto the next row
    if j == 0 or (j == ny - 1 and bottom_free == 1):
        return h * h.dtype(0.0)
    if j == 1 or (j == ny - 2 and bottom_free == 1):
        return h * h.dtype(1.5)
    return h


@wp.func
def lateral_weight(i: int, h: Any, axisymmetric: int):
    # lateral measure of node i: h (half at the mirror) or the annulus 2 pi r h (disc pi h^2/4 on the axis)
    if axisymmetric == 1:
        if i == 0:
            return h.dtype(0.7853981633974483) * h * h
        return h.dtype(6.283185307179586) * h.dtype(i) * h * h
    if i == 0:
        return h * h.dtype(0.5)
    return h


@wp.func
def edge_weight(i: int, h: Any, axisymmetric: int):
    # lateral measure of the x-edge (i, i+1)
    if axisymmetric == 1:
        return h.dtype(6.283185307179586) * (h.dtype(i) + h.dtype(0.5)) * h * h
    return h


@wp.func
def radial_coef(n: int, t: int, odd: int, axisymmetric: int, h: Any):
    # d Gr(f)_n / d f_t  (f odd on the axis/mirror for u, even for w)
    half = h.dtype(0.5)
    if n == 0:
        if odd == 1 and t == 1:
            return h.dtype(1.0) / h
        return h.dtype(0.0)
    rn = h.dtype(1.0)
    rp = h.dtype(1.0)
    rm = h.dtype(1.0)
    if axisymmetric == 1:
        rn = h.dtype(n)
        rp = rn + half
        rm = rn - half
    if t == n + 1:
        return rp / (h.dtype(2.0) * rn * h)
    if t == n - 1:
        return -rm / (h.dtype(2.0) * rn * h)
    if t == n:
        return -(rp - rm) / (h.dtype(2.0) * rn * h)
    return h.dtype(0.0)


@wp.func
def depth_coef(n: int, t: int, ny: int, bottom_free: int, h: Any):
    # d Gz(f)_n / d f_t
    one = h.dtype(1.0)
    if n == 0:
        if t == 1:
            return one / h
        if t == 0:
            return -one / h
        return h.dtype(0.0)
    if n == ny - 1 and bottom_free == 1:
        if t == n:
            return one / h
        if t == n - 1:
            return -one / h
        return h.dtype(0.0)
    if t == n + 1:
        return one / (h.dtype(2.0) * h)
    if t == n - 1:
        return -one / (h.dtype(2.0) * h)
    return h.dtype(0.0)


@wp.func
def is_fixed(j: int, i: int, ny: int, nx: int, mirror: int, bottom_free: int):
    # Dirichlet nodes: far lateral edge(s), clamped bottom / far half-space edge
    if i == nx - 1 or (i == 0 and mirror == 0):
        return True
    if j == ny - 1 and bottom_free == 0:
        return True
    return False


@wp.func
def node_gradients(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), j: int, i: int, bottom_free: int,
                   axisymmetric: int, h: Any):
    # (Gr u, Gr w, Gz u, Gz w, u/r) at a node that is not fixed
    ny = u.shape[0]
    zero = h.dtype(0.0)
    gru = zero
    grw = zero
    hoop = zero
    if i == 0:
        gru = u[j, 1] / h
        if axisymmetric == 1:
            hoop = gru
    else:
        ap = radial_coef(i, i + 1, 0, axisymmetric, h)
        a0 = radial_coef(i, i, 0, axisymmetric, h)
        am = radial_coef(i, i - 1, 0, axisymmetric, h)
        gru = ap * u[j, i + 1] + a0 * u[j, i] + am * u[j, i - 1]
        grw = ap * w[j, i + 1] + a0 * w[j, i] + am * w[j, i - 1]
        if axisymmetric == 1:
            hoop = u[j, i] / (h.dtype(i) * h)
    gzu = zero
    gzw = zero
    if j == 0:
        gzu = (u[1, i] - u[0, i]) / h
        gzw = (w[1, i] - w[0, i]) / h
    elif j == ny - 1 and bottom_free == 1:
        gzu = (u[j, i] - u[j - 1, i]) / h
        gzw = (w[j, i] - w[j - 1, i]) / h
    else:
        gzu = (u[j + 1, i] - u[j - 1, i]) / (h.dtype(2.0) * h)
        gzw = (w[j + 1, i] - w[j - 1, i]) / (h.dtype(2.0) * h)
    return gru, grw, gzu, gzw, hoop


@wp.func
def node_contribution(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), jn: int, ni: int, j: int, i: int,
                      k2: Any, h: Any, axisymmetric: int, mirror: int, bottom_free: int):
    # -d/d(u_ji, w_ji) of the node term of E at node (jn, ni)
    ny = u.shape[0]
    nx = u.shape[1]
    zero = h.dtype(0.0)
    if jn < 0 or jn > ny - 1 or ni < 0 or ni > nx - 1:
        return zero, zero
    if is_fixed(jn, ni, ny, nx, mirror, bottom_free):
        return zero, zero
    one = h.dtype(1.0)
    lam = one - h.dtype(2.0) * k2
    gru, grw, gzu, gzw, hoop = node_gradients(u, w, jn, ni, bottom_free, axisymmetric, h)
    omega = row_weight(jn, ny, bottom_free, h) * lateral_weight(ni, h, axisymmetric)
    a_r = zero  # d Gr(u)_n / d u_ji
    b_r = zero  # d Gr(w)_n / d w_ji
    a_z = zero  # d Gz(.)_n / d (.)_ji
    a_h = zero  # d (u/r)_n / d u_ji
    if jn == j:
        a_r = radial_coef(ni, i, 1, axisymmetric, h)
        b_r = radial_coef(ni, i, 0, axisymmetric, h)
        if axisymmetric == 1:
            if ni == 0 and i == 1:
                a_h = one / h
            elif ni == i and i > 0:
                a_h = one / (h.dtype(i) * h)
    if ni == i:
        a_z = depth_coef(jn, j, ny, bottom_free, h)
    g = h.dtype(axisymmetric)
    fu = lam * a_r * gzw + k2 * a_z * grw + g * (hoop * a_h + lam * a_h * (gru + gzw) + lam * hoop * a_r)
    fw = lam * gru * a_z + k2 * gzu * b_r + g * lam * hoop * a_z
    return -omega * fu, -omega * fw


@wp.func
def nodal_force(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), j: int, i: int, k2: Any, h: Any,
                axisymmetric: int, mirror: int, bottom_free: int):
    # F = -dE/d(u_ji, w_ji) at a node that is not fixed
    ny = u.shape[0]
    hh = h * h
    uc = u[j, i]
    wc = w[j, i]
    fu = h.dtype(0.0)
    fw = h.dtype(0.0)
    # lateral edges (the left edge of node 0 lies outside the half domain / at r < 0)
    wr = row_weight(j, ny, bottom_free, h)
    we = wr * edge_weight(i, h, axisymmetric) / hh
    fu = fu + we * (u[j, i + 1] - uc)
    fw = fw + we * k2 * (w[j, i + 1] - wc)
    if i > 0:
        we = wr * edge_weight(i - 1, h, axisymmetric) / hh
        fu = fu + we * (u[j, i - 1] - uc)
        fw = fw + we * k2 * (w[j, i - 1] - wc)
    # depth edges
    wz = h * lateral_weight(i, h, axisymmetric) / hh
    if j > 0:
        fu = fu + wz * k2 * (u[j - 1, i] - uc)
        fw = fw + wz * (w[j - 1, i] - wc)
    if j < ny - 1:
        fu = fu + wz * k2 * (u[j + 1, i] - uc)
        fw = fw + wz * (w[j + 1, i] - wc)
    # node terms at the node and its four neighbours
    a, b = node_contribution(u, w, j, i, j, i, k2, h, axisymmetric, mirror, bottom_free)
    fu = fu + a
    fw = fw + b
    a, b = node_contribution(u, w, j, i + 1, j, i, k2, h, axisymmetric, mirror, bottom_free)
    fu = fu + a
    fw = fw + b
    a, b = node_contribution(u, w, j, i - 1, j, i, k2, h, axisymmetric, mirror, bottom_free)
    fu = fu + a
    fw = fw + b
    a, b = node_contribution(u, w, j + 1, i, j, i, k2, h, axisymmetric, mirror, bottom_free)
    fu = fu + a
    fw = fw + b
    a, b = node_contribution(u, w, j - 1, i, j, i, k2, h, axisymmetric, mirror, bottom_free)
    fu = fu + a
    fw = fw + b
    if i == 0:
        fu = h.dtype(0.0)  # u = 0 on the axis / mirror
    return fu, fw


@wp.func
def radial_gradient(f: wp.array2d(dtype=Any), j: int, n: int, axisymmetric: int, h: Any):
    # Gr f at a node n >= 1: (rho+ f[n+1] - (rho+ - rho-) f[n] - rho- f[n-1]) / (2 rho_n h)
    if axisymmetric == 1:
        rn = h.dtype(n)
        return ((rn + h.dtype(0.5)) * f[j, n + 1] - f[j, n] - (rn - h.dtype(0.5)) * f[j, n - 1]) / (
            h.dtype(2.0) * rn * h)
    return (f[j, n + 1] - f[j, n - 1]) / (h.dtype(2.0) * h)


@wp.func
def radial_divergence(xm: Any, x0: Any, xp: Any, i: int, axisymmetric: int, h: Any):
    # D* X = (rho+ X[i+1] + (rho+ - rho-) X[i] - rho- X[i-1]) / (2 rho_i h), minus the adjoint of Gr
    if axisymmetric == 1:
        ri = h.dtype(i)
        return ((ri + h.dtype(0.5)) * xp + x0 - (ri - h.dtype(0.5)) * xm) / (h.dtype(2.0) * ri * h)
    return (xp - xm) / (h.dtype(2.0) * h)


@wp.func
def interior_acceleration(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), j: int, i: int, k2: Any, h: Any,
                          axisymmetric: int):
    # F / m at a node whose neighbours within two nodes are all interior (2 <= j <= ny-3, 2 <= i <= nx-3):
    # the same force as nodal_force, written out without branches:
    #   a_u = edges + lam D*(Gz w + g u/r) + mu dz(Gr w) - g/r (u/r + lam (Gr u + Gz w))
    #   a_w = edges + lam dz(Gr u + g u/r) + mu D*(Gz u)
    one = h.dtype(1.0)
    two = h.dtype(2.0)
    lam = one - two * k2
    g = h.dtype(axisymmetric)
    ih2 = one / (h * h)
    i2h = one / (two * h)
    uc = u[j, i]
    wc = w[j, i]
    # compact edge terms (r+ / r and r- / r weights axisymmetric)
    ep = one
    em = one
    ri = one
    if axisymmetric == 1:
        ri = h.dtype(i)
        ep = (ri + h.dtype(0.5)) / ri
        em = (ri - h.dtype(0.5)) / ri
    au = ih2 * (ep * (u[j, i + 1] - uc) + em * (u[j, i - 1] - uc) + k2 * (u[j + 1, i] - two * uc + u[j - 1, i]))
    aw = ih2 * (k2 * (ep * (w[j, i + 1] - wc) + em * (w[j, i - 1] - wc)) + w[j + 1, i] - two * wc + w[j - 1, i])
    # node gradients
    r = ri * h
    zero = h.dtype(0.0)
    hoop_m = zero
    hoop_c = zero
    hoop_p = zero
    hoop_up = zero
    hoop_dn = zero
    if axisymmetric == 1:
        hoop_m = u[j, i - 1] / (r - h)
        hoop_c = uc / r
        hoop_p = u[j, i + 1] / (r + h)
        hoop_up = u[j - 1, i] / r
        hoop_dn = u[j + 1, i] / r
    gzw_m = (w[j + 1, i - 1] - w[j - 1, i - 1]) * i2h
    gzw_c = (w[j + 1, i] - w[j - 1, i]) * i2h
    gzw_p = (w[j + 1, i + 1] - w[j - 1, i + 1]) * i2h
    gzu_m = (u[j + 1, i - 1] - u[j - 1, i - 1]) * i2h
    gzu_c = (u[j + 1, i] - u[j - 1, i]) * i2h
    gzu_p = (u[j + 1, i + 1] - u[j - 1, i + 1]) * i2h
    gru_c = radial_gradient(u, j, i, axisymmetric, h)
    gru_up = radial_gradient(u, j - 1, i, axisymmetric, h)
    gru_dn = radial_gradient(u, j + 1, i, axisymmetric, h)
    grw_up = radial_gradient(w, j - 1, i, axisymmetric, h)
    grw_dn = radial_gradient(w, j + 1, i, axisymmetric, h)
    au = au + lam * radial_divergence(gzw_m + hoop_m, gzw_c + hoop_c, gzw_p + hoop_p, i, axisymmetric, h)
    au = au + k2 * (grw_dn - grw_up) * i2h - g * (hoop_c + lam * (gru_c + gzw_c)) / r
    aw = aw + lam * ((gru_dn + hoop_dn) - (gru_up + hoop_up)) * i2h
    aw = aw + k2 * radial_divergence(gzu_m, gzu_c, gzu_p, i, axisymmetric, h)
    return au, aw


@wp.kernel
def advance_displacement(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    u_prev: wp.array2d(dtype=Any),
    w_prev: wp.array2d(dtype=Any),
    k2: Any,
    h: Any,
    dt2: Any,
    axisymmetric: int,
    mirror: int,
    bottom_free: int,
    layer_i: int,
    layer_j: int,
    layer_cells: Any,
    layer_gamma: Any,
    first_row: int,
):
    # u, w: level n; u_prev, w_prev: level n-1 in, level n+1 out (in place); launched over a block of rows
    # from first_row (each node reads level n around it and only its own level n-1: blocks are independent).
    # Absorbing layer beyond column layer_i / row layer_j: u_tt + gamma u_t = a with
    # gamma dt / 2 = layer_gamma (d / layer_cells)^2 (d in cells; corners add), centred in time:
    #     u^{n+1} = (2 u^n - (1 - g) u^{n-1} + dt^2 a) / (1 + g),   g = gamma dt / 2
    jb, i = wp.tid()
    j = first_row + jb
    ny = u.shape[0]
    nx = u.shape[1]
    if is_fixed(j, i, ny, nx, mirror, bottom_free):
        return
    two = h.dtype(2.0)
    m = row_mass(j, ny, bottom_free, h)
    if m == h.dtype(0.0):
        # massless face: extrapolated first guess, solved by the surface sweeps
        u_prev[j, i] = two * u[j, i] - u_prev[j, i]
        w_prev[j, i] = two * w[j, i] - w_prev[j, i]
        return
    au = h.dtype(0.0)
    aw = h.dtype(0.0)
    if j >= 2 and j <= ny - 3 and i >= 2 and i <= nx - 3:
        au, aw = interior_acceleration(u, w, j, i, k2, h, axisymmetric)
    else:
        fu, fw = nodal_force(u, w, j, i, k2, h, axisymmetric, mirror, bottom_free)
        m = m * lateral_weight(i, h, axisymmetric)
        au = fu / m
        aw = fw / m
    if i >= layer_i or j >= layer_j:
        one = h.dtype(1.0)
        di = wp.max(h.dtype(i - layer_i), h.dtype(0.0)) / layer_cells
        dj = wp.max(h.dtype(j - layer_j), h.dtype(0.0)) / layer_cells
        g = layer_gamma * (di * di + dj * dj)
        u_prev[j, i] = (two * u[j, i] - (one - g) * u_prev[j, i] + dt2 * au) / (one + g)
        w_prev[j, i] = (two * w[j, i] - (one - g) * w_prev[j, i] + dt2 * aw) / (one + g)
        return
    u_prev[j, i] = two * u[j, i] - u_prev[j, i] + dt2 * au
    w_prev[j, i] = two * w[j, i] - w_prev[j, i] + dt2 * aw
