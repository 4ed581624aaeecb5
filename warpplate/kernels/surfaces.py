"""Free faces: the discretised surface conditions dE/du_s = applied force, one red-black Gauss-Seidel sweep.

A face node is massless (see ``elastodynamics``), so at every time level its displacement satisfies
    F_s(u) + f_s = 0,      F = -dE/du (one-sided difference into the body, central along the face),
with f_s the applied force: f_w = -sigma * A_i on the top (sigma = prescribed normal stress, tension positive,
A_i the node's surface measure), zero shear, zero on a free bottom. Where the top normal displacement is
prescribed (contact), w_s is set and only the shear condition is solved for u_s. The Gauss-Seidel update is
    u_s <- u_s + omega (F_s + f_s) / K_ss
with K_ss the diagonal stiffness and omega the over-relaxation (omega = 1: plain Gauss-Seidel). Nodes of one
colour (i even / odd) do not interact, so a colour is one launch, and the red-black ordering is consistently
ordered, so Young's optimal omega = 2 / (1 + sqrt(1 - rho_J^2)) applies (rho_J: Jacobi spectral radius).
"""

from typing import Any

import warp as wp

from .elastodynamics import lateral_weight, nodal_force

TRACTION = wp.constant(0)  # top_mode: prescribed normal traction, zero shear
DISPLACEMENT = wp.constant(1)  # top_mode: prescribed normal displacement, zero shear


@wp.func
def face_row(side: int, ny: int):
    if side == 0:
        return 0
    return ny - 1


@wp.kernel
def sweep_faces(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    top_mode: wp.array(dtype=wp.int32),
    top_value: wp.array(dtype=Any),
    diag_u: wp.array2d(dtype=Any),
    diag_w: wp.array2d(dtype=Any),
    k2: Any,
    h: Any,
    axisymmetric: int,
    mirror: int,
    bottom_free: int,
    omega: Any,
    color: int,
    track: int,
    change: wp.array(dtype=Any),
):
    # launched over (number of free faces, nx); side 0 = top, side 1 = free bottom; with track = 1 the largest
    # change and the largest face displacement are accumulated in change (zeroed by the caller)
    side, i = wp.tid()
    ny = u.shape[0]
    nx = u.shape[1]
    if (i % 2) != color or i == nx - 1 or (i == 0 and mirror == 0):
        return
    j = face_row(side, ny)
    u_old = u[j, i]
    w_old = w[j, i]
    mode = TRACTION
    load = h.dtype(0.0)
    if side == 0:
        mode = top_mode[i]
        if mode == TRACTION:
            load = -top_value[i] * lateral_weight(i, h, axisymmetric)
        else:
            w[j, i] = top_value[i]
    if i > 0:
        fu, fw = nodal_force(u, w, j, i, k2, h, axisymmetric, mirror, bottom_free)
        u[j, i] = u_old + omega * fu / diag_u[side, i]
    if mode == TRACTION:
        fu, fw = nodal_force(u, w, j, i, k2, h, axisymmetric, mirror, bottom_free)
        w[j, i] = w_old + omega * (fw + load) / diag_w[side, i]
    if track == 1:
        du = wp.abs(u[j, i] - u_old)
        dw = wp.abs(w[j, i] - w_old)
        wp.atomic_max(change, 0, wp.max(du, dw))
        wp.atomic_max(change, 1, wp.max(wp.abs(u[j, i]), wp.abs(w[j, i])))


@wp.kernel
def face_force(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    k2: Any,
    h: Any,
    axisymmetric: int,
    mirror: int,
    bottom_free: int,
    out_u: wp.array2d(dtype=Any),
    out_w: wp.array2d(dtype=Any),
):
    # F = -dE/du at the face nodes (diagonal probing; reactions under a prescribed displacement)
    side, i = wp.tid()
    ny = u.shape[0]
    nx = u.shape[1]
    if i == nx - 1 or (i == 0 and mirror == 0):
        return
    j = face_row(side, ny)
    fu, fw = nodal_force(u, w, j, i, k2, h, axisymmetric, mirror, bottom_free)
    out_u[side, i] = fu
    out_w[side, i] = fw
