"""Contact between a rigid indenter and the top face: the contact-edge iteration as device kernels.

The indenter's lower surface sits at depth f_i = p - shape_i below the undeformed face (shape_i = shape(x_i) >= 0,
precomputed on the nodes). A trial contact set is a set of face nodes (``in_contact[i] = 1``):
    in contact:  w_i = f_i, zero shear (prescribed normal displacement)
    outside:     zero traction
and its test is the paper's pair of conditions:
    (a) sigma_i = F_w(i) / A_i <= 0 in contact        (compressive contact stress; F = -dE/du, the reaction)
    (b) w_i >= f_i outside                            (no interpenetration)
A failed test moves the set: penetrating nodes join (all at once), else tensile nodes leave; a set met before in
this step (found by two 20-bit hashes of its members, sums exact in float64) means a cycle: the union of the last
two sets is kept (``CHATTER``). One step is the solver's face_body_force, then one launch of one block
(``search_contact``): the indenter's prediction, the first trial set, the whole iteration with its surface solves
(the face forces are banded during it, so it touches only the face rows), the accepted set's summary, the face's
largest sigma_xx, and the step's log row. Where the top face's traction-free tail is condensed out of the search
(``warpplate.face_tail``), a launch over many blocks follows it (``tail_test``): the tail written from the head's
last node and its nodes tested (the face's largest sigma_xx, and (b), which a tail node that fails is a contact
beyond observe), then one of one block that joins their part to the log row (``tail_close``).

``ind`` (float64): the indenter, ``cnt`` (int32): the contact's state between steps.
"""

import functools
from typing import Any

import warp as wp

from .control import (BOUNDARY_NOT_CONVERGED, CONTACT_BEYOND_OBSERVE, CONTACT_NOT_RESOLVED, ERROR, ERROR_STEP,
                      LOG_FORCE, LOG_INNER, LOG_NODES, LOG_OUTCOME, LOG_OVERLAP, LOG_PENETRATION, LOG_PREVIOUS,
                      LOG_RELEASED, LOG_SXX, LOG_SXX_NODE, LOG_TENSION, LOG_TRIALS, LOG_WORK, LOG_ZONES, STEP,
                      STEP_SWEEPS, SWEEPS, block_reduction, block_sync, block_vector_sum, close_step, global_ns,
                      pass_on_skip, skipped, sm_clock, vector_lane_xor)
from .diagnostics import stress_at
from .elastodynamics import lateral_weight
from .surfaces import DISPLACEMENT, TRACTION, band_force, face_body_in_block, face_solve, write_tail_node

wp.set_module_options({"enable_backward": False})  # no adjoints: compile the forward kernels only

# ind slots
P = wp.constant(0)  # penetration at level n
P_PREV = wp.constant(1)  # at level n - 1
FORCE = wp.constant(2)  # total contact force at level n (negative in compression)
WORK = wp.constant(3)  # work done on the plate, sum_n -F^n (p^{n+1} - p^{n-1}) / 2 (the scheme's identity)
IND_SIZE = 4

# cnt slots
N_CONTACT = wp.constant(0)  # outermost contact node + 1 of the accepted set at level n
TOUCHED = wp.constant(1)
SEPARATED = wp.constant(2)
STOP_AT_SEPARATION = wp.constant(3)
CNT_SIZE = 4

vec12d = wp.types.vector(length=12, dtype=wp.float64)  # a trial's solve, test and summary (``trial_join``)
vec8d = wp.types.vector(length=8, dtype=wp.float64)  # a moving trial's tally: hashes (members, penetrating,
# tensile; two each) and the penetrating and tensile counts

# actions and outcomes
NONE = wp.constant(0)
JOIN = wp.constant(1)
LEAVE = wp.constant(2)
CONVERGED = wp.constant(0)
CHATTER = wp.constant(1)
SEPARATION = wp.constant(2)
OUTCOMES = ("converged", "chatter", "separated")

