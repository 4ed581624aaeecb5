"""Free faces: the discretised surface conditions dE/du_s = applied force, solved directly or by red-black
Gauss-Seidel.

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

The direct solve (``solve_face_system``, the default; the sweeps are the paper's method and the independent
check of it): the same conditions are, for each face, a block-tridiagonal system in x_i = (u_i, w_i):
    A_i x_{i-1} + B_i x_i + C_i x_{i+1} = d_i,      i = 0 .. m - 1,
    A, B, C = the band's 2 x 2 blocks d = -1, 0, 1,  d_i = -(body_i + f_i)
(m = the face nodes the solve moves: the active box, less the fixed far edge). A prescribed component (the
axis' or mirror's u = 0, a contact node's w = f, the fixed first node of a full-width grid) has the identity for
its row and its column moved to the right-hand side, so the system is the face's stiffness on the free
components (symmetric positive definite: the energy's Hessian) plus the identity, and block elimination needs no
pivoting. A reduction of equation k with its neighbours k -+ s (``reduce_equation``) eliminates x_{k-s} and
x_{k+s}:
    alpha = -A_k B_{k-s}^-1,  gamma = -C_k B_{k+s}^-1
    A_k <- alpha A_{k-s},  C_k <- gamma C_{k+s},  B_k <- B_k + alpha C_{k-s} + gamma A_{k+s},  d_k likewise
which couples k to k -+ 2s. Cyclic reduction (CR) reduces the equations at multiples of 2s (in place: their
neighbours, odd multiples of s, are not changed at that level) until few enough remain for the block's threads;
parallel cyclic reduction (PCR) then reduces all of them at each stride until each stands alone, B_k x_k = d_k,
each thread holding one equation and reading its neighbours' from a buffer in the block's shared memory (two
halves, ping-pong); back-substitution solves the eliminated ones level by level,
x_k = B_k^-1 (d_k - A_k x_{k-s} - C_k x_{k+s}). Work ~ 2 m reductions, 2 log2(m / threads) + log2(threads)
levels, each closed by a barrier. ``system[side, i, :]`` holds A, B, C (row-major 2 x 2) and d for CR. Faces
whose equations fit the block's threads, one a thread (``solve_held_system``), two (``solve_paired_system``) or
four (``solve_quad_system``), each a kernel of its own, need no ``system``: each thread sets its equations in
registers (where two or four, one or two levels of CR eliminate its odd nodes through the shared buffer) and PCR
solves them.
"""

import functools
from typing import Any

import warp as wp

from .control import (BOUNDARY_NOT_CONVERGED, ERROR, ERROR_STEP, STEP, STEP_SWEEPS, SWEEPS, block_max, block_sum,
                      block_sync, block_vector_max, close_step, pass_on_skip, skipped)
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


# the condensed tail of a face (``warpplate.face_tail``): coef[t, :] of tail node t = k - head, row-major
# 2 x 2 blocks: G (0), B'^-1 (4), C (8), V (12), W (16), S (20), then the right-hand side's factors (24, 25)
TAIL_G = wp.constant(0)
TAIL_BINV = wp.constant(4)
TAIL_C = wp.constant(8)
TAIL_V = wp.constant(12)
TAIL_W = wp.constant(16)
TAIL_S = wp.constant(20)
TAIL_MASK = wp.constant(24)
TAIL_AHEAD = wp.constant(4)  # tail nodes a thread of tail_chunks loads at once (each pass is a recurrence along
# its chunk: a node's loads do not depend on it, so a group of them is in flight together)
TailGroup = wp.types.vector(length=4, dtype=wp.float64)  # a value of each node of such a group
TailBlocks = wp.types.matrix(shape=(4, 4), dtype=wp.float64)  # a 2 x 2 block (row-major) of each node of it


@wp.func
def tail_closure(band: wp.array3d(dtype=Any), tail: wp.array2d(dtype=wp.float64), i: int, out: int, comp: int):
    # (C S)[out, comp] of the top face's node i before a condensed tail: C = the band's block toward node i + 1,
    # S = the tail's first node's response to node i (``warpplate.face_tail``)
    return band.dtype(wp.float64(band[0, i, 6 * out + 2]) * tail[0, TAIL_S + comp]
                      + wp.float64(band[0, i, 6 * out + 5]) * tail[0, TAIL_S + 2 + comp])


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
    ctl: wp.array(dtype=wp.int32),
    slot: int,
):
    # face_body over (faces, columns), before a solve of wide faces (narrow ones: inside the solve's block)
    if skipped(ctl, slot):
        return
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
    last: int,
    tail: wp.array2d(dtype=wp.float64),
):
    # one Gauss-Seidel update of face node i (side 0 = top, 1 = free bottom): u_s <- u_s + omega (F_s + f_s) / K_ss
    # (K_ss = -dF_s/du_s; omega / K_ss set up in the band, RELAX_U and RELAX_W), u first, then w with F_w corrected
    # for the new u_s. Loads only: returns the new (u_s, w_s), the largest change (infinite if not finite) and the
    # largest displacement of the node; the caller stores them, so that the loads of the next node of the colour
    # can be issued before. i = last (a top node): the head's last node before a condensed tail, whose next node
    # holds T and whose own block gains C S (``face_equation``): F += C S x_i, K_ss -= (C S)_ss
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
    relax_u = band[side, i, RELAX_U]
    relax_w = band[side, i, RELAX_W]
    w_u = band[side, i, W_U]
    if side == 0 and i == last:
        cs_uu = tail_closure(band, tail, i, 0, 0)
        cs_uw = tail_closure(band, tail, i, 0, 1)
        cs_wu = tail_closure(band, tail, i, 1, 0)
        cs_ww = tail_closure(band, tail, i, 1, 1)
        fu = fu + cs_uu * u_old + cs_uw * w_self
        fw = fw + cs_wu * u_old + cs_ww * w_self
        relax_u = relax_u * band[0, i, U_U] / (band[0, i, U_U] + cs_uu)  # (omega = relax K_ss)
        relax_w = relax_w * band[0, i, W_W] / (band[0, i, W_W] + cs_ww)
        w_u = w_u + cs_wu
    u_new = u_old
    if i > 0:
        u_new = u_old - (body[side, i, 0] + fu) * relax_u
    w_new = w_self
    if mode == TRACTION:
        f = body[side, i, 1] + fw + w_u * (u_new - u_old) + load
        w_new = w_old - f * relax_w
    change = wp.max(wp.abs(u_new - u_old), wp.abs(w_new - w_old))
    if not wp.isfinite(change):
        change = h.dtype(wp.inf)
    return u_new, w_new, change, wp.max(wp.abs(u_new), wp.abs(w_new))


