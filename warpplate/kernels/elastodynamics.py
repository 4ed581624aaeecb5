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

import functools
from typing import Any

import warp as wp

from .control import skipped

wp.set_module_options({"enable_backward": False})  # no adjoints: compile the forward kernels only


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
def interior_acceleration(ua: Any, ub: Any, uc_: Any, wa: Any, wb: Any, wc_: Any,
                          um: Any, uc: Any, up: Any, wm: Any, wc: Any, wq: Any,
                          da: Any, db: Any, dc: Any, ea: Any, eb: Any, ec: Any,
                          i: int, k2: Any, h: Any, axisymmetric: int):
    # F / m at an interior node (2 <= j <= ny-3, 2 <= i <= nx-3) from its 3 x 3 neighbourhood: u, w of the row
    # above (ua ub uc_ / wa wb wc_ = columns i-1, i, i+1), of its own row (um uc up / wm wc wq) and of the row
    # below (da db dc / ea eb ec); the same force as nodal_force, without branches and with three reciprocals
    # (q = g / i):
    #   Gr f = ((1 + q/2) f[i+1] - q f[i] - (1 - q/2) f[i-1]) / 2h,   D* X = ((1 + q/2) X+ + q X0 - (1 - q/2) X-) / 2h
    #   a_u = edges + lam D*(Gz w + g u/r) + mu dz(Gr w) - g/r (u/r + lam (Gr u + Gz w))
    #   a_w = edges + lam dz(Gr u + g u/r) + mu D*(Gz u)
    one = h.dtype(1.0)
    half = h.dtype(0.5)
    lam = one - h.dtype(2.0) * k2
    ih = one / h
    ih2 = ih * ih
    q = h.dtype(0.0)  # g / i: 1 / r in units of 1 / h, zero in plane strain
    qm = q
    qp = q
    if axisymmetric == 1:
        ri = h.dtype(i)
        q = one / ri
        qm = one / (ri - one)
        qp = one / (ri + one)
    ep = one + half * q
    em = one - half * q
    uu = ub
    ud = db
    wu = wb
    wd = eb
    # compact edge terms (r+ / r and r- / r weights axisymmetric)
    au = ih2 * (ep * (up - uc) + em * (um - uc) + k2 * (ud - h.dtype(2.0) * uc + uu))
    aw = ih2 * (k2 * (ep * (wq - wc) + em * (wm - wc)) + wd - h.dtype(2.0) * wc + wu)
    # u / r at the node and its neighbours (in units of 1 / h)
    hoop_m = qm * um
    hoop_c = q * uc
    hoop_p = qp * up
    # node gradients (times 2h)
    gzw_m = ea - wa
    gzw_c = wd - wu
    gzw_p = ec - wc_
    gzu_m = da - ua
    gzu_c = ud - uu
    gzu_p = dc - uc_
    gru_c = ep * up - q * uc - em * um
    gru_up = ep * uc_ - q * uu - em * ua
    gru_dn = ep * dc - q * ud - em * da
    grw_up = ep * wc_ - q * wu - em * wa
    grw_dn = ep * ec - q * wd - em * ea
    # lam D*(Gz w + g u/r): the hoop terms are 2 x (u/r) in the 2h units of the gradients
    div_m = half * gzw_m + hoop_m
    div_c = half * gzw_c + hoop_c
    div_p = half * gzw_p + hoop_p
    au = au + lam * ih2 * half * (ep * div_p + q * div_c - em * div_m)
    au = au + k2 * ih2 * half * half * (grw_dn - grw_up)
    au = au - ih2 * q * (hoop_c + lam * half * (gru_c + gzw_c))
    aw = aw + lam * ih2 * half * (half * (gru_dn - gru_up) + q * (ud - uu))
    aw = aw + k2 * ih2 * half * half * (ep * gzu_p + q * gzu_c - em * gzu_m)
    return au, aw


@wp.func
def flush_tiny(x: Any):
    # below the smallest normal float32 (1.2e-38) a value is set to 0: the exponentially small front of the waves
    # would otherwise be subnormal in float32, which the CPU computes far more slowly (docs/performance.md);
    # 1e-38 is some 35 orders of magnitude below any displacement the scheme resolves
    if wp.abs(x) < x.dtype(1.1754944e-38):
        return x.dtype(0.0)
    return x