PENETRATING = wp.constant(1)
TENSILE = wp.constant(2)


@wp.func
def trial_join(a: vec12d, b: vec12d):
    # a trial's solve and test of two parts in one block reduction (float64: the threads' partial sums added):
    # the reaction (0, a sum), the largest |sigma| (1), the solve's failure (2), the penetrating nodes (10, a
    # sum); and the set's summary, the step's if the set is accepted: the outermost node + 1, -innermost node,
    # tension, overlap (3-6, maxima), the face's largest sigma_xx and its first node (7, 9: the larger, of equal
    # ones the smaller node), the number of zones (8, a sum)
    sxx = a[7]
    at = a[9]
    if b[7] > sxx or (b[7] == sxx and b[9] < at):
        sxx = b[7]
        at = b[9]
    return vec12d(a[0] + b[0], wp.max(a[1], b[1]), wp.max(a[2], b[2]), wp.max(a[3], b[3]), wp.max(a[4], b[4]),
                  wp.max(a[5], b[5]), wp.max(a[6], b[6]), sxx, a[8] + b[8], at, a[10] + b[10], wp.float64(0.0))


block_trial_join = block_reduction(trial_join, vector_lane_xor)  # trial_join over a block


@wp.func
def node_hash(i: int, salt: int):
    # a 20-bit pseudo-random weight of node i (integer-valued float64: sums of nx of them are exact)
    x = wp.uint32(i) * wp.uint32(747796405) + wp.uint32(salt * 40503 + 12345)
    x = (x ^ (x >> wp.uint32(16))) * wp.uint32(73244475)
    x = (x ^ (x >> wp.uint32(16))) * wp.uint32(73244475)
    x = x ^ (x >> wp.uint32(16))
    return wp.float64(x & wp.uint32(1048575)) + wp.float64(1.0)


@wp.func
def impose_set(in_contact: wp.array(dtype=wp.int32), shape: wp.array(dtype=Any), top_mode: wp.array(dtype=wp.int32),
               top_value: wp.array(dtype=Any), p: wp.float64, i: int):
    # the trial set's condition at node i: w = f = p - shape in contact, zero traction outside
    if in_contact[i] == 1:
        top_mode[i] = DISPLACEMENT
        top_value[i] = shape.dtype(p - wp.float64(shape[i]))
    else:
        top_mode[i] = TRACTION
        top_value[i] = shape.dtype(0.0)


# stamps of a timed search (``search_contact_kernel(direct, timed=True)``: benchmarks/search_phases.py), SM clock
# cycles read by thread 0 at the end of each phase; trial t's four at TRIAL_STAMPS + 4 t (the first TIMED_TRIALS)
STAMP_START = wp.constant(0)
STAMP_BODY = wp.constant(1)  # the face body (narrow faces)
STAMP_SET = wp.constant(2)  # the prediction and the first set imposed
TRIAL_STAMPS = wp.constant(3)  # + 0: the face solve, 1: (a) and (b) and their reduction, 2: the tally, 3: the move
TIMED_TRIALS = wp.constant(8)
STAMP_SUMMARY = wp.constant(35)  # the accepted set's summary (a condensed tail's nodes: in tail_test, after)
STAMP_END = wp.constant(36)  # the log row and the step's close
STAMP_NS = wp.constant(37)  # the global timer (ns) at the start and at the end: 37, 38 (cycles -> seconds)
STAMPS = 39


@wp.func
def stamp(clock: wp.array(dtype=wp.int64), slot: int, lane: int, t: wp.int64):
    if lane == 0:
        clock[slot] = t


@wp.func
def stamp_trial(clock: wp.array(dtype=wp.int64), trial: int, k: int, lane: int, t: wp.int64):
    if lane == 0 and trial < TIMED_TRIALS:
        clock[TRIAL_STAMPS + 4 * trial + k] = t