@wp.func
def face_body_in_block(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), stencil: wp.array2d(dtype=Any),
                       mirror: int, body: wp.array3d(dtype=Any), faces: int, cols: int, lane: int, threads: int):
    # face_body of the first `cols` nodes of the faces by the threads of one block, seen by all of them after
    node = lane
    while node < faces * cols:
        face_body(u, w, stencil, mirror, body, node / cols, node % cols)
        node = node + threads
    block_sync()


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
    closed: int,
    tail: wp.array2d(dtype=wp.float64),
):
    # red-black sweeps of the first `cols` nodes of the free faces by the `threads` threads of one block until
    # the largest change of a sweep is <= tolerance x the largest face displacement; fails after max_sweeps (or a
    # change that is not finite). A barrier closes colour 0, so that colour 1 sees all of its updates; one block
    # reduction closes the sweep, of both the largest change and the largest displacement (the sweep's new
    # values of both colours). Returns (sweeps, failed); every thread of the block must call it. closed = 1: the
    # top face's nodes from `cols` on are its condensed tail (``relax_face_node``; the check is over [0, cols))
    ny = u.shape[0]
    nx = u.shape[1]
    zero = h.dtype(0.0)
    last = int(-1)
    if closed == 1:
        last = cols - 1
    sweeps = int(0)
    going = int(1)
    failed = int(0)
    while going == 1:
        change = zero
        size = zero
        scale = zero
        change_max = zero
        for color in range(2):
            half = (cols - color + 1) / 2  # nodes i = 2 q + color < cols of one face
            nodes = faces * half
            node = lane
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
                                                     side, i, last, tail)
                if go_b:
                    ub, wb, db, sb = relax_face_node(u, w, top_mode, top_value, band, body, h, axisymmetric,
                                                     side_b, i_b, last, tail)
                if go:
                    j = face_row(side, ny)
                    u[j, i] = ua
                    w[j, i] = wa
                if go_b:
                    j = face_row(side_b, ny)
                    u[j, i_b] = ub
                    w[j, i_b] = wb
                change = wp.max(change, wp.max(da, db))
                size = wp.max(size, wp.max(sa, sb))
                node = node + 2 * threads
            if color == 0:
                block_sync()
            else:
                both = block_vector_max(wp.vector(change, size), lane, threads)
                change_max = both[0]
                scale = both[1]
        sweeps = sweeps + 1
        if change_max <= tolerance * scale:
            going = 0
        elif sweeps >= max_sweeps or not wp.isfinite(change_max):
            going = 0
            failed = 1
    return sweeps, failed


EQUATION = wp.constant(14)  # entries of one equation in ``system``: A (0-3), B (4-7), C (8-11), d (12, 13)


@wp.func
def product22(a0: Any, a1: Any, a2: Any, a3: Any, b0: Any, b1: Any, b2: Any, b3: Any):
    # [a0 a1; a2 a3] [b0 b1; b2 b3]
    return a0 * b0 + a1 * b2, a0 * b1 + a1 * b3, a2 * b0 + a3 * b2, a2 * b1 + a3 * b3


@wp.func
def solve22(b0: Any, b1: Any, b2: Any, b3: Any, d0: Any, d1: Any):
    # [b0 b1; b2 b3]^-1 (d0, d1)
    det = b0 * b3 - b1 * b2
    return (b3 * d0 - b1 * d1) / det, (b0 * d1 - b2 * d0) / det


@wp.func
def eliminator(a0: Any, a1: Any, a2: Any, a3: Any, b0: Any, b1: Any, b2: Any, b3: Any):
    # -[a] [b]^-1: the multiplier that eliminates the unknown whose equation has diagonal block b
    r = type(b0)(-1.0) / (b0 * b3 - b1 * b2)
    return product22(a0, a1, a2, a3, b3 * r, -b1 * r, -b2 * r, b0 * r)


@wp.func
def block_at(system: wp.array3d(dtype=Any), row: int, k: int, at: int):
    # the 2 x 2 block of equation k stored from entry `at` (0: A, 4: B, 8: C), row-major
    return system[row, k, at], system[row, k, at + 1], system[row, k, at + 2], system[row, k, at + 3]


@wp.func
def fold_neighbour(system: wp.array3d(dtype=Any), src: int, k: int, n: int, toward: int, b0: Any, b1: Any,
                   b2: Any, b3: Any, d0: Any, d1: Any):
    # equation k's coupling to its neighbour n (k's block at `toward`: 0 = A for n below k, 8 = C for n above)
    # eliminated with n's equation:
    #   e = -[k, toward] B_n^-1;  new coupling e [n, toward] (to n's own neighbour beyond);
    #   B_k += e [n, 8 - toward] (n's coupling back toward k);  d_k += e d_n
    a0, a1, a2, a3 = block_at(system, src, k, toward)
    n0, n1, n2, n3 = block_at(system, src, n, 4)
    e0, e1, e2, e3 = eliminator(a0, a1, a2, a3, n0, n1, n2, n3)
    f0, f1, f2, f3 = block_at(system, src, n, toward)
    c0, c1, c2, c3 = product22(e0, e1, e2, e3, f0, f1, f2, f3)
    g0, g1, g2, g3 = block_at(system, src, n, 8 - toward)
    q0, q1, q2, q3 = product22(e0, e1, e2, e3, g0, g1, g2, g3)
    dn0 = system[src, n, 12]
    dn1 = system[src, n, 13]
    return (c0, c1, c2, c3, b0 + q0, b1 + q1, b2 + q2, b3 + q3, d0 + e0 * dn0 + e1 * dn1,
            d1 + e2 * dn0 + e3 * dn1)


@wp.func
def reduce_equation(system: wp.array3d(dtype=Any), src: int, dst: int, k: int, s: int, m: int):
    # equation k of row src with its neighbours k -+ s eliminated (``fold_neighbour``, one after the other: fewer
    # live registers), into row dst (rows: buffer * faces + side)
    b0, b1, b2, b3 = block_at(system, src, k, 4)
    d0 = system[src, k, 12]
    d1 = system[src, k, 13]
    zero = type(b0)(0.0)
    a0 = zero
    a1 = zero
    a2 = zero
    a3 = zero
    if k >= s:
        a0, a1, a2, a3, b0, b1, b2, b3, d0, d1 = fold_neighbour(system, src, k, k - s, 0, b0, b1, b2, b3, d0, d1)
    c0 = zero
    c1 = zero
    c2 = zero
    c3 = zero
    if k + s < m:
        c0, c1, c2, c3, b0, b1, b2, b3, d0, d1 = fold_neighbour(system, src, k, k + s, 8, b0, b1, b2, b3, d0, d1)
    system[dst, k, 0] = a0
    system[dst, k, 1] = a1
    system[dst, k, 2] = a2
    system[dst, k, 3] = a3
    system[dst, k, 4] = b0
    system[dst, k, 5] = b1
    system[dst, k, 6] = b2
    system[dst, k, 7] = b3
    system[dst, k, 8] = c0
    system[dst, k, 9] = c1
    system[dst, k, 10] = c2
    system[dst, k, 11] = c3
    system[dst, k, 12] = d0
    system[dst, k, 13] = d1