@wp.func
def layer_damping(j: int, i: int, layer_i: int, layer_j: int, layer_cells: Any, layer_gamma: Any):
    # g = gamma dt / 2 of the absorbing layer beyond column layer_i / row layer_j: gamma dt / 2 = layer_gamma
    # (d / layer_cells)^2 (d in cells; corners add); zero outside the layer
    zero = layer_gamma.dtype(0.0)
    if i < layer_i and j < layer_j:
        return zero
    di = wp.max(layer_gamma.dtype(i - layer_i), zero) / layer_cells
    dj = wp.max(layer_gamma.dtype(j - layer_j), zero) / layer_cells
    return layer_gamma * (di * di + dj * dj)


@wp.func
def leapfrog(un: Any, u_old: Any, a: Any, dt2: Any, g: Any):
    # u^{n+1} = 2 u^n - u^{n-1} + dt^2 a; in the absorbing layer u_tt + gamma u_t = a centred in time:
    #   u^{n+1} = (2 u^n - (1 - g) u^{n-1} + dt^2 a) / (1 + g),   g = gamma dt / 2 (layer_damping)
    two = a.dtype(2.0)
    if g == a.dtype(0.0):
        return flush_tiny(two * un - u_old + dt2 * a)
    one = a.dtype(1.0)
    return flush_tiny((two * un - (one - g) * u_old + dt2 * a) / (one + g))


@wp.func
def row_values(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), j: int, i: int):
    # u and w of row j at columns i - 1, i, i + 1
    return u[j, i - 1], u[j, i], u[j, i + 1], w[j, i - 1], w[j, i], w[j, i + 1]


@wp.func
def interior_update(ua: Any, ub: Any, uc_: Any, wa: Any, wb: Any, wc_: Any,
                    um: Any, uc: Any, up: Any, wm: Any, wc: Any, wq: Any,
                    da: Any, db: Any, dc: Any, ea: Any, eb: Any, ec: Any, uo: Any, wo: Any,
                    j: int, i: int, k2: Any, h: Any, dt2: Any, axisymmetric: int,
                    layer_i: int, layer_j: int, layer_cells: Any, layer_gamma: Any):
    # u^{n+1}, w^{n+1} of interior node (j, i) from its 3 x 3 neighbourhood of level n (interior_acceleration's
    # order) and its level n-1 (uo, wo): the leapfrog, damped in the absorbing layer
    au, aw = interior_acceleration(ua, ub, uc_, wa, wb, wc_, um, uc, up, wm, wc, wq, da, db, dc, ea, eb, ec,
                                   i, k2, h, axisymmetric)
    g = layer_damping(j, i, layer_i, layer_j, layer_cells, layer_gamma)
    return leapfrog(uc, uo, au, dt2, g), leapfrog(wc, wo, aw, dt2, g)


@wp.func
def interior_node(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), u_prev: wp.array2d(dtype=Any),
                  w_prev: wp.array2d(dtype=Any), j: int, i: int, k2: Any, h: Any, dt2: Any, axisymmetric: int,
                  layer_i: int, layer_j: int, layer_cells: Any, layer_gamma: Any, damped: int):
    # one interior node, level n-1 -> n+1 in place: advance_interior's update of a node without the march.
    # damped = 0 (a constant at the call): the caller knows the node to lie outside the absorbing layer, where
    # its damping is zero (layer_damping), and the leapfrog's undamped branch is all that is compiled
    ua, ub, uc_, wa, wb, wc_ = row_values(u, w, j - 1, i)
    um, uc, up, wm, wc, wq = row_values(u, w, j, i)
    da, db, dc, ea, eb, ec = row_values(u, w, j + 1, i)
    uo = u_prev[j, i]
    wo = w_prev[j, i]
    u_new = uo
    w_new = wo
    if damped == 1:
        u_new, w_new = interior_update(ua, ub, uc_, wa, wb, wc_, um, uc, up, wm, wc, wq, da, db, dc, ea, eb, ec,
                                       uo, wo, j, i, k2, h, dt2, axisymmetric, layer_i, layer_j, layer_cells,
                                       layer_gamma)
    else:
        au, aw = interior_acceleration(ua, ub, uc_, wa, wb, wc_, um, uc, up, wm, wc, wq, da, db, dc, ea, eb, ec,
                                       i, k2, h, axisymmetric)
        u_new = leapfrog(uc, uo, au, dt2, h.dtype(0.0))
        w_new = leapfrog(wc, wo, aw, dt2, h.dtype(0.0))
    u_prev[j, i] = u_new
    w_prev[j, i] = w_new


PREFETCH_L2 = """
#if defined(__CUDA_ARCH__)
asm volatile("prefetch.global.L2 [%0];" :: "l"(wp::address(a, j, i)));
#endif
"""


