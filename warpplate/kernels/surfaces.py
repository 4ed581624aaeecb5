"""Free faces: the discretised surface conditions dE/du_s = applied force, solved by red-black Gauss-Seidel.

A face node is massless (see ``elastodynamics``), so at every time level its displacement satisfies
    F_s(u) + f_s = 0,      F = -dE/du (one-sided difference into the body, central along the face),
with f_s the applied force: f_w = -sigma * A_i on the top (sigma = prescribed normal stress, tension positive,
A_i the node's surface measure), zero shear, zero on a free bottom. Where the top normal displacement is
prescribed (contact), w_s is set and only the shear condition is solved for u_s. The Gauss-Seidel update is
    u_s <- u_s + omega (F_s + f_s) / K_ss
with K_ss the diagonal stiffness and omega the over-relaxation (omega = 1: plain Gauss-Seidel). F is linear and a
face node's force depends on the face values of its neighbours only (the one-sided depth difference and the
central lateral one meet no face node two away: the set-up checks it), so during a solve (the body fixed)
    F_s = body_s + sum_{|d| <= 1} dF_s/du_{s+d} u_{s+d} + dF_s/dw_{s+d} w_{s+d}
with the band dF/du the face row of the force's probed stencil (``Solver._edge_stencil``) and body_s its next row,
evaluated once per solve.
Nodes of one colour (i even / odd) do not interact, so a colour is one parallel pass, and the red-black ordering
is consistently ordered, so Young's optimal omega = 2 / (1 + sqrt(1 - rho_J^2)) applies (rho_J: Jacobi spectral
radius). All sweeps of a solve run in one block (``solve_faces``; ``sweep_to_tolerance`` is shared with the
contact search), the colours separated by block reductions.
"""

from typing import Any

import warp as wp

from .control import BOUNDARY_NOT_CONVERGED, ERROR, ERROR_STEP, STEP, STEP_SWEEPS, SWEEPS, close_step
from .elastodynamics import edge_index, lateral_weight, stencil_row

wp.set_module_options({"enable_backward": False})  # no adjoints: compile the forward kernels only

TRACTION = wp.constant(0)  # top_mode: prescribed normal traction, zero shear
DISPLACEMENT = wp.constant(1)  # top_mode: prescribed normal displacement, zero shear


@wp.func
def face_row(side: int, ny: int):
    if side == 0:
        return 0
    return ny - 1


BAND = 14  # band entries per face node: band[side, i, 6 out + 3 in + d + 1], out, in = 0 (u) / 1 (w), |d| <= 1,
# then the two relaxation factors
U_U = wp.constant(1)  # dF_u/du_i
W_U = wp.constant(7)  # dF_w/du_i
W_W = wp.constant(10)  # dF_w/dw_i
RELAX_U = wp.constant(12)  # omega / (dF_u/du_i) (zero where u_i is not swept)
RELAX_W = wp.constant(13)  # omega / (dF_w/dw_i)


@wp.func
def band_force(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), band: wp.array3d(dtype=Any), side: int, j: int,
               i: int, w_self: Any):
    # the face values' part of F at face node i (row j), both components from one load of the three nodes:
    #   sum_d dF/du[i+d] u[i+d] + dF/dw[i+d] w[i+d],  d = -1, 0, 1;  band[side, i, 6 out + 3 in + d + 1]
    # with w_self for w[j, i] (a prescribed value not yet written)
    nx = u.shape[1]
    uc = u[j, i]
    fu = band[side, i, 1] * uc + band[side, i, 4] * w_self
    fw = band[side, i, 7] * uc + band[side, i, 10] * w_self
    if i > 0:
        a = u[j, i - 1]
        b = w[j, i - 1]
        fu = fu + band[side, i, 0] * a + band[side, i, 3] * b
        fw = fw + band[side, i, 6] * a + band[side, i, 9] * b
    if i < nx - 1:
        a = u[j, i + 1]
        b = w[j, i + 1]
        fu = fu + band[side, i, 2] * a + band[side, i, 5] * b
        fw = fw + band[side, i, 8] * a + band[side, i, 11] * b
    return fu, fw