PCR_SLOTS = wp.constant(256)  # equations the shared buffer of parallel cyclic reduction holds (the CUDA block's
# threads, ``solver.FACE_BLOCK``)
Equation = wp.types.vector(length=14, dtype=wp.float64)  # one equation, A B C d as in ``system`` (float64 whatever
# the field's precision: a float32 value is stored and read back exactly)
# one equation of the parallel cyclic reduction divided through by its diagonal block, in the field's precision:
#   x_k + A x_{k-t} + C x_{k+t} = d     A (0-3), C (4-7), d (8, 9)
Reduced32 = wp.types.vector(length=10, dtype=wp.float32)
Reduced64 = wp.types.vector(length=10, dtype=wp.float64)


@wp.func
def reduced_like(h: wp.float32):
    return Reduced32()


@wp.func
def reduced_like(h: wp.float64):
    return Reduced64()


@wp.func
def inverse22(b0: Any, b1: Any, b2: Any, b3: Any):
    # [b0 b1; b2 b3]^-1 from one reciprocal of the determinant (a division is a call to a slow path that spills
    # the caller's registers: four of them took the float64 search from 144 to 200 bytes of stack, on sm_90); a
    # prescribed row, [1 0] or [0 1], keeps the exact 1 of its diagonal entry (which b3 / det is, det = b3 where
    # b0 = 1 and b1 = 0, and b3 * r may miss by a rounding), so that its value comes out of the reduction bit for
    # bit
    one = type(b0)(1.0)
    zero = type(b0)(0.0)
    r = one / (b0 * b3 - b1 * b2)
    i0 = b3 * r
    i3 = b0 * r
    if b1 == zero and b0 == one:
        i0 = one
    if b2 == zero and b3 == one:
        i3 = one
    return i0, -b1 * r, -b2 * r, i3


@wp.func
def normalized(eq: Equation, h: Any):
    # A x_{k-t} + B x_k + C x_{k+t} = d divided through by B: (B^-1 A, B^-1 C, B^-1 d), in h's precision
    b0 = h.dtype(eq[4])
    b1 = h.dtype(eq[5])
    b2 = h.dtype(eq[6])
    b3 = h.dtype(eq[7])
    i0, i1, i2, i3 = inverse22(b0, b1, b2, b3)
    q = reduced_like(h)
    for at in range(2):  # A, then C
        e = 8 * at
        p0, p1, p2, p3 = product22(i0, i1, i2, i3, h.dtype(eq[e]), h.dtype(eq[e + 1]), h.dtype(eq[e + 2]),
                                   h.dtype(eq[e + 3]))
        q[4 * at] = p0
        q[4 * at + 1] = p1
        q[4 * at + 2] = p2
        q[4 * at + 3] = p3
    d0 = h.dtype(eq[12])
    d1 = h.dtype(eq[13])
    q[8] = i0 * d0 + i1 * d1
    q[9] = i2 * d0 + i3 * d1
    return q


@wp.func
def substitute(q: Any, n: Any, at: int, m0: Any, m1: Any, m2: Any, m3: Any, r0: Any, r1: Any):
    # q's coupling Q = q[at:at+4] (at = 0: A, to x_{k-t}; 4: C, to x_{k+t}) with that neighbour's equation n
    # substituted: M -= Q N_back (N_back: n's coupling back to x_k, the other block), r -= Q d_n; returns M, r
    # and the new coupling -Q N_at (to x_{k-+2t})
    back = 4 - at
    p0, p1, p2, p3 = product22(q[at], q[at + 1], q[at + 2], q[at + 3], n[back], n[back + 1], n[back + 2],
                               n[back + 3])
    c0, c1, c2, c3 = product22(-q[at], -q[at + 1], -q[at + 2], -q[at + 3], n[at], n[at + 1], n[at + 2], n[at + 3])
    return (m0 - p0, m1 - p1, m2 - p2, m3 - p3, r0 - q[at] * n[8] - q[at + 1] * n[9],
            r1 - q[at + 2] * n[8] - q[at + 3] * n[9], c0, c1, c2, c3)


@wp.func
def reduce_reduced(q: Any, pcr: Any, lo_half: int, lo: int, has_lo: bool, hi_half: int, hi: int, has_hi: bool):
    # a level of parallel cyclic reduction on held equations: q, x_k + A x_{k-t} + C x_{k+t} = d, with its
    # neighbours' (read from the shared buffer's slots pcr[lo_half, lo] and pcr[hi_half, hi], each just before it
    # is folded in)
    #   x_{k-t} + A_l x_{k-2t} + C_l x_k = d_l,   x_{k+t} + A_h x_k + C_h x_{k+2t} = d_h
    # substituted: M x_k - A A_l x_{k-2t} - C C_h x_{k+2t} = d - A d_l - C d_h, M = I - A C_l - C A_h, then
    # divided through by M (no neighbour k - t: A = 0; none at k + t: C = 0)
    zero = type(q[0])(0.0)
    m0 = type(q[0])(1.0)
    m1 = zero
    m2 = zero
    m3 = m0
    a0 = zero
    a1 = zero
    a2 = zero
    a3 = zero
    c0 = zero
    c1 = zero
    c2 = zero
    c3 = zero
    r0 = q[8]
    r1 = q[9]
    if has_lo:
        m0, m1, m2, m3, r0, r1, a0, a1, a2, a3 = substitute(q, pcr[lo_half, lo], 0, m0, m1, m2, m3, r0, r1)
    if has_hi:
        m0, m1, m2, m3, r0, r1, c0, c1, c2, c3 = substitute(q, pcr[hi_half, hi], 4, m0, m1, m2, m3, r0, r1)
    i0, i1, i2, i3 = inverse22(m0, m1, m2, m3)
    x0, x1, x2, x3 = product22(i0, i1, i2, i3, a0, a1, a2, a3)
    y0, y1, y2, y3 = product22(i0, i1, i2, i3, c0, c1, c2, c3)
    out = type(q)()
    out[0] = x0
    out[1] = x1
    out[2] = x2
    out[3] = x3
    out[4] = y0
    out[5] = y1
    out[6] = y2
    out[7] = y3
    out[8] = i0 * r0 + i1 * r1
    out[9] = i2 * r0 + i3 * r1
    return out