@functools.cache
def search_contact_kernel(direct: bool, timed: bool = False, held: int = 0, condensed: bool = False):
    """``search_contact`` built for one face solve (``surfaces.face_solve``: the sweeps, direct, or direct on
    faces whose equations fit the block's threads ``held`` = 1 or 2 to a thread), and for a top face whose tail is ``condensed`` or not
    (without, the tail's code is not in the kernel: its registers and their spills); ``timed``: with the phase
    stamps (``clock``; untimed, the argument is not touched)."""

    @wp.kernel(module="unique", enable_backward=False)
    def search_contact(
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
        k2: Any,
        in_contact: wp.array(dtype=wp.int32),
        shape: wp.array(dtype=Any),
        ind: wp.array(dtype=wp.float64),
        table: wp.array(dtype=wp.float64),
        dt2_over_mass: wp.float64,
        impact: int,
        stress: wp.array(dtype=Any),
        gap: wp.array(dtype=Any),
        verdict: wp.array(dtype=wp.int32),
        cnt: wp.array(dtype=wp.int32),
        seen: wp.array2d(dtype=wp.float64),
        x: wp.array(dtype=wp.float64),
        observe: wp.float64,
        mirror_factor: wp.float64,
        clock: wp.array(dtype=wp.int64),
        head: int,
    ):
        # The contact part of one step in one block (dim = block_dim; one thread on the CPU), after face_body_force
        # (body_here = 1: the face body computed here first, ``face_body_in_block``).
        # The indenter's p^{n+1}: the rigid body's leapfrog p^{n+1} = 2 p^n - p^{n-1} + dt^2 F^n / m, or the
        # prescribed table. The first trial set: level n's, or with no contact at level n (first touch, or after
        # separation) the paper's S0, the nodes of the undeformed face inside the indenter. Each trial: impose the set
        # (w = f = p - shape in contact, zero traction outside), sweep the faces to tolerance, test
        #   stress[i] = sigma_yy = F_w / A_i in contact (F_w banded: body + band . face), gap[i] = f_i - w_i outside,
        # with the set's summary (outermost and innermost node, zones, tension, overlap, the face's largest
        # sigma_xx (sigma_rr) and where: the step's if the set is accepted) in the same pass and block reduction;
        # (a) violated: sigma > 1e-9 max |sigma|; (b) violated: f - w > 1e-9 |p|. Where neither is (the
        # reduction's penetrating count, and its tension against 1e-9 max |sigma|), accept; else classify the
        # nodes and decide: join the penetrating nodes, else release the tensile ones; a new set met before in
        # this step is a cycle (two 20-bit hashes of the members, sums exact in float64). Then the step's log
        # row; the indenter moves on. Thread `lane`
        # owns nodes lane + k threads. The arguments up to `tail_z` are solve_faces' (close = 1: the kernel also
        # closes the step, ``close_step``). head > 0: the top face from node `head` on is its condensed tail
        # (``warpplate.face_tail``: tail_chunks and tail_interfaces ran before, into tail_z): the trials solve and
        # test [0, head), and the accepted set's x_{head-1} then gives the tail, which the launches after this
        # one write and test (``tail_test``, ``tail_close``: a penetrating node is a contact beyond observe), over
        # many blocks; the last of them closes the step.
        lane = wp.tid()
        if skipped(ctl, slot):  # a step after the device stopped
            if lane == 0 and close == 1:
                pass_on_skip(ctl, slot)
            return
        threads = wp.block_dim()
        nx = u.shape[1]
        zero = h.dtype(0.0)
        closed = int(0)
        end = nx  # the nodes the trials solve and test
        if wp.static(condensed):  # (else closed stays 0, and the tail's code is not compiled in)
            if head > 0:
                closed = 1
                end = head
        if wp.static(timed):
            stamp(clock, STAMP_NS, lane, global_ns())
            stamp(clock, STAMP_START, lane, sm_clock())
        if body_here == 1:
            face_body_in_block(u, w, stencil, mirror, body, faces, cols, lane, threads)
        if wp.static(timed):
            stamp(clock, STAMP_BODY, lane, sm_clock())
        n = ctl[STEP] + 1
        p_new = wp.float64(0.0)
        if impact == 1:
            p_new = wp.float64(2.0) * ind[P] - ind[P_PREV] + dt2_over_mass * ind[FORCE]
        else:
            p_new = table[n]
        first = cnt[N_CONTACT] == 0
        if closed == 1 and lane == 0:  # the head's next node holds T (read by the sweeps; the direct solve's
            u[0, head] = h.dtype(tail_z[0])  # closure reads tail_z)
            w[0, head] = h.dtype(tail_z[1])
        i = lane
        while i < end:
            if first:
                in_contact[i] = 0
                if i < nx - 1 and p_new > wp.float64(0.0) and wp.float64(shape[i]) <= p_new:
                    in_contact[i] = 1
            impose_set(in_contact, shape, top_mode, top_value, p_new, i)
            i = i + threads
        tol_gap = h.dtype(wp.float64(1.0e-9) * wp.max(wp.abs(p_new), wp.float64(1.0e-30)))
        trial = int(0)
        final = int(0)
        outcome = CONVERGED
        released = int(0)
        action = NONE
        total = int(0)
        sweeps = int(0)
        failed = int(0)
        unresolved = int(0)
        force = zero
        outer = int(0)
        inner = int(1 << 30)
        zones = int(0)
        tension = zero
        overlap = zero
        sxx_max = zero
        sxx_at = int(1 << 30)
        searching = int(1)
        if wp.static(timed):
            stamp(clock, STAMP_SET, lane, sm_clock())
        while searching == 1:
            block_sync()  # the set imposed on all nodes before the solve
            sweeps, failed = wp.static(face_solve(direct, held))(u, w, top_mode, top_value, band, body, h,
                                                                 axisymmetric, mirror, faces, wp.min(cols, end),
                                                                 tolerance, max_sweeps, system, lane, threads,
                                                                 closed, tail, tail_z)
            if wp.static(timed):
                stamp_trial(clock, trial, 0, lane, sm_clock())
            total = total + sweeps
            # (a), (b): the reactions over the set, the gaps outside; the set's summary (outermost and innermost
            # node, separate zones, largest sigma in it, largest f - w outside; sigma_xx along the face and the
            # first node of its largest value, the far edge node left out), the step's if the set is accepted
            f_sum = zero
            s_max = zero
            big = h.dtype(1.0e30)
            outer = int(0)
            inner = int(1 << 30)
            zones = int(0)
            tension = -big
            overlap = -big
            sxx = -big
            sxx_at = int(1 << 30)
            penetrating = int(0)
            i = lane
            while i < end:
                stress[i] = zero
                gap[i] = zero
                g = zero
                if i == nx - 1 or (i == 0 and mirror == 0):
                    g = -h.dtype(1.0e30)
                    gap[i] = g
                elif in_contact[i] == 1:
                    fu, fw = band_force(u, w, band, 0, 0, i, w[0, i])
                    fw = body[0, i, 1] + fw
                    sigma = fw / lateral_weight(i, h, axisymmetric)
                    stress[i] = sigma
                    f_sum = f_sum + fw
                    s_max = wp.max(s_max, wp.abs(sigma))
                else:
                    g = h.dtype(p_new - wp.float64(shape[i])) - w[0, i]
                    gap[i] = g
                if in_contact[i] == 1:
                    outer = i + 1
                    inner = wp.min(inner, i)
                    tension = wp.max(tension, stress[i])
                    if i == 0 or in_contact[i - 1] == 0:
                        zones = zones + 1
                else:
                    overlap = wp.max(overlap, g)
                    if g > tol_gap:
                        penetrating = penetrating + 1
                if i < nx - 1 and i < end - closed:  # (node head - 1 after the tail: its stress reads node head)
                    a, b, c, d = stress_at(u, w, 0, i, k2, h, axisymmetric, mirror)
                    if a > sxx:
                        sxx = a
                        sxx_at = i
                i = i + threads
            trial_part = vec12d(wp.float64(f_sum), wp.float64(s_max), wp.float64(failed), wp.float64(outer),
                                -wp.float64(inner), wp.float64(tension), wp.float64(overlap), wp.float64(sxx),
                                wp.float64(zones), wp.float64(sxx_at), wp.float64(penetrating), wp.float64(0.0))
            reaction = block_trial_join(trial_part, lane, threads)
            force = h.dtype(reaction[0])
            tol_stress = h.dtype(1.0e-9) * h.dtype(reaction[1])
            failed = int(reaction[2])  # (the direct solve's is this thread's)
            outer = int(reaction[3])
            inner = int(-reaction[4])
            tension = h.dtype(reaction[5])
            overlap = h.dtype(reaction[6])
            sxx_max = h.dtype(reaction[7])
            zones = int(reaction[8])
            sxx_at = int(reaction[9])
            if wp.static(timed):
                stamp_trial(clock, trial, 1, lane, sm_clock())
            # a move (some node penetrating, or one in contact tensile: the set's largest sigma > tol_stress):
            # classify: hashes of the members, the penetrating and the tensile nodes, and their counts
            tot = vec8d()
            if final == 0 and (reaction[10] > wp.float64(0.0) or tension > tol_stress):
                tally = vec8d()
                i = lane
                while i < end:
                    h1 = node_hash(i, 1)
                    h2 = node_hash(i, 2)
                    v = 0
                    if in_contact[i] == 1:
                        tally[0] = tally[0] + h1
                        tally[1] = tally[1] + h2
                        if stress[i] > tol_stress:
                            v = TENSILE
                            tally[4] = tally[4] + h1
                            tally[5] = tally[5] + h2
                            tally[7] = tally[7] + wp.float64(1.0)
                    elif gap[i] > tol_gap:
                        v = PENETRATING
                        tally[2] = tally[2] + h1
                        tally[3] = tally[3] + h2
                        tally[6] = tally[6] + wp.float64(1.0)
                    verdict[i] = v
                    i = i + threads
                tot = block_vector_sum(tally, lane, threads)
            if wp.static(timed):
                stamp_trial(clock, trial, 2, lane, sm_clock())
            # decide (every thread alike): the set after the move, and whether it was met before in this step
            action = NONE
            h1 = tot[0]
            h2 = tot[1]
            if final == 0:
                if tot[6] > wp.float64(0.0):
                    action = JOIN
                    h1 = tot[0] + tot[2]
                    h2 = tot[1] + tot[3]
                elif tot[7] > wp.float64(0.0):
                    action = LEAVE
                    h1 = tot[0] - tot[4]
                    h2 = tot[1] - tot[5]
            if action != NONE:
                met = int(0)
                if tot[0] == h1 and tot[1] == h2:
                    met = 1
                for k in range(trial):
                    if seen[k, 0] == h1 and seen[k, 1] == h2:
                        met = 1
                if met == 1:
                    outcome = CHATTER
                    if action == JOIN:
                        final = 1  # the union is the joined set: solve it once more, then stop
                    else:
                        action = NONE  # the union is the current set
            if lane == 0 and action != NONE:  # (row `trial` is read from the next trial on, after its barriers)
                seen[trial, 0] = tot[0]
                seen[trial, 1] = tot[1]
            if action == LEAVE:
                released = released + int(tot[7])
            trial = trial + 1
            if failed == 1:
                searching = 0
                action = NONE
            elif action == NONE:
                searching = 0
            elif trial >= seen.shape[0]:
                searching = 0
                action = NONE
                unresolved = 1
            i = lane
            while i < end:  # the move, and the new set imposed
                if action == JOIN and verdict[i] == PENETRATING:
                    in_contact[i] = 1
                elif action == LEAVE and verdict[i] == TENSILE:
                    in_contact[i] = 0
                if action != NONE:
                    impose_set(in_contact, shape, top_mode, top_value, p_new, i)
                i = i + threads
            if wp.static(timed):
                stamp_trial(clock, trial - 1, 3, lane, sm_clock())
        # (the accepted set is the last trial's: its summary is that trial's; a condensed tail's nodes join it in
        # tail_test and tail_close, after this kernel)
        if wp.static(timed):
            stamp(clock, STAMP_SUMMARY, lane, sm_clock())
        if lane == 0:
            if ctl[ERROR] == 0:
                if failed == 1:
                    ctl[ERROR] = BOUNDARY_NOT_CONVERGED
                    ctl[ERROR_STEP] = n
                elif unresolved == 1:
                    ctl[ERROR] = CONTACT_NOT_RESOLVED
                    ctl[ERROR_STEP] = n
            ctl[SWEEPS] = sweeps
            ctl[STEP_SWEEPS] = ctl[STEP_SWEEPS] + total
            f_total = wp.float64(force) * mirror_factor
            if outer > 0 and x[outer - 1] > observe and ctl[ERROR] == 0:
                ctl[ERROR] = CONTACT_BEYOND_OBSERVE
                ctl[ERROR_STEP] = n
            if outer == 0 and cnt[TOUCHED] == 1:
                outcome = SEPARATION
                cnt[SEPARATED] = 1
                if cnt[STOP_AT_SEPARATION] == 1:
                    running[0] = 0
            if outer > 0:
                cnt[TOUCHED] = 1
            row = (n - 1) % log.shape[0]
            log[row, LOG_PENETRATION] = p_new
            log[row, LOG_PREVIOUS] = ind[P]
            log[row, LOG_FORCE] = f_total
            log[row, LOG_NODES] = wp.float64(outer)
            log[row, LOG_TRIALS] = wp.float64(trial)
            log[row, LOG_OUTCOME] = wp.float64(outcome)
            log[row, LOG_TENSION] = wp.float64(tension)
            log[row, LOG_OVERLAP] = wp.float64(overlap)
            log[row, LOG_ZONES] = wp.float64(zones)
            log[row, LOG_INNER] = wp.float64(inner)
            log[row, LOG_SXX] = wp.float64(sxx_max)
            log[row, LOG_SXX_NODE] = wp.float64(sxx_at)
            log[row, LOG_RELEASED] = wp.float64(released)
            ind[WORK] = ind[WORK] - ind[FORCE] * (p_new - ind[P_PREV]) * wp.float64(0.5)
            log[row, LOG_WORK] = ind[WORK]
            ind[P_PREV] = ind[P]
            ind[P] = p_new
            ind[FORCE] = f_total
            cnt[N_CONTACT] = outer
            if close == 1:
                close_step(ctl, running, log, energy, 0, slot)
        if wp.static(timed):
            stamp(clock, STAMP_END, lane, sm_clock())
            stamp(clock, STAMP_NS + 1, lane, global_ns())

    return search_contact