@wp.func
def face_body(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), stencil: wp.array2d(dtype=Any), mirror: int,
              body: wp.array3d(dtype=Any), side: int, i: int):
    # the part of F at face node i that the face values do not change during a surface solve: the probed
    # stencil's row next to the face (the face's own row is the band):
    #   body = sum_{|d| <= 1} dF/du[j', i+d] u[j', i+d] + dF/dw[j', i+d] w[j', i+d],   j' = 1 (top), ny - 2 (bottom)
    ny = u.shape[0]
    nx = u.shape[1]
    if i < nx - 1 and (i > 0 or mirror == 1):
        j = face_row(side, ny)
        fu, fw = stencil_row(u, w, stencil, edge_index(j, i, ny, nx), j, i, 1 - 2 * side)
        body[side, i, 0] = fu
        body[side, i, 1] = fw


@wp.kernel
def face_body_force(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    stencil: wp.array2d(dtype=Any),
    mirror: int,
    body: wp.array3d(dtype=Any),
):
    # face_body over (faces, columns), before a solve of wide faces (narrow ones: inside the solve's block)
    side, i = wp.tid()
    face_body(u, w, stencil, mirror, body, side, i)


@wp.func
def relax_face_node(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    top_mode: wp.array(dtype=wp.int32),
    top_value: wp.array(dtype=Any),
    band: wp.array3d(dtype=Any),
    body: wp.array3d(dtype=Any),
    h: Any,
    axisymmetric: int,
    side: int,
    i: int,
):
    # one Gauss-Seidel update of face node i (side 0 = top, 1 = free bottom): u_s <- u_s + omega (F_s + f_s) / K_ss
    # (K_ss = -dF_s/du_s; omega / K_ss set up in the band, RELAX_U and RELAX_W), u first, then w with F_w corrected for the new u_s. Loads only: returns the new
    # (u_s, w_s), the largest change (infinite if not finite) and the largest displacement of the node; the
    # caller stores them, so that the loads of the next node of the colour can be issued before
    ny = u.shape[0]
    j = face_row(side, ny)
    u_old = u[j, i]
    w_old = w[j, i]
    mode = TRACTION
    load = h.dtype(0.0)
    w_self = w_old
    if side == 0:
        mode = top_mode[i]
        if mode == TRACTION:
            load = -top_value[i] * lateral_weight(i, h, axisymmetric)
        else:
            w_self = top_value[i]
    fu, fw = band_force(u, w, band, side, j, i, w_self)
    u_new = u_old
    if i > 0:
        u_new = u_old - (body[side, i, 0] + fu) * band[side, i, RELAX_U]
    w_new = w_self
    if mode == TRACTION:
        f = body[side, i, 1] + fw + band[side, i, W_U] * (u_new - u_old) + load
        w_new = w_old - f * band[side, i, RELAX_W]
    change = wp.max(wp.abs(u_new - u_old), wp.abs(w_new - w_old))
    if not wp.isfinite(change):
        change = h.dtype(wp.inf)
    return u_new, w_new, change, wp.max(wp.abs(u_new), wp.abs(w_new))


@wp.func
def block_barrier(x: Any):
    # all threads of the block wait here (a block reduction), and see each other's earlier writes
    return wp.tile_extract(wp.tile_max(wp.tile(x)), 0)


@wp.func
def face_body_in_block(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), stencil: wp.array2d(dtype=Any),
                       mirror: int, body: wp.array3d(dtype=Any), faces: int, cols: int, lane: int, threads: int):
    # face_body of the first `cols` nodes of the faces by the threads of one block, seen by all of them after
    node = lane
    while node < faces * cols:
        face_body(u, w, stencil, mirror, body, node / cols, node % cols)
        node = node + threads
    block_barrier(stencil.dtype(0.0))