@wp.func
def prescribed(top_mode: wp.array(dtype=wp.int32), mirror: int, side: int, i: int, m: int):
    # whether u_i, w_i of the face are prescribed during the solve: the axis' / mirror's u, the fixed first
    # node of a full-width grid, a contact node's w, and every node from m on (outside the solve)
    fixed_u = i == 0 or i >= m
    fixed_w = (i == 0 and mirror == 0) or i >= m
    if side == 0 and not fixed_w:
        if top_mode[i] == DISPLACEMENT:
            fixed_w = True
    return fixed_u, fixed_w


@wp.func
def known_value(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), top_mode: wp.array(dtype=wp.int32),
                top_value: wp.array(dtype=Any), mirror: int, j: int, side: int, i: int, comp: int, m: int):
    # the value of a prescribed component: a contact node's w = f, else the field's (the fixed nodes')
    if comp == 0:
        return u[j, i]
    if side == 0 and i < m and (i > 0 or mirror == 1):
        if top_mode[i] == DISPLACEMENT:
            return top_value[i]
    return w[j, i]


@wp.func
def face_equation(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), top_mode: wp.array(dtype=wp.int32),
                  top_value: wp.array(dtype=Any), band: wp.array3d(dtype=Any), body: wp.array3d(dtype=Any),
                  h: Any, axisymmetric: int, mirror: int, j: int, side: int, i: int, m: int, closed: int,
                  tail: wp.array2d(dtype=wp.float64), tail_z: wp.array(dtype=wp.float64)):
    # face node i's two equations: the band's blocks on the free components,
    #   d_out = -(body_out + f_out) - sum over prescribed neighbour components of band . value
    # and the identity with the prescribed value for a prescribed row. closed = 1: the top face's nodes from m on
    # are its condensed tail (``warpplate.face_tail``), x_m = T_m + S_m x_{m-1}: row m-1 gets C S_m on its own
    # block and its neighbour's known value is T_m (tail_z[0:2])
    eq = Equation()
    close_here = closed == 1 and side == 0 and i == m - 1
    fixed_u, fixed_w = prescribed(top_mode, mirror, side, i, m)
    for out in range(2):
        own_fixed = fixed_u
        if out == 1:
            own_fixed = fixed_w
        if own_fixed:
            eq[4 + 3 * out] = wp.float64(1.0)  # B[out, out] = 1
            eq[12 + out] = wp.float64(known_value(u, w, top_mode, top_value, mirror, j, side, i, out, m))
        else:
            rhs = -body[side, i, out]
            if out == 1 and side == 0:
                if top_mode[i] != DISPLACEMENT:
                    rhs = rhs + top_value[i] * lateral_weight(i, h, axisymmetric)  # f_w = -sigma A_i
            for d in range(3):
                t = i + d - 1
                if t >= 0:
                    tu, tw = prescribed(top_mode, mirror, side, t, m)
                    for comp in range(2):
                        coef = band[side, i, 6 * out + 3 * comp + d]
                        if close_here and d == 1:
                            coef = coef + tail_closure(band, tail, i, out, comp)
                        fixed = tu
                        if comp == 1:
                            fixed = tw
                        if fixed:
                            value = known_value(u, w, top_mode, top_value, mirror, j, side, t, comp, m)
                            if close_here and d == 2:
                                value = h.dtype(tail_z[comp])
                            rhs = rhs - coef * value
                        else:
                            eq[4 * d + 2 * out + comp] = wp.float64(coef)
            eq[12 + out] = wp.float64(rhs)
    return eq


@wp.func
def parallel_reduction(eq: Equation, mine: bool, lane: int, k: int, base: int, m: int, h: Any):
    # parallel cyclic reduction on the equations at the multiples k of base (faces * left <= the slots): thread
    # `lane` holds its equation `eq` (``mine``), divided through by its diagonal block (``normalized``), in
    # registers, and ``reduced_levels`` solves them; returns its x_k (every thread must call this)
    q = reduced_like(h)
    if mine:
        q = normalized(eq, h)
    pcr = wp.tile_empty(shape=(2, PCR_SLOTS), dtype=type(q), storage="shared")
    q, src = reduced_levels(q, pcr, mine, lane, k, base, m)
    return q[8], q[9]


@wp.func
def reduced_levels(q: Any, pcr: Any, mine: bool, lane: int, k: int, base: int, m: int):
    # the levels of parallel cyclic reduction on held, normalized equations q at the multiples k of base, lane by
    # lane: all of them reduced at each stride t through the block's shared buffer `pcr` (two halves, ping-pong:
    # a level reads one and writes the other, its barrier in the write), until each stands alone, x_k = d;
    # returns q and the half last written (every thread must call this)
    wp.tile_scatter_masked(pcr, 0, lane, q, mine)
    src = int(0)
    t = base
    while t < m:
        if mine:
            step = t / base
            q = reduce_reduced(q, pcr, src, lane - step, k >= t, src, lane + step, k + t < m)
        wp.tile_scatter_masked(pcr, 1 - src, lane, q, mine)
        src = 1 - src
        t = 2 * t
    return q, src


@wp.func
def store_solved(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), x0: Any, x1: Any, j: int, k: int):
    # a solved face node k of row j; 1 if the value is not finite
    u[j, k] = x0
    w[j, k] = x1
    if not (wp.isfinite(x0) and wp.isfinite(x1)):
        return 1
    return 0