@wp.func_native(PREFETCH_L2)
def prefetch_l2(a: wp.array2d(dtype=wp.float32), j: int, i: int):
    # CUDA: the line of a[j, i] fetched into L2 (no register waits for it); the CPU: nothing
    ...


@wp.func_native(PREFETCH_L2)
def prefetch_l2(a: wp.array2d(dtype=wp.float64), j: int, i: int):
    # the float64 overload
    ...


@wp.func
def prefetch_rows(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), u_prev: wp.array2d(dtype=Any),
                  w_prev: wp.array2d(dtype=Any), jp: int, i: int):
    # the lines of node (jp, i) of level n and of (jp - 1, i) of level n-1 fetched into L2 (prefetch_l2)
    prefetch_l2(u, jp, i)
    prefetch_l2(w, jp, i)
    prefetch_l2(u_prev, jp - 1, i)
    prefetch_l2(w_prev, jp - 1, i)


@wp.func
def march_rows(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), u_prev: wp.array2d(dtype=Any),
               w_prev: wp.array2d(dtype=Any), j0: int, j1: int, i: int, k2: Any, h: Any, dt2: Any,
               axisymmetric: int, layer_i: int, layer_j: int, layer_cells: Any, layer_gamma: Any, ahead: int,
               prefetch: int):
    # interior nodes (j0 .. j1-1, i), level n-1 -> n+1 in place, marching down the column with the 3 x 3
    # neighbourhood of level n in registers (three new values of u and of w a node). `ahead` (1 to 3, a
    # compile-time constant: ``march_kernel``) nodes of the column are loaded ahead of the node being updated, so
    # that their latency overlaps the work of the nodes before (the compiler cannot move a load above a store it
    # cannot prove to be to another array); rows past the grid's last are clamped to it (loaded, never used).
    # `prefetch` (a compile-time constant; 0: none): at node j the lines of node j + prefetch (level n) and
    # j + prefetch - 1 (level n-1) are fetched into L2 ahead of their loads, which then wait for L2, not for
    # the DRAM, with no register held for them (CUDA; nothing on the CPU)
    last = u.shape[0] - 1
    zero = h.dtype(0.0)
    ua, ub, uc_, wa, wb, wc_ = row_values(u, w, j0 - 1, i)
    um, uc, up, wm, wc, wq = row_values(u, w, j0, i)
    da, db, dc, ea, eb, ec = row_values(u, w, j0 + 1, i)
    uo = u_prev[j0, i]
    wo = w_prev[j0, i]
    # the nodes ahead: rows j + 2 (n*, m*) and j + 3 (p*, q*) of level n, rows j + 1 and j + 2 of level n-1
    na, nb, nc, ma, mb, mc, uo_n, wo_n = zero, zero, zero, zero, zero, zero, zero, zero
    pa, pb, pc, qa, qb, qc, uo_p, wo_p = zero, zero, zero, zero, zero, zero, zero, zero
    if ahead >= 2:
        na, nb, nc, ma, mb, mc = row_values(u, w, wp.min(j0 + 2, last), i)
        uo_n = u_prev[j0 + 1, i]
        wo_n = w_prev[j0 + 1, i]
    if ahead == 3:
        pa, pb, pc, qa, qb, qc = row_values(u, w, wp.min(j0 + 3, last), i)
        uo_p = u_prev[wp.min(j0 + 2, last), i]
        wo_p = w_prev[wp.min(j0 + 2, last), i]
    for j in range(j0, j1):
        if prefetch > 0:
            prefetch_rows(u, w, u_prev, w_prev, wp.min(j + prefetch, last), i)
        u_new, w_new = interior_update(ua, ub, uc_, wa, wb, wc_, um, uc, up, wm, wc, wq, da, db, dc, ea, eb, ec,
                                       uo, wo, j, i, k2, h, dt2, axisymmetric, layer_i, layer_j, layer_cells,
                                       layer_gamma)
        ua, ub, uc_, wa, wb, wc_ = um, uc, up, wm, wc, wq
        um, uc, up, wm, wc, wq = da, db, dc, ea, eb, ec
        if ahead == 1:
            da, db, dc, ea, eb, ec = row_values(u, w, j + 2, i)
            uo = u_prev[j + 1, i]
            wo = w_prev[j + 1, i]
        else:
            da, db, dc, ea, eb, ec, uo, wo = na, nb, nc, ma, mb, mc, uo_n, wo_n
            if ahead == 2:
                na, nb, nc, ma, mb, mc = row_values(u, w, wp.min(j + 3, last), i)
                uo_n = u_prev[wp.min(j + 2, last), i]
                wo_n = w_prev[wp.min(j + 2, last), i]
            else:
                na, nb, nc, ma, mb, mc, uo_n, wo_n = pa, pb, pc, qa, qb, qc, uo_p, wo_p
                pa, pb, pc, qa, qb, qc = row_values(u, w, wp.min(j + 4, last), i)
                uo_p = u_prev[wp.min(j + 3, last), i]
                wo_p = w_prev[wp.min(j + 3, last), i]
        u_prev[j, i] = u_new
        w_prev[j, i] = w_new