@wp.kernel
def tail_test(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    shape: wp.array(dtype=Any),
    stress: wp.array(dtype=Any),
    gap: wp.array(dtype=Any),
    ind: wp.array(dtype=wp.float64),
    k2: Any,
    h: Any,
    axisymmetric: int,
    mirror: int,
    head: int,
    partial: wp.array(dtype=vec12d),
    ctl: wp.array(dtype=wp.int32),
    slot: int,
    coef: wp.array2d(dtype=wp.float64),
    tail_y: wp.array2d(dtype=wp.float64),
    tail_z: wp.array(dtype=wp.float64),
):
    # a condensed tail written and tested after the search (launch_tiled, a node i = head - 1 + block x threads
    # + lane a thread): the block writes its nodes of the tail (as surfaces.tail_write would) and the nodes just
    # outside its ends, which their blocks write too with the same bits, so that its stresses read no other
    # block's write; then sigma_xx at i < nx - 1 (node head - 1's reads the tail's first node, so the search left
    # it out), and outside contact the gap f - w (test (b), against 1e-9 |p^{n+1}|), which the search leaves as
    # stress = 0, gap = f - w; the block's part of trial_join into partial[block] (``tail_close`` joins them)
    b, lane = wp.tid()
    if skipped(ctl, slot):
        return
    nx = u.shape[1]
    i = head - 1 + b * wp.block_dim() + lane
    x0 = wp.float64(u[0, head - 1])
    x1 = wp.float64(w[0, head - 1])
    for e in range(-1, 2):  # its own node, and lane 0 / the last lane the one beyond the block's end
        t = i + e - head
        mine = e == 0 or (e == -1 and lane == 0) or (e == 1 and lane == wp.block_dim() - 1)
        if mine and t >= 0 and t < tail_y.shape[0]:
            write_tail_node(u, w, coef, tail_y, tail_z, 0, head, t, x0, x1, ctl, int(e == 0))
    block_sync()
    p_new = ind[P]
    tol_gap = h.dtype(wp.float64(1.0e-9) * wp.max(wp.abs(p_new), wp.float64(1.0e-30)))
    big = h.dtype(1.0e30)
    sxx = -big
    at = int(1 << 30)
    over = -big
    pen = int(0)
    if i < nx:
        if i < nx - 1:
            a, s_yy, s_xy, s_tt = stress_at(u, w, 0, i, k2, h, axisymmetric, mirror)
            if a > sxx:
                sxx = a
                at = i
        if i >= head:
            g = -big
            if i < nx - 1:
                g = h.dtype(p_new - wp.float64(shape[i])) - w[0, i]
                over = g
                if g > tol_gap:
                    pen = 1
            stress[i] = h.dtype(0.0)
            gap[i] = g
    part = vec12d(wp.float64(0.0), wp.float64(0.0), wp.float64(0.0), wp.float64(0.0), wp.float64(-1.0e30),
                  wp.float64(-1.0e30), wp.float64(over), wp.float64(sxx), wp.float64(0.0), wp.float64(at),
                  wp.float64(pen), wp.float64(0.0))
    red = block_trial_join(part, lane, wp.block_dim())
    if lane == 0:
        partial[b] = red