@wp.func
def solve_face_system(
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
    system: wp.array3d(dtype=Any),
    lane: int,
    threads: int,
    closed: int,
    tail: wp.array2d(dtype=wp.float64),
    tail_z: wp.array(dtype=wp.float64),
):
    # the faces' conditions on their first `cols` nodes solved exactly by the `threads` threads of one block
    # (every thread must call it); the solution written into the face rows of (u, w). Returns 1 if a value
    # came out not finite, else 0. closed = 1: the top face's nodes from `cols` on are its condensed tail
    # (``face_equation``). The equations go through `system`: cyclic reduction while more remain than
    # threads, then ``parallel_reduction``, then back-substitution (faces whose equations all fit the block:
    # ``solve_held_system``, with no `system`)
    ny = u.shape[0]
    nx = u.shape[1]
    m = wp.min(cols, nx - 1)
    slots = wp.min(threads, PCR_SLOTS)
    node = lane
    while node < faces * m:
        side = node / m
        i = node - side * m
        eq = face_equation(u, w, top_mode, top_value, band, body, h, axisymmetric, mirror, side * (ny - 1),
                           side, i, m, closed, tail, tail_z)
        for e in range(EQUATION):
            system[side, i, e] = h.dtype(eq[e])
        node = node + threads
    block_sync()
    # CR: reduce the multiples of 2s while more equations remain than PCR slots (and more than one a face)
    s = int(1)
    while faces * ((m + s - 1) / s) > slots and s < m:
        half = (m + 2 * s - 1) / (2 * s)  # multiples of 2s below m
        node = lane
        while node < faces * half:
            side = node / half
            reduce_equation(system, side, side, 2 * s * (node - side * half), s, m)
            node = node + threads
        block_sync()
        s = 2 * s
    base = s
    left = (m + base - 1) / base
    bad = int(0)
    if base < m:
        mine = lane < faces * left
        side = lane / left
        k = base * (lane - side * left)
        eq = Equation()
        if mine:
            for e in range(EQUATION):
                eq[e] = wp.float64(system[side, k, e])
        x0, x1 = parallel_reduction(eq, mine, lane, k, base, m, h)
        if mine:
            bad = store_solved(u, w, x0, x1, side * (ny - 1), k)
    else:  # one equation a face left (few threads): solve them
        node = lane
        while node < faces * left:
            side = node / left
            k = base * (node - side * left)
            b0, b1, b2, b3 = block_at(system, side, k, 4)
            x0, x1 = solve22(b0, b1, b2, b3, system[side, k, 12], system[side, k, 13])
            j = side * (ny - 1)
            u[j, k] = x0
            w[j, k] = x1
            if not (wp.isfinite(x0) and wp.isfinite(x1)):
                bad = 1
            node = node + threads
    block_sync()
    # back-substitution: the odd multiples of s, from the coarsest CR level down
    while s > 1:
        s = s / 2
        half = (m - s + 2 * s - 1) / (2 * s)  # k = s, 3s, 5s, ... below m
        node = lane
        while node < faces * half:
            side = node / half
            k = s + 2 * s * (node - side * half)
            j = side * (ny - 1)
            d0 = system[side, k, 12]
            d1 = system[side, k, 13]
            ul = u[j, k - s]
            wl = w[j, k - s]
            d0 = d0 - system[side, k, 0] * ul - system[side, k, 1] * wl
            d1 = d1 - system[side, k, 2] * ul - system[side, k, 3] * wl
            if k + s < m:
                ur = u[j, k + s]
                wr = w[j, k + s]
                d0 = d0 - system[side, k, 8] * ur - system[side, k, 9] * wr
                d1 = d1 - system[side, k, 10] * ur - system[side, k, 11] * wr
            b0, b1, b2, b3 = block_at(system, side, k, 4)
            x0, x1 = solve22(b0, b1, b2, b3, d0, d1)
            u[j, k] = x0
            w[j, k] = x1
            if not (wp.isfinite(x0) and wp.isfinite(x1)):
                bad = 1
            node = node + threads
        block_sync()
    return bad


@wp.func
def solve_held_system(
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
    system: wp.array3d(dtype=Any),
    lane: int,
    threads: int,
    closed: int,
    tail: wp.array2d(dtype=wp.float64),
    tail_z: wp.array(dtype=wp.float64),
):
    # ``face_solve_direct`` where every equation of the faces has a thread (faces * m <= the slots, m > 1: the
    # kernel is built for such faces, ``solver.Solver.held`` = 1; its signature, tolerance, max_sweeps and system
    # unused): each thread sets its node's equation straight into registers (``face_equation``) for
    # ``parallel_reduction``, with no cyclic reduction and no `system`, whose code is then not in the kernel (its
    # registers, and their spills, not taken). Faces that do not fit return failed = 1 rather than a wrong
    # solution
    ny = u.shape[0]
    nx = u.shape[1]
    m = wp.min(cols, nx - 1)
    if m < 2 or faces * m > wp.min(threads, PCR_SLOTS):  # (the same in every thread)
        return int(0), int(1)
    mine = lane < faces * m
    side = lane / m
    k = lane - side * m
    eq = Equation()
    if mine:
        eq = face_equation(u, w, top_mode, top_value, band, body, h, axisymmetric, mirror, side * (ny - 1),
                           side, k, m, closed, tail, tail_z)
    x0, x1 = parallel_reduction(eq, mine, lane, k, 1, m, h)
    bad = int(0)
    if mine:
        bad = store_solved(u, w, x0, x1, side * (ny - 1), k)
    block_sync()
    return int(0), bad


@wp.func
def solve_paired_system(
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
    system: wp.array3d(dtype=Any),
    lane: int,
    threads: int,
    closed: int,
    tail: wp.array2d(dtype=wp.float64),
    tail_z: wp.array(dtype=wp.float64),
):
    # ``solve_held_system`` for faces of up to two equations a thread (faces * ceil(m / 2) <= the slots: the
    # kernel is built for such faces, ``solver.Solver.held`` = 2; the same signature): thread l holds nodes 2l and 2l + 1 of its
    # face in registers; each eliminates its odd node's x from its even node's equation (the odd equations
    # through the shared buffer: node 2l - 1's from thread l - 1), ``reduced_levels`` solves the even nodes'
    # equations, now coupled to their neighbour threads', and each odd node's x comes from its equation with
    # the x of both even neighbours. Faces that do not fit return failed = 1
    ny = u.shape[0]
    nx = u.shape[1]
    m = wp.min(cols, nx - 1)
    pairs = (m + 1) / 2  # threads a face
    if m < 2 or faces * pairs > wp.min(threads, PCR_SLOTS):  # (the same in every thread)
        return int(0), int(1)
    mine = lane < faces * pairs
    side = lane / pairs
    k = 2 * (lane - side * pairs)  # the even node; k + 1 the odd one
    odd = mine and k + 1 < m
    j = side * (ny - 1)
    qe = reduced_like(h)
    qo = reduced_like(h)
    if odd:
        qo = normalized(face_equation(u, w, top_mode, top_value, band, body, h, axisymmetric, mirror, j, side,
                                      k + 1, m, closed, tail, tail_z), h)
    pcr = wp.tile_empty(shape=(2, PCR_SLOTS), dtype=type(qe), storage="shared")
    wp.tile_scatter_masked(pcr, 1, lane, qo, odd)
    if mine:  # x_k + A x_{k-1} + C x_{k+1} = d with x_{k-1}, x_{k+1} from their (odd) equations
        qe = normalized(face_equation(u, w, top_mode, top_value, band, body, h, axisymmetric, mirror, j, side, k,
                                      m, closed, tail, tail_z), h)
        qe = reduce_reduced(qe, pcr, 1, lane - 1, k > 0, 1, lane, odd)
    qe, src = reduced_levels(qe, pcr, mine, lane, k, 2, m)
    wp.tile_scatter_masked(pcr, 1 - src, lane, qe, mine)  # (the half no thread reads any more)
    bad = int(0)
    if mine:
        bad = store_solved(u, w, qe[8], qe[9], j, k)
    if odd:  # x_{k+1} = d - A x_k - C x_{k+2}
        r0 = qo[8] - qo[0] * qe[8] - qo[1] * qe[9]
        r1 = qo[9] - qo[2] * qe[8] - qo[3] * qe[9]
        if k + 2 < m:
            n = pcr[1 - src, lane + 1]
            r0 = r0 - qo[4] * n[8] - qo[5] * n[9]
            r1 = r1 - qo[6] * n[8] - qo[7] * n[9]
        bad = wp.max(bad, store_solved(u, w, r0, r1, j, k + 1))
    block_sync()
    return int(0), bad