def prefetch_allowed(prefetch: int) -> bool:
    # the march's L2 prefetch distance in rows: 0 (none) or 2 to 64 (``march_kernel``)
    return prefetch == 0 or 2 <= prefetch <= 64


@wp.func
def thread_rows(jb: int, first_row: int, last_row: int, rows: int, lead_groups: int, lead_rows: int):
    # rows [j0, j1) of the march's thread row jb: the first lead_groups thread rows `lead_rows` rows each (the
    # launch's first blocks, dispatched first: ``Solver.interior_lead``), the rest `rows` rows each
    j0 = first_row + jb * lead_rows
    n = lead_rows
    if jb >= lead_groups:
        j0 = first_row + lead_groups * lead_rows + (jb - lead_groups) * rows
        n = rows
    return j0, wp.min(j0 + n, last_row)


@functools.cache
def march_kernel(ahead: int, max_registers: int = 0, prefetch: int = 0):
    """The interior update (``march_rows``) with ``ahead`` (1 to 3) nodes a thread loaded ahead, the lines of
    the node ``prefetch`` rows ahead fetched into L2 (0: none; 2 to 64), and on CUDA at most ``max_registers``
    registers a thread (``__maxnreg__``; the compiler spills what does not fit; 0: the compiler's count; ignored
    on the CPU): a module of its own for each."""
    if ahead not in (1, 2, 3):
        raise ValueError(f"ahead = {ahead}: allowed 1, 2 or 3 nodes")
    if not prefetch_allowed(prefetch):
        raise ValueError(f"prefetch = {prefetch}: allowed 0 (none) or 2 to 64 rows ahead")

    def advance_interior(pu: wp.uint64, pw: wp.uint64, pu_prev: wp.uint64, pw_prev: wp.uint64, ny: int, nx: int,
                         k2: Any, h: Any, dt2: Any, axisymmetric: int, layer_i: int, layer_j: int,
                         layer_cells: Any, layer_gamma: Any, first_row: int, last_row: int, rows: int,
                         lead_groups: int, lead_rows: int, ctl: wp.array(dtype=wp.int32), slot: int):
        # the interior nodes (2 <= j <= ny-3, 2 <= i <= nx-3) of rows [first_row, last_row), level n-1 -> n+1 in
        # place (u, w: level n; u_prev, w_prev: level n-1 in, n+1 out), launched over (ceil((last_row -
        # first_row) / rows), columns - 2) from column 2 (with a lead: lead_groups + the rest's thread rows,
        # ``thread_rows``): each thread marches down `rows` rows of its column (``march_rows``). Each node reads
        # level n around it and only its own level n-1, so blocks of rows are independent. The four ny x nx
        # arrays (contiguous) come as pointers and are made here with one shape: they share one row stride and a
        # known column step, so a row's address serves all four and the neighbours are constant offsets (fewer
        # instructions and registers than four arrays' own strides)
        if skipped(ctl, slot):  # (a step after the device stopped)
            return
        jb, ib = wp.tid()
        j0, j1 = thread_rows(jb, first_row, last_row, rows, lead_groups, lead_rows)
        march_rows(wp.array(ptr=pu, shape=(ny, nx), dtype=type(h)), wp.array(ptr=pw, shape=(ny, nx), dtype=type(h)),
                   wp.array(ptr=pu_prev, shape=(ny, nx), dtype=type(h)),
                   wp.array(ptr=pw_prev, shape=(ny, nx), dtype=type(h)), j0, j1, 2 + ib,
                   k2, h, dt2, axisymmetric, layer_i, layer_j, layer_cells, layer_gamma, wp.static(ahead),
                   wp.static(prefetch))

    return wp.kernel(advance_interior, module="unique", enable_backward=False,
                     cuda_max_registers=max_registers or None)