@wp.func
def sweep_to_tolerance(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    top_mode: wp.array(dtype=wp.int32),
    top_value: wp.array(dtype=Any),
    band: wp.array3d(dtype=Any),
    body: wp.array3d(dtype=Any),
    h: Any,
    axisymmetric: int,
    mirror: int,
    faces: int,
    cols: int,
    tolerance: Any,
    max_sweeps: int,
    lane: int,
    threads: int,
):
    # red-black sweeps of the first `cols` nodes of the free faces by the `threads` threads of one block until
    # the largest change of a sweep is <= tolerance x the largest face displacement; fails after max_sweeps (or a
    # change that is not finite). A block reduction closes each colour, so that the next colour sees all of its
    # updates: colour 0's reduces the largest displacement (colour 0's new values, colour 1's of the sweep
    # before: they differ from this sweep's by at most the change the check allows), colour 1's the sweep's
    # largest change. Returns (sweeps, failed); every thread of the block must call it.
    ny = u.shape[0]
    nx = u.shape[1]
    zero = h.dtype(0.0)
    sweeps = int(0)
    going = int(1)
    failed = int(0)
    size_odd = zero  # this thread's largest |value| of its colour-1 nodes after the last sweep
    while going == 1:
        change = zero
        size = size_odd
        scale = zero
        change_max = zero
        for color in range(2):
            half = (cols - color + 1) / 2  # nodes i = 2 q + color < cols of one face
            nodes = faces * half
            node = lane
            if color == 1:
                size_odd = zero
            while node < nodes:
                # two nodes of the colour at a time (they do not interact): both are relaxed before either
                # is stored, so that their loads are in flight together
                side = node / half
                i = 2 * (node - side * half) + color
                next_node = node + threads
                side_b = next_node / half
                i_b = 2 * (next_node - side_b * half) + color
                go = i < nx - 1 and (i > 0 or mirror == 1)
                go_b = next_node < nodes and i_b < nx - 1 and (i_b > 0 or mirror == 1)
                ua = zero
                wa = zero
                da = zero
                sa = zero
                ub = zero
                wb = zero
                db = zero
                sb = zero
                if go:
                    ua, wa, da, sa = relax_face_node(u, w, top_mode, top_value, band, body, h, axisymmetric,
                                                     side, i)
                if go_b:
                    ub, wb, db, sb = relax_face_node(u, w, top_mode, top_value, band, body, h, axisymmetric,
                                                     side_b, i_b)
                if go:
                    j = face_row(side, ny)
                    u[j, i] = ua
                    w[j, i] = wa
                if go_b:
                    j = face_row(side_b, ny)
                    u[j, i_b] = ub
                    w[j, i_b] = wb
                change = wp.max(change, wp.max(da, db))
                if color == 0:
                    size = wp.max(size, wp.max(sa, sb))
                else:
                    size_odd = wp.max(size_odd, wp.max(sa, sb))
                node = node + 2 * threads
            if color == 0:
                scale = block_barrier(size)
            else:
                change_max = block_barrier(change)
        sweeps = sweeps + 1
        if change_max <= tolerance * scale:
            going = 0
        elif sweeps >= max_sweeps or not wp.isfinite(change_max):
            going = 0
            failed = 1
    return sweeps, failed


@wp.kernel
def solve_faces(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    top_mode: wp.array(dtype=wp.int32),
    top_value: wp.array(dtype=Any),
    band: wp.array3d(dtype=Any),
    body: wp.array3d(dtype=Any),
    h: Any,
    axisymmetric: int,
    mirror: int,
    faces: int,
    cols: int,
    tolerance: Any,
    max_sweeps: int,
    ctl: wp.array(dtype=wp.int32),
    running: wp.array(dtype=wp.int32),
    log: wp.array2d(dtype=wp.float64),
    energy: wp.array(dtype=wp.float64),
    close: int,
    stencil: wp.array2d(dtype=Any),
    body_here: int,
):
    # the whole surface solve in one block (launched with dim = block_dim; one thread on the CPU), after
    # face_body_force (body_here = 1: the body computed here first); its sweeps and a failure counted in ctl;
    # close = 1: then the step's close (``close_step``)
    lane = wp.tid()
    if body_here == 1:
        face_body_in_block(u, w, stencil, mirror, body, faces, cols, lane, wp.block_dim())
    sweeps, failed = sweep_to_tolerance(u, w, top_mode, top_value, band, body, h, axisymmetric, mirror,
                                        faces, cols, tolerance, max_sweeps, lane, wp.block_dim())
    if lane == 0:
        ctl[SWEEPS] = sweeps
        ctl[STEP_SWEEPS] = ctl[STEP_SWEEPS] + sweeps
        if failed == 1 and ctl[ERROR] == 0:
            ctl[ERROR] = BOUNDARY_NOT_CONVERGED
            ctl[ERROR_STEP] = ctl[STEP] + 1
        if close == 1:
            close_step(ctl, running, log, energy, 0)