@wp.func
def park(system: wp.array3d(dtype=Any), side: int, i: int, q: Any):
    # a held, reduced equation of node i kept in its row of ``system`` (read back by the same thread: registers
    # it does not need meanwhile)
    for e in range(10):
        system[side, i, e] = q[e]


@wp.func
def parked(system: wp.array3d(dtype=Any), side: int, i: int, h: Any):
    # the equation ``park`` kept
    q = reduced_like(h)
    for e in range(10):
        q[e] = system[side, i, e]
    return q


@wp.func
def back_substituted(q: Any, l0: Any, l1: Any, r0: Any, r1: Any):
    # x_k = d - A x_{k-t} - C x_{k+t} of a reduced equation q, given x_{k-t} = (l0, l1) and x_{k+t} = (r0, r1)
    return (q[8] - q[0] * l0 - q[1] * l1 - q[4] * r0 - q[5] * r1,
            q[9] - q[2] * l0 - q[3] * l1 - q[6] * r0 - q[7] * r1)


@wp.func
def solve_quad_system(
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
    system: wp.array3d(dtype=Any),
    lane: int,
    threads: int,
    closed: int,
    tail: wp.array2d(dtype=wp.float64),
    tail_z: wp.array(dtype=wp.float64),
):
    # ``solve_held_system`` for faces of up to four equations a thread (faces * ceil(m / 4) <= the slots: the
    # kernel is built for such faces, ``solver.Solver.held`` = 4; the same signature): thread l sets the
    # equations of nodes k = 4l .. 4l + 3 of its face in registers (nodes k + 1 .. k + 3 parked in their rows of
    # ``system`` while the reduction runs). Two levels of cyclic reduction, each through the shared buffer:
    # the odd nodes' x eliminated from the even nodes' equations (node k's with node k - 1's from thread l - 1),
    # then node k + 2's x from node k's (node k - 2's from thread l - 1); ``reduced_levels`` solves the nodes k,
    # now coupled at stride 4, and back-substitution gives x_{k+2} from x_k and x_{k+4} (thread l + 1's), then
    # x_{k+1} and x_{k+3}. Faces that do not fit return failed = 1
    ny = u.shape[0]
    nx = u.shape[1]
    m = wp.min(cols, nx - 1)
    quads = (m + 3) / 4  # threads a face
    if m < 2 or faces * quads > wp.min(threads, PCR_SLOTS):  # (the same in every thread)
        return int(0), int(1)
    mine = lane < faces * quads
    side = lane / quads
    k = 4 * (lane - side * quads)
    has1 = mine and k + 1 < m
    has2 = mine and k + 2 < m
    has3 = mine and k + 3 < m
    ahead = mine and k + 4 < m  # (thread l + 1 holds node k + 4)
    j = side * (ny - 1)
    q0 = reduced_like(h)
    pcr = wp.tile_empty(shape=(2, PCR_SLOTS), dtype=type(q0), storage="shared")
    two = wp.min(m, 2)  # (2: a loop the compiler does not unroll, so that each of them holds one face_equation)
    for r in range(two):  # the odd nodes k + 1 (into pcr[0, lane]) and k + 3 (pcr[1, lane])
        q = reduced_like(h)
        odd = (has1 and r == 0) or (has3 and r == 1)
        if odd:
            q = normalized(face_equation(u, w, top_mode, top_value, band, body, h, axisymmetric, mirror, j, side,
                                         k + 2 * r + 1, m, closed, tail, tail_z), h)
            park(system, side, k + 2 * r + 1, q)
        wp.tile_scatter_masked(pcr, r, lane, q, odd)
    # stride 1 to 2: x_k + A x_{k-2} + C x_{k+2} = d (x_{k-1}: thread l - 1's node 3, pcr[1, lane - 1]), and
    # x_{k+2} + A x_k + C x_{k+4} = d'
    q2 = reduced_like(h)
    for r in range(two):
        if (mine and r == 0) or (has2 and r == 1):
            q = normalized(face_equation(u, w, top_mode, top_value, band, body, h, axisymmetric, mirror, j, side,
                                         k + 2 * r, m, closed, tail, tail_z), h)
            if r == 0:
                q0 = reduce_reduced(q, pcr, 1, lane - 1, k > 0, 0, lane, has1)
            else:
                q2 = reduce_reduced(q, pcr, 0, lane, True, 1, lane, has3)
                park(system, side, k + 2, q2)
    # stride 2 to 4, x_{k+2} from pcr[0, lane] (which thread l alone read above, so it takes node k + 2's at once)
    wp.tile_scatter_masked(pcr, 0, lane, q2, has2)
    if mine:
        q0 = reduce_reduced(q0, pcr, 0, lane - 1, k > 0, 0, lane, has2)
    block_sync()  # (before reduced_levels writes pcr[0, lane], which thread l + 1 read)
    q0, src = reduced_levels(q0, pcr, mine, lane, k, 4, m)
    wp.tile_scatter_masked(pcr, 1 - src, lane, q0, mine)  # (the half no thread reads any more)
    bad = int(0)
    if mine:
        bad = store_solved(u, w, q0[8], q0[9], j, k)
    x0 = h.dtype(0.0)
    x1 = h.dtype(0.0)
    if ahead:
        n = pcr[1 - src, lane + 1]
        x0 = n[8]
        x1 = n[9]
    # x_{k+2} from x_k and x_{k+4}, then x_{k+3} from x_{k+2} and x_{k+4}, x_{k+1} from x_k and x_{k+2}
    if has2:
        y0, y1 = back_substituted(parked(system, side, k + 2, h), q0[8], q0[9], x0, x1)
        bad = wp.max(bad, store_solved(u, w, y0, y1, j, k + 2))
        if has3:
            r0, r1 = back_substituted(parked(system, side, k + 3, h), y0, y1, x0, x1)
            bad = wp.max(bad, store_solved(u, w, r0, r1, j, k + 3))
        x0 = y0
        x1 = y1
    if has1:
        r0, r1 = back_substituted(parked(system, side, k + 1, h), q0[8], q0[9], x0, x1)
        bad = wp.max(bad, store_solved(u, w, r0, r1, j, k + 1))
    block_sync()
    return int(0), bad