@wp.func
def pair_values(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), u2: wp.array2d(dtype=Any),
                w2: wp.array2d(dtype=Any), j: int, i: int):
    # u and w of row j at columns i - 1, i, i + 1, i + 2 (i even): columns i, i + 1 as one two-value load of the
    # same row seen as pairs (u2, w2), the two beside as single values
    a = u2[j, i // 2]
    b = w2[j, i // 2]
    return u[j, i - 1], a[0], a[1], u[j, i + 2], w[j, i - 1], b[0], b[1], w[j, i + 2]


@wp.func
def march_pairs(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), u2: wp.array2d(dtype=Any),
                w2: wp.array2d(dtype=Any), u_prev: wp.array2d(dtype=Any), w_prev: wp.array2d(dtype=Any),
                u_prev2: wp.array2d(dtype=Any), w_prev2: wp.array2d(dtype=Any), j0: int, j1: int, i: int,
                both: int, k2: Any, h: Any, dt2: Any, axisymmetric: int, layer_i: int, layer_j: int,
                layer_cells: Any, layer_gamma: Any, prefetch: int):
    # march_rows for the two columns i, i + 1 (i even) of one thread, each row's values of both as one load of
    # twice the width (u2 .. w_prev2: the arrays' rows as pairs), the node one row ahead loaded (march_rows'
    # ahead = 1); each node's update is interior_update with its own 3 x 3 neighbourhood, as march_rows'.
    # both == 0: column i + 1 is not the thread's (the last of an odd width), only column i is written
    ua, ub, uc, ud, wa, wb, wc, wd = pair_values(u, w, u2, w2, j0 - 1, i)
    ma, mb, mc, md, na, nb, nc, nd = pair_values(u, w, u2, w2, j0, i)
    da, db, dc, dd, ea, eb, ec, ed = pair_values(u, w, u2, w2, j0 + 1, i)
    uo = u_prev2[j0, i // 2]
    wo = w_prev2[j0, i // 2]
    last = u.shape[0] - 1
    for j in range(j0, j1):
        if prefetch > 0:
            prefetch_rows(u, w, u_prev, w_prev, wp.min(j + prefetch, last), i)
        u0, w0 = interior_update(ua, ub, uc, wa, wb, wc, ma, mb, mc, na, nb, nc, da, db, dc, ea, eb, ec,
                                 uo[0], wo[0], j, i, k2, h, dt2, axisymmetric, layer_i, layer_j, layer_cells,
                                 layer_gamma)
        u1, w1 = interior_update(ub, uc, ud, wb, wc, wd, mb, mc, md, nb, nc, nd, db, dc, dd, eb, ec, ed,
                                 uo[1], wo[1], j, i + 1, k2, h, dt2, axisymmetric, layer_i, layer_j, layer_cells,
                                 layer_gamma)
        ua, ub, uc, ud, wa, wb, wc, wd = ma, mb, mc, md, na, nb, nc, nd
        ma, mb, mc, md, na, nb, nc, nd = da, db, dc, dd, ea, eb, ec, ed
        da, db, dc, dd, ea, eb, ec, ed = pair_values(u, w, u2, w2, j + 2, i)
        uo = u_prev2[j + 1, i // 2]
        wo = w_prev2[j + 1, i // 2]
        if both == 1:
            u_prev2[j, i // 2] = type(uo)(u0, u1)
            w_prev2[j, i // 2] = type(wo)(w0, w1)
        else:
            u_prev[j, i] = u0
            w_prev[j, i] = w0


@functools.cache
def march_pairs_kernel(precision: str, prefetch: int = 0):
    """The interior update two columns a thread (``march_pairs``), for grids of an even number of columns (each
    row's pairs then start at an even index: two-value loads aligned), the lines ``prefetch`` rows ahead fetched
    into L2 (0: none; 2 to 64): a module of its own for each precision and prefetch. The same nodes, arithmetic
    and arguments as ``march_kernel``'s with one node ahead, and the interior's width after its rows."""
    if not prefetch_allowed(prefetch):
        raise ValueError(f"prefetch = {prefetch}: allowed 0 (none) or 2 to 64 rows ahead")
    scalar = {"float32": wp.float32, "float64": wp.float64}[precision]
    pair = wp.types.vector(2, scalar)

    def advance_interior_pairs(pu: wp.uint64, pw: wp.uint64, pu_prev: wp.uint64, pw_prev: wp.uint64, ny: int,
                               nx: int, k2: scalar, h: scalar, dt2: scalar, axisymmetric: int, layer_i: int,
                               layer_j: int, layer_cells: scalar, layer_gamma: scalar, first_row: int,
                               last_row: int, rows: int, lead_groups: int, lead_rows: int, width: int,
                               ctl: wp.array(dtype=wp.int32), slot: int):
        # advance_interior over (ceil((last_row - first_row) / rows), ceil(width / 2)) threads (with a lead, as
        # advance_interior's): thread (jb, ib) marches columns 2 + 2 ib and 3 + 2 ib (the second only while
        # < 2 + width) down its rows (``thread_rows``); nx even
        if skipped(ctl, slot):  # (a step after the device stopped)
            return
        jb, ib = wp.tid()
        j0, j1 = thread_rows(jb, first_row, last_row, rows, lead_groups, lead_rows)
        i = 2 + 2 * ib
        both = 0
        if i + 1 < 2 + width:
            both = 1
        march_pairs(wp.array(ptr=pu, shape=(ny, nx), dtype=scalar), wp.array(ptr=pw, shape=(ny, nx), dtype=scalar),
                    wp.array(ptr=pu, shape=(ny, nx // 2), dtype=pair),
                    wp.array(ptr=pw, shape=(ny, nx // 2), dtype=pair),
                    wp.array(ptr=pu_prev, shape=(ny, nx), dtype=scalar),
                    wp.array(ptr=pw_prev, shape=(ny, nx), dtype=scalar),
                    wp.array(ptr=pu_prev, shape=(ny, nx // 2), dtype=pair),
                    wp.array(ptr=pw_prev, shape=(ny, nx // 2), dtype=pair), j0, j1, i,
                    both, k2, h, dt2, axisymmetric, layer_i, layer_j, layer_cells, layer_gamma,
                    wp.static(prefetch))

    return wp.kernel(advance_interior_pairs, module="unique", enable_backward=False)


@wp.kernel
def advance_interior_rows(pu: wp.uint64, pw: wp.uint64, pu_prev: wp.uint64, pw_prev: wp.uint64, ny: int, nx: int,
                          k2: Any, h: Any, dt2: Any, axisymmetric: int, layer_i: int, layer_j: int,
                          layer_cells: Any, layer_gamma: Any, first_row: int, width: int,
                          ctl: wp.array(dtype=wp.int32), slot: int):
    # the CPU's interior update: thread t updates row first_row + t from column 2 over `width` columns, level
    # n-1 -> n+1 in place (``interior_node``, the march's arithmetic). Along a row the values are contiguous and
    # each loop is a plain counted `while`, which the CPU compiler vectorises (a `for` over `range` it does not:
    # Warp's range iterator allows either sign of step, so the compiler finds no induction variable): first the
    # columns before the absorbing layer (i < layer_i on rows j < layer_j: no damping, none computed), then the
    # rest. The four arrays come as pointers with one shape, as the march's (``march_kernel``)
    if skipped(ctl, slot):  # (a step after the device stopped)
        return
    j = first_row + wp.tid()
    u = wp.array(ptr=pu, shape=(ny, nx), dtype=type(h))
    w = wp.array(ptr=pw, shape=(ny, nx), dtype=type(h))
    u_prev = wp.array(ptr=pu_prev, shape=(ny, nx), dtype=type(h))
    w_prev = wp.array(ptr=pw_prev, shape=(ny, nx), dtype=type(h))
    i = int(2)
    end = 2 + width
    free = i  # the end of the undamped columns
    if j < layer_j:
        free = wp.max(i, wp.min(end, layer_i))
    while i < free:
        interior_node(u, w, u_prev, w_prev, j, i, k2, h, dt2, axisymmetric, layer_i, layer_j, layer_cells,
                      layer_gamma, 0)
        i += 1
    while i < end:
        interior_node(u, w, u_prev, w_prev, j, i, k2, h, dt2, axisymmetric, layer_i, layer_j, layer_cells,
                      layer_gamma, 1)
        i += 1


@wp.func
def edge_node(k: int, rows: int, cols: int, ny: int, nx: int):
    # the k-th node of the box rows x cols outside the interior [2, ny-2) x [2, nx-2): the top rows 0, 1, the
    # bottom rows from ny-2, then the columns 0, 1 and those from nx-2 of the rows in between
    top = wp.min(rows, 2) * cols
    if k < top:
        return k / cols, k % cols
    k = k - top
    j_bottom = wp.max(2, ny - 2)
    bottom = wp.max(0, rows - j_bottom) * cols
    if k < bottom:
        return j_bottom + k / cols, k % cols
    k = k - bottom
    left = wp.min(cols, 2)
    i_right = wp.max(2, nx - 2)
    per_row = left + wp.max(0, cols - i_right)
    c = k % per_row
    i = c
    if c >= left:
        i = i_right + c - left
    return 2 + k / per_row, i


@wp.func
def edge_index(j: int, i: int, ny: int, nx: int):
    # the position of edge node (j, i) in edge_node's order over the whole grid (rows = ny, cols = nx): the row
    # of the probed stencil (Solver._edge_stencil) that serves the node in every box
    if j < 2:
        return j * nx + i
    j_bottom = wp.max(2, ny - 2)
    top = 2 * nx
    if j >= j_bottom:
        return top + (j - j_bottom) * nx + i
    left = wp.min(nx, 2)
    i_right = wp.max(2, nx - 2)
    c = i
    if i >= i_right:
        c = left + i - i_right
    return top + (ny - j_bottom) * nx + (j - 2) * (left + wp.max(0, nx - i_right)) + c


@wp.func
def stencil_row(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), stencil: wp.array2d(dtype=Any), s: int, j: int,
                i: int, dj: int):
    # the part of the probed force (Solver._edge_stencil) at edge node s = (j, i) from row j + dj, columns i - 1 .. i + 1:
    #   a_u = sum S[k, s] u + S[9 + k, s] w,   a_w = sum S[18 + k, s] u + S[27 + k, s] w,   k = 3 (dj + 1) + di + 1
    # (indices clamped into the grid: the coefficients of nodes beyond it are zero); all loads independent
    ny = u.shape[0]
    nx = u.shape[1]
    jj = wp.min(wp.max(j + dj, 0), ny - 1)
    au = stencil.dtype(0.0)
    aw = stencil.dtype(0.0)
    for di in range(-1, 2):
        ii = wp.min(wp.max(i + di, 0), nx - 1)
        k = 3 * (dj + 1) + di + 1
        a = u[jj, ii]
        b = w[jj, ii]
        au = au + stencil[k, s] * a + stencil[9 + k, s] * b
        aw = aw + stencil[18 + k, s] * a + stencil[27 + k, s] * b
    return au, aw


@wp.func
def edge_update(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), u_prev: wp.array2d(dtype=Any),
                w_prev: wp.array2d(dtype=Any), stencil: wp.array2d(dtype=Any), dt2: Any, mirror: int,
                bottom_free: int, layer_i: int, layer_j: int, layer_cells: Any, layer_gamma: Any, j: int, i: int):
    # edge node (j, i), level n-1 -> n+1 in place: a = F / m from the probed 3 x 3 stencil of the general force
    # (faces, axis, edges); the massless faces get an extrapolated first guess
    ny = u.shape[0]
    nx = u.shape[1]
    if is_fixed(j, i, ny, nx, mirror, bottom_free):
        return
    if j == 0 or (j == ny - 1 and bottom_free == 1):
        # massless face: extrapolated first guess, solved by the surface sweeps
        u_prev[j, i] = dt2.dtype(2.0) * u[j, i] - u_prev[j, i]
        w_prev[j, i] = dt2.dtype(2.0) * w[j, i] - w_prev[j, i]
        return
    s = edge_index(j, i, ny, nx)
    au, aw = stencil_row(u, w, stencil, s, j, i, -1)
    bu, bw = stencil_row(u, w, stencil, s, j, i, 0)
    cu, cw = stencil_row(u, w, stencil, s, j, i, 1)
    g = layer_damping(j, i, layer_i, layer_j, layer_cells, layer_gamma)
    u_prev[j, i] = leapfrog(u[j, i], u_prev[j, i], au + bu + cu, dt2, g)
    w_prev[j, i] = leapfrog(w[j, i], w_prev[j, i], aw + bw + cw, dt2, g)


@wp.kernel
def advance_edges(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    u_prev: wp.array2d(dtype=Any),
    w_prev: wp.array2d(dtype=Any),
    stencil: wp.array2d(dtype=Any),
    dt2: Any,
    mirror: int,
    bottom_free: int,
    layer_i: int,
    layer_j: int,
    layer_cells: Any,
    layer_gamma: Any,
    rows: int,
    cols: int,
    edges: int,
    first: int,
    k2: Any,
    h: Any,
    axisymmetric: int,
    ctl: wp.array(dtype=wp.int32),
    slot: int,
):
    # the `edges` nodes of the box rows x cols that advance_interior does not update (``edge_node``), from node
    # `first` on (``edge_update``; before it: advance_edge_rows, the CPU's). Threads from `edges` on: row 2 from
    # column 2 (``interior_node``; a two-stream step, Solver.overlapped, whose face stress reads row 2)
    if skipped(ctl, slot):
        return
    k = first + wp.tid()
    if k >= edges:
        interior_node(u, w, u_prev, w_prev, 2, 2 + k - edges, k2, h, dt2, axisymmetric, layer_i, layer_j,
                      layer_cells, layer_gamma, 1)
        return
    j, i = edge_node(k, rows, cols, u.shape[0], u.shape[1])
    edge_update(u, w, u_prev, w_prev, stencil, dt2, mirror, bottom_free, layer_i, layer_j, layer_cells,
                layer_gamma, j, i)


@wp.kernel
def advance_edge_rows(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    u_prev: wp.array2d(dtype=Any),
    w_prev: wp.array2d(dtype=Any),
    stencil: wp.array2d(dtype=Any),
    dt2: Any,
    mirror: int,
    bottom_free: int,
    layer_i: int,
    layer_j: int,
    layer_cells: Any,
    layer_gamma: Any,
    rows: int,
    cols: int,
    ctl: wp.array(dtype=wp.int32),
    slot: int,
):
    # the CPU's update of the box's whole edge rows (the top rows 0, 1 and the bottom rows from ny - 2: the first
    # nodes of ``edge_node``'s order), one row a thread along its `cols` nodes (``edge_update``): one thread's
    # loop where advance_edges would run a thread a node (its index arithmetic and the launch's per-thread work)
    if skipped(ctl, slot):
        return
    t = wp.tid()
    top = wp.min(rows, 2)
    j = t
    if t >= top:
        j = wp.max(2, u.shape[0] - 2) + t - top
    i = int(0)
    while i < cols:
        edge_update(u, w, u_prev, w_prev, stencil, dt2, mirror, bottom_free, layer_i, layer_j, layer_cells,
                    layer_gamma, j, i)
        i += 1


@wp.kernel
def edge_force(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    k2: Any,
    h: Any,
    axisymmetric: int,
    mirror: int,
    bottom_free: int,
    out: wp.array2d(dtype=Any),
):
    # F = -dE/du (nodal_force) at the edge nodes of the whole grid, out[0 (u) / 1 (w), edge_index]; fixed nodes
    # untouched: what Solver._edge_stencil probes, and the face reactions
    k = wp.tid()
    ny = u.shape[0]
    nx = u.shape[1]
    j, i = edge_node(k, ny, nx, ny, nx)
    if is_fixed(j, i, ny, nx, mirror, bottom_free):
        return
    fu, fw = nodal_force(u, w, j, i, k2, h, axisymmetric, mirror, bottom_free)
    out[0, k] = fu
    out[1, k] = fw


@wp.kernel
def far_field_edge(u_new: wp.array2d(dtype=Any), w_new: wp.array2d(dtype=Any), side: int,
                   ctl: wp.array(dtype=wp.int32), slot: int):
    # Outer edges of an axisymmetric half-space ended by an absorbing layer, instead of fixed ones: the static
    # field of a surface load decays like Boussinesq's, u and w homogeneous of degree -1 in (r, z), so
    # f(P) = lam f(lam P) exactly, with lam P on the first grid line inside (linear interpolation along it),
    # at level n+1 after the interior update. side 0: the right edge r = (nx-1) h (nodes j < ny-1), lam P on
    # column nx-2; side 1 (after side 0: the corner reads the right edge): the bottom z = (ny-1) h, lam P on
    # row ny-2 (u = 0 stays on the axis)
    if skipped(ctl, slot):
        return
    k = wp.tid()
    ny = u_new.shape[0]
    nx = u_new.shape[1]
    n = nx  # the edge's own coordinate runs along the other axis
    if side == 0:
        n = ny
    m = nx - 1
    if side == 1:
        m = ny - 1
    lam = u_new.dtype(m - 1) / u_new.dtype(m)
    s = lam * u_new.dtype(k)  # coordinate of lam P along the inner line
    k0 = wp.min(int(s), n - 2)
    t = s - u_new.dtype(k0)
    one = u_new.dtype(1.0)
    if side == 0:
        u_new[k, m] = lam * ((one - t) * u_new[k0, m - 1] + t * u_new[k0 + 1, m - 1])
        w_new[k, m] = lam * ((one - t) * w_new[k0, m - 1] + t * w_new[k0 + 1, m - 1])
    else:
        u_new[m, k] = lam * ((one - t) * u_new[m - 1, k0] + t * u_new[m - 1, k0 + 1])
        w_new[m, k] = lam * ((one - t) * w_new[m - 1, k0] + t * w_new[m - 1, k0 + 1])