@wp.kernel
def tail_close(
    partial: wp.array(dtype=vec12d),
    ctl: wp.array(dtype=wp.int32),
    running: wp.array(dtype=wp.int32),
    log: wp.array2d(dtype=wp.float64),
    energy: wp.array(dtype=wp.float64),
    close: int,
    slot: int,
):
    # a condensed tail's part of the summary joined to the step's log row, which the search wrote (launch_tiled,
    # one block): the overlap, the face's largest sigma_xx (a tail node's only where larger: equal values keep the
    # head's) and a penetrating tail node (a contact beyond observe: the step's error unless it has one); close = 1:
    # then the step's close (``close_step``)
    b, lane = wp.tid()
    if skipped(ctl, slot):
        if lane == 0 and close == 1:
            pass_on_skip(ctl, slot)
        return
    low = wp.float64(-1.0e30)
    zero = wp.float64(0.0)
    acc = vec12d(zero, zero, zero, zero, low, low, low, low, zero, wp.float64(1 << 30), zero, zero)
    q = lane
    while q < partial.shape[0]:
        acc = trial_join(acc, partial[q])
        q = q + wp.block_dim()
    red = block_trial_join(acc, lane, wp.block_dim())
    if lane == 0:
        n = ctl[STEP] + 1
        row = (n - 1) % log.shape[0]
        log[row, LOG_OVERLAP] = wp.max(log[row, LOG_OVERLAP], red[6])
        if red[7] > log[row, LOG_SXX]:
            log[row, LOG_SXX] = red[7]
            log[row, LOG_SXX_NODE] = red[9]
        if red[10] > zero and ctl[ERROR] == 0:
            ctl[ERROR] = CONTACT_BEYOND_OBSERVE
            ctl[ERROR_STEP] = n
        if close == 1:
            close_step(ctl, running, log, energy, 0, slot)