@wp.func
def times22(coef: wp.array2d(dtype=wp.float64), t: int, at: int, x0: wp.float64, x1: wp.float64):
    # the 2 x 2 block of tail node t stored from `at`, times (x0, x1)
    return (coef[t, at] * x0 + coef[t, at + 1] * x1, coef[t, at + 2] * x0 + coef[t, at + 3] * x1)


@wp.kernel
def tail_chunks(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    band: wp.array3d(dtype=Any),
    body: wp.array3d(dtype=Any),
    coef: wp.array2d(dtype=wp.float64),
    starts: wp.array(dtype=wp.int32),
    head: int,
    side: int,
    y: wp.array2d(dtype=wp.float64),
    g: wp.array(dtype=wp.float64),
    ctl: wp.array(dtype=wp.int32),
    slot: int,
):
    # one chunk c of the tail, solved on its own: y = K_c^-1 d_c, d_k = -body_k (the last tail node's coupling to
    # the fixed node m = head + tail nodes moved in: - C_{m-1} x_m), by its block LU factors:
    #   forward  r'_k = d_k - G_k r'_{k-1};   back  y_k = B'_k^-1 (r'_k - C_k y_{k+1})
    # and its end nodes' values into g[4 c .. 4 c + 3] (first, last: the right-hand side of tail_interfaces).
    # Both passes go TAIL_AHEAD nodes at a time: the group's loads first (they do not depend on the recurrence),
    # then its nodes in order, so that a group waits for memory once, not once a node
    if skipped(ctl, slot):
        return
    c = wp.tid()
    lo = starts[c]
    hi = starts[c + 1]
    last = y.shape[0] - 1
    j = face_row(side, u.shape[0])
    r0 = wp.float64(0.0)
    r1 = wp.float64(0.0)
    t0 = lo
    while t0 < hi:
        d0s = TailGroup()
        d1s = TailGroup()
        gs = TailBlocks()
        for q in range(TAIL_AHEAD):
            t = wp.min(t0 + q, hi - 1)  # (past the chunk: its last node again, not used)
            k = head + t
            d0s[q] = -wp.float64(body[side, k, 0]) * coef[t, TAIL_MASK]
            d1s[q] = -wp.float64(body[side, k, 1]) * coef[t, TAIL_MASK + 1]
            for e in range(4):
                gs[q, e] = coef[t, TAIL_G + e]
        for q in range(TAIL_AHEAD):
            t = t0 + q
            if t < hi:
                d0 = d0s[q]
                d1 = d1s[q]
                if t == last:  # x_m: the fixed node's (zero on the far edge and beyond the active box)
                    k = head + t
                    um = wp.float64(u[j, k + 1])
                    wm = wp.float64(w[j, k + 1])
                    d0 = d0 - wp.float64(band[side, k, 2]) * um - wp.float64(band[side, k, 5]) * wm
                    d1 = d1 - wp.float64(band[side, k, 8]) * um - wp.float64(band[side, k, 11]) * wm
                if t > lo:
                    d0 = d0 - (gs[q, 0] * r0 + gs[q, 1] * r1)
                    d1 = d1 - (gs[q, 2] * r0 + gs[q, 3] * r1)
                r0 = d0
                r1 = d1
                y[t, 0] = r0
                y[t, 1] = r1
        t0 = t0 + TAIL_AHEAD
    x0 = wp.float64(0.0)
    x1 = wp.float64(0.0)
    t0 = hi - 1
    while t0 >= lo:
        r0s = TailGroup()
        r1s = TailGroup()
        cs = TailBlocks()
        bs = TailBlocks()
        for q in range(TAIL_AHEAD):
            t = wp.max(t0 - q, lo)
            r0s[q] = y[t, 0]
            r1s[q] = y[t, 1]
            for e in range(4):
                cs[q, e] = coef[t, TAIL_C + e]
                bs[q, e] = coef[t, TAIL_BINV + e]
        for q in range(TAIL_AHEAD):
            t = t0 - q
            if t >= lo:
                r0 = r0s[q]
                r1 = r1s[q]
                if t < hi - 1:
                    r0 = r0 - (cs[q, 0] * x0 + cs[q, 1] * x1)
                    r1 = r1 - (cs[q, 2] * x0 + cs[q, 3] * x1)
                x0 = bs[q, 0] * r0 + bs[q, 1] * r1
                x1 = bs[q, 2] * r0 + bs[q, 3] * r1
                y[t, 0] = x0
                y[t, 1] = x1
                if t == hi - 1:
                    g[4 * c + 2] = x0
                    g[4 * c + 3] = x1
        t0 = t0 - TAIL_AHEAD
    g[4 * c] = x0
    g[4 * c + 1] = x1


TAIL_BLOCK = 128  # threads of a block of tail_interfaces (one block an entry of z)
TAIL_CHUNK_BLOCK = 32  # threads of a block of tail_chunks on CUDA: each thread streams its chunk's coefficients
# (G, B^-1, C and the mask: 14 float64, 112 B a node), so the chunks are spread a warp an SM over many SMs
# rather than 256 of them on one


@wp.kernel
def tail_interfaces(
    g: wp.array(dtype=wp.float64),
    rinv: wp.array2d(dtype=wp.float64),
    z: wp.array(dtype=wp.float64),
    ctl: wp.array(dtype=wp.int32),
    slot: int,
):
    # z = R^-1 g (launch_tiled, one block an entry r of z: the row's products summed by the block's threads,
    # then over the block)
    if skipped(ctl, slot):  # (the whole block alike)
        return
    r, lane = wp.tid()
    threads = wp.block_dim()
    acc = wp.float64(0.0)
    q = lane
    while q < g.shape[0]:
        acc = acc + rinv[r, q] * g[q]
        q = q + threads
    total = block_sum(acc, lane, threads)
    if lane == 0:
        z[r] = total


@wp.func
def tail_chunk(t: int, nodes: int, chunks: int):
    # the chunk of tail node t: chunk c holds [floor(c n / P), floor((c + 1) n / P)) (``FaceTail.starts``), so
    # c = floor(((t + 1) P - 1) / n), computed rather than loaded (a load here would delay the loads after it)
    return ((t + 1) * chunks - 1) // nodes


@wp.func
def tail_value(coef: wp.array2d(dtype=wp.float64), y: wp.array2d(dtype=wp.float64), z: wp.array(dtype=wp.float64),
               t: int, x0: wp.float64, x1: wp.float64):
    # x of tail node t from the partitioned solve and the head's last node (x0, x1):
    #   x_k = y_k - V_k l_{c-1} - W_k f_{c+1} + S_k x_{M-1}   (l_{-1} = 0, f_P = 0: in T; x_{M-1} in S)
    c = tail_chunk(t, y.shape[0], z.shape[0] // 4)
    v0 = y[t, 0]
    v1 = y[t, 1]
    if c > 0:
        a0, a1 = times22(coef, t, TAIL_V, z[4 * c - 2], z[4 * c - 1])
        v0 = v0 - a0
        v1 = v1 - a1
    if 4 * c + 4 < z.shape[0]:
        b0, b1 = times22(coef, t, TAIL_W, z[4 * c + 4], z[4 * c + 5])
        v0 = v0 - b0
        v1 = v1 - b1
    s0, s1 = times22(coef, t, TAIL_S, x0, x1)
    return v0 + s0, v1 + s1


@wp.func
def write_tail_node(u: wp.array2d(dtype=Any), w: wp.array2d(dtype=Any), coef: wp.array2d(dtype=wp.float64),
                    y: wp.array2d(dtype=wp.float64), z: wp.array(dtype=wp.float64), j: int, head: int, t: int,
                    x0: wp.float64, x1: wp.float64, ctl: wp.array(dtype=wp.int32), report: int):
    # tail node t of face row j written (``tail_value``); report = 1: a value not finite is the step's solve
    # failure, unless it has an error already
    v0, v1 = tail_value(coef, y, z, t, x0, x1)
    u[j, head + t] = u.dtype(v0)
    w[j, head + t] = w.dtype(v1)
    if report == 1 and not (wp.isfinite(v0) and wp.isfinite(v1)) and ctl[ERROR] == 0:
        ctl[ERROR] = BOUNDARY_NOT_CONVERGED
        ctl[ERROR_STEP] = ctl[STEP] + 1


@wp.kernel
def tail_write(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    coef: wp.array2d(dtype=wp.float64),
    y: wp.array2d(dtype=wp.float64),
    z: wp.array(dtype=wp.float64),
    side: int,
    head: int,
    ctl: wp.array(dtype=wp.int32),
    slot: int,
):
    # a condensed tail written, a thread a node: x_k = T_k + S_k x_{head-1} at node head + t of the face, from the
    # head's last node as solved (the top's: contact.tail_test writes it in the step), or T (head = 0: a free
    # bottom whole, before the search);
    # a value not finite is the step's solve failure, unless it has an error already
    if skipped(ctl, slot):
        return
    t = wp.tid()
    j = face_row(side, u.shape[0])
    x0 = wp.float64(0.0)
    x1 = wp.float64(0.0)
    if head > 0:
        x0 = wp.float64(u[j, head - 1])
        x1 = wp.float64(w[j, head - 1])
    write_tail_node(u, w, coef, y, z, j, head, t, x0, x1, ctl, 1)


@wp.func
def face_solve_direct(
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
    system: wp.array3d(dtype=Any),
    lane: int,
    threads: int,
    closed: int,
    tail: wp.array2d(dtype=wp.float64),
    tail_z: wp.array(dtype=wp.float64),
):
    # the surface solve of a step by one block, directly (``solve_face_system``): returns (sweeps = 0, failed:
    # a value of this thread's not finite; the caller reduces it over the block with what it reduces next);
    # ``face_solve_sweeps``' signature (tolerance and max_sweeps unused)
    bad = solve_face_system(u, w, top_mode, top_value, band, body, h, axisymmetric, mirror, faces, cols, system,
                            lane, threads, closed, tail, tail_z)
    return int(0), bad


@wp.func
def face_solve_sweeps(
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
    system: wp.array3d(dtype=Any),
    lane: int,
    threads: int,
    closed: int,
    tail: wp.array2d(dtype=wp.float64),
    tail_z: wp.array(dtype=wp.float64),
):
    # the surface solve of a step by one block, by sweeps to tolerance (``sweep_to_tolerance``): returns (sweeps,
    # failed, the same in all threads); ``face_solve_direct``'s signature (system and tail_z unused: the tail's
    # T at the head's next node is in the face row, ``search_contact``)
    return sweep_to_tolerance(u, w, top_mode, top_value, band, body, h, axisymmetric, mirror, faces, cols,
                              tolerance, max_sweeps, lane, threads, closed, tail)


def face_solve(direct: bool, held: int = 0):
    """The one-block face solve of a kernel built for it (``wp.static``: the others are not compiled in, so that
    they cost no registers): the sweeps, the direct solve, or the direct solve of faces whose equations fit the
    block's threads ``held`` = 1, 2 or 4 to a thread (``solve_held_system``, ``solve_paired_system``,
    ``solve_quad_system``)."""
    if not direct:
        return face_solve_sweeps
    return {0: face_solve_direct, 1: solve_held_system, 2: solve_paired_system, 4: solve_quad_system}[int(held)]


@functools.cache
def solve_faces_kernel(direct: bool, held: int = 0):
    """``solve_faces`` built for one face solve (``face_solve``: the sweeps, direct, direct on held faces)."""

    @wp.kernel(module="unique", enable_backward=False)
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
        slot: int,
        stencil: wp.array2d(dtype=Any),
        body_here: int,
        system: wp.array3d(dtype=Any),
        tail: wp.array2d(dtype=wp.float64),
        tail_z: wp.array(dtype=wp.float64),
    ):
        # the whole surface solve in one block (launched with dim = block_dim; one thread on the CPU), after
        # face_body_force (body_here = 1: the body computed here first); its sweeps and a failure counted in ctl;
        # close = 1: then the step's close (``close_step``); the tail's arrays are not read (whole faces); a step
        # after the device stopped does nothing (``skipped``)
        lane = wp.tid()
        if skipped(ctl, slot):
            if lane == 0 and close == 1:
                pass_on_skip(ctl, slot)
            return
        if body_here == 1:
            face_body_in_block(u, w, stencil, mirror, body, faces, cols, lane, wp.block_dim())
        sweeps, failed = wp.static(face_solve(direct, held))(u, w, top_mode, top_value, band, body, h,
                                                             axisymmetric, mirror, faces, cols, tolerance,
                                                             max_sweeps, system, lane, wp.block_dim(), 0, tail,
                                                             tail_z)
        if wp.static(direct):  # (this thread's failure: over the block)
            failed = block_max(failed, lane, wp.block_dim())
        if lane == 0:
            ctl[SWEEPS] = sweeps
            ctl[STEP_SWEEPS] = ctl[STEP_SWEEPS] + sweeps
            if failed == 1 and ctl[ERROR] == 0:
                ctl[ERROR] = BOUNDARY_NOT_CONVERGED
                ctl[ERROR_STEP] = ctl[STEP] + 1
            if close == 1:
                close_step(ctl, running, log, energy, 0, slot)

    return solve_faces
