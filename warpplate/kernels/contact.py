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
two sets is kept (``CHATTER``). One step: predict_penetration, first_contact_set, (the solver's face_body_force),
then the whole iteration with its surface solves in one block (search_contact: the face forces are banded during
it, so it touches only the face rows), then summarize_contact, face_tension, locate_face_tension and
finish_contact.

``ind`` (float64): the indenter, ``cnt`` (int32): the search's counters, ``red`` (field dtype): reductions.
"""

from typing import Any

import warp as wp

from .control import (BOUNDARY_NOT_CONVERGED, CONTACT_BEYOND_OBSERVE, CONTACT_NOT_RESOLVED, ERROR, ERROR_STEP,
                      LOG_FORCE, LOG_INNER, LOG_NODES, LOG_OUTCOME, LOG_OVERLAP, LOG_PENETRATION, LOG_PREVIOUS,
                      LOG_RELEASED, LOG_SXX, LOG_SXX_NODE, LOG_TENSION, LOG_TRIALS, LOG_WORK, LOG_ZONES, STEP,
                      STEP_SWEEPS, SWEEPS)
from .diagnostics import stress_at
from .elastodynamics import lateral_weight
from .surfaces import DISPLACEMENT, TRACTION, band_force, block_barrier, sweep_to_tolerance

wp.set_module_options({"enable_backward": False})  # no adjoints: compile the forward kernels only

# ind slots
P = wp.constant(0)  # penetration at level n
P_PREV = wp.constant(1)  # at level n - 1
FORCE = wp.constant(2)  # total contact force at level n (negative in compression)
P_NEW = wp.constant(3)  # at level n + 1
WORK = wp.constant(4)  # work done on the plate, sum_n -F^n (p^{n+1} - p^{n-1}) / 2 (the scheme's identity)
IND_SIZE = 5

# cnt slots
TRIAL = wp.constant(0)
FINAL = wp.constant(1)  # one last solve after a cycle, then stop
OUTCOME = wp.constant(2)
K = wp.constant(3)  # outermost contact node + 1
ZONES = wp.constant(4)
INNER = wp.constant(5)
N_CONTACT = wp.constant(6)  # K of the accepted set at level n
TOUCHED = wp.constant(7)
SEPARATED = wp.constant(8)
STOP_AT_SEPARATION = wp.constant(9)
SXX_NODE = wp.constant(10)
RELEASED = wp.constant(11)  # nodes released in tension this step
CNT_SIZE = 12

# red slots
RED_FORCE = wp.constant(0)  # sum of the reactions F_w over the trial set
RED_STRESS = wp.constant(1)  # largest |sigma| over the trial set
RED_TENSION = wp.constant(2)  # largest sigma over the accepted set
RED_OVERLAP = wp.constant(3)  # largest f - w outside it
RED_SXX = wp.constant(4)  # largest sigma_xx on the face
RED_SIZE = 5

vec8d = wp.types.vector(length=8, dtype=wp.float64)  # a trial's tally: hashes (members, penetrating, tensile; two
# each) and the penetrating and tensile counts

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
def node_hash(i: int, salt: int):
    # a 20-bit pseudo-random weight of node i (integer-valued float64: sums of nx of them are exact)
    x = wp.uint32(i) * wp.uint32(747796405) + wp.uint32(salt * 40503 + 12345)
    x = (x ^ (x >> wp.uint32(16))) * wp.uint32(73244475)
    x = (x ^ (x >> wp.uint32(16))) * wp.uint32(73244475)
    x = x ^ (x >> wp.uint32(16))
    return wp.float64(x & wp.uint32(1048575)) + wp.float64(1.0)


@wp.kernel
def predict_penetration(
    ind: wp.array(dtype=wp.float64),
    table: wp.array(dtype=wp.float64),
    ctl: wp.array(dtype=wp.int32),
    cnt: wp.array(dtype=wp.int32),
    red: wp.array(dtype=Any),
    dt2_over_mass: wp.float64,
    impact: int,
):
    # p^{n+1}: the rigid body's leapfrog p^{n+1} = 2 p^n - p^{n-1} + dt^2 F^n / m, or the prescribed table
    if impact == 1:
        ind[P_NEW] = wp.float64(2.0) * ind[P] - ind[P_PREV] + dt2_over_mass * ind[FORCE]
    else:
        ind[P_NEW] = table[ctl[STEP] + 1]
    cnt[K] = 0
    cnt[ZONES] = 0
    cnt[INNER] = 1 << 30
    cnt[SXX_NODE] = 1 << 30
    big = red.dtype(1.0e30)
    red[RED_TENSION] = -big
    red[RED_OVERLAP] = -big
    red[RED_SXX] = -big


@wp.kernel
def first_contact_set(
    in_contact: wp.array(dtype=wp.int32),
    shape: wp.array(dtype=Any),
    ind: wp.array(dtype=wp.float64),
    cnt: wp.array(dtype=wp.int32),
):
    # with no contact at level n (first touch, or after separation): the paper's S0, the nodes of the undeformed
    # face inside the indenter; otherwise the search starts from the set of level n
    i = wp.tid()
    if cnt[N_CONTACT] != 0:
        return
    p = ind[P_NEW]
    in_contact[i] = 0
    if i < in_contact.shape[0] - 1 and p > wp.float64(0.0) and wp.float64(shape[i]) <= p:
        in_contact[i] = 1


@wp.kernel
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
    omega: Any,
    faces: int,
    cols: int,
    tolerance: Any,
    max_sweeps: int,
    every: int,
    ctl: wp.array(dtype=wp.int32),
    in_contact: wp.array(dtype=wp.int32),
    shape: wp.array(dtype=Any),
    ind: wp.array(dtype=wp.float64),
    stress: wp.array(dtype=Any),
    gap: wp.array(dtype=Any),
    verdict: wp.array(dtype=wp.int32),
    cnt: wp.array(dtype=wp.int32),
    red: wp.array(dtype=Any),
    seen: wp.array2d(dtype=wp.float64),
):
    # The contact-edge iteration of one step in one block (dim = block_dim; one thread on the CPU), after
    # first_contact_set and face_body_force. Each trial: impose the set (w = f = p - shape in contact, zero
    # traction outside), sweep the faces to tolerance, test
    #   stress[i] = sigma_yy = F_w / A_i in contact (F_w banded: body + band . face), gap[i] = f_i - w_i outside,
    # classify (a) violated: sigma > 1e-9 max |sigma|; (b) violated: f - w > 1e-9 |p|, and decide: join the
    # penetrating nodes, else release the tensile ones, else accept; a new set met before in this step is a
    # cycle (two 20-bit hashes of the members, sums exact in float64). Thread `lane` owns nodes lane + k threads.
    # The arguments up to ctl are solve_faces'.
    lane = wp.tid()
    threads = wp.block_dim()
    nx = u.shape[1]
    zero = h.dtype(0.0)
    p_new = ind[P_NEW]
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
    smax = zero
    searching = int(1)
    while searching == 1:
        i = lane
        while i < nx:
            if in_contact[i] == 1:
                top_mode[i] = DISPLACEMENT
                top_value[i] = h.dtype(p_new - wp.float64(shape[i]))
            else:
                top_mode[i] = TRACTION
                top_value[i] = zero
            i = i + threads
        block_barrier(zero)
        sweeps, failed = sweep_to_tolerance(u, w, top_mode, top_value, band, body, h, axisymmetric, mirror, omega,
                                            faces, cols, tolerance, max_sweeps, every, lane, threads)
        total = total + sweeps
        # (a), (b): the reactions over the set, the gaps outside
        f_sum = zero
        s_max = zero
        i = lane
        while i < nx:
            stress[i] = zero
            gap[i] = zero
            if i == nx - 1 or (i == 0 and mirror == 0):
                gap[i] = -h.dtype(1.0e30)
            elif in_contact[i] == 1:
                fw = body[0, i, 1] + band_force(u, w, band, 0, 0, i, 1)
                sigma = fw / lateral_weight(i, h, axisymmetric)
                stress[i] = sigma
                f_sum = f_sum + fw
                s_max = wp.max(s_max, wp.abs(sigma))
            else:
                gap[i] = h.dtype(p_new - wp.float64(shape[i])) - w[0, i]
            i = i + threads
        force = wp.tile_extract(wp.tile_sum(wp.tile(f_sum)), 0)
        smax = block_barrier(s_max)
        tol_stress = h.dtype(1.0e-9) * smax
        # classify: hashes of the members, the penetrating and the tensile nodes, and their counts
        tally = vec8d()
        i = lane
        while i < nx:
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
        sums = wp.tile_sum(wp.tile(tally, preserve_type=True))
        tot = wp.tile_extract(sums, 0)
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
        block_barrier(zero)  # all threads have read seen[] before it is written
        if lane == 0:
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
        while i < nx:
            if action == JOIN and verdict[i] == PENETRATING:
                in_contact[i] = 1
            elif action == LEAVE and verdict[i] == TENSILE:
                in_contact[i] = 0
            i = i + threads
    if lane == 0:
        cnt[TRIAL] = trial
        cnt[FINAL] = final
        cnt[OUTCOME] = outcome
        cnt[RELEASED] = released
        red[RED_FORCE] = force
        red[RED_STRESS] = smax
        ctl[SWEEPS] = sweeps
        ctl[STEP_SWEEPS] = ctl[STEP_SWEEPS] + total
        if ctl[ERROR] == 0:
            if failed == 1:
                ctl[ERROR] = BOUNDARY_NOT_CONVERGED
                ctl[ERROR_STEP] = ctl[STEP] + 1
            elif unresolved == 1:
                ctl[ERROR] = CONTACT_NOT_RESOLVED
                ctl[ERROR_STEP] = ctl[STEP] + 1


@wp.kernel
def summarize_contact(
    in_contact: wp.array(dtype=wp.int32),
    stress: wp.array(dtype=Any),
    gap: wp.array(dtype=Any),
    cnt: wp.array(dtype=wp.int32),
    red: wp.array(dtype=Any),
):
    # the accepted set: outermost and innermost node, separate zones, largest sigma in it, largest f - w outside
    i = wp.tid()
    if in_contact[i] == 1:
        wp.atomic_max(cnt, K, i + 1)
        wp.atomic_min(cnt, INNER, i)
        wp.atomic_max(red, RED_TENSION, stress[i])
        if i == 0 or in_contact[i - 1] == 0:
            wp.atomic_add(cnt, ZONES, 1)
    else:
        wp.atomic_max(red, RED_OVERLAP, gap[i])


@wp.kernel
def face_tension(
    u: wp.array2d(dtype=Any),
    w: wp.array2d(dtype=Any),
    k2: Any,
    h: Any,
    axisymmetric: int,
    mirror: int,
    sxx: wp.array(dtype=Any),
    red: wp.array(dtype=Any),
):
    # sigma_xx (sigma_rr) along the face and its largest value (the far edge node left out): where a crack starts
    i = wp.tid()
    a, b, c, d = stress_at(u, w, 0, i, k2, h, axisymmetric, mirror)
    sxx[i] = a
    if i < sxx.shape[0] - 1:
        wp.atomic_max(red, RED_SXX, a)


@wp.kernel
def locate_face_tension(sxx: wp.array(dtype=Any), red: wp.array(dtype=Any), cnt: wp.array(dtype=wp.int32)):
    # the first node of the largest sigma_xx
    i = wp.tid()
    if i < sxx.shape[0] - 1 and sxx[i] == red[RED_SXX]:
        wp.atomic_min(cnt, SXX_NODE, i)


@wp.kernel
def finish_contact(
    ind: wp.array(dtype=wp.float64),
    cnt: wp.array(dtype=wp.int32),
    red: wp.array(dtype=Any),
    x: wp.array(dtype=wp.float64),
    observe: wp.float64,
    mirror_factor: wp.float64,
    ctl: wp.array(dtype=wp.int32),
    running: wp.array(dtype=wp.int32),
    log: wp.array2d(dtype=wp.float64),
):
    # one thread: accept the set, advance the indenter, log the step
    n = ctl[STEP] + 1
    row = (n - 1) % log.shape[0]
    k = cnt[K]
    force = wp.float64(red[RED_FORCE]) * mirror_factor
    if k > 0 and x[k - 1] > observe and ctl[ERROR] == 0:
        ctl[ERROR] = CONTACT_BEYOND_OBSERVE
        ctl[ERROR_STEP] = n
    if k == 0 and cnt[TOUCHED] == 1:
        cnt[OUTCOME] = SEPARATION
        cnt[SEPARATED] = 1
        if cnt[STOP_AT_SEPARATION] == 1:
            running[0] = 0
    if k > 0:
        cnt[TOUCHED] = 1
    log[row, LOG_PENETRATION] = ind[P_NEW]
    log[row, LOG_PREVIOUS] = ind[P]
    log[row, LOG_FORCE] = force
    log[row, LOG_NODES] = wp.float64(k)
    log[row, LOG_TRIALS] = wp.float64(cnt[TRIAL])
    log[row, LOG_OUTCOME] = wp.float64(cnt[OUTCOME])
    log[row, LOG_TENSION] = wp.float64(red[RED_TENSION])
    log[row, LOG_OVERLAP] = wp.float64(red[RED_OVERLAP])
    log[row, LOG_ZONES] = wp.float64(cnt[ZONES])
    log[row, LOG_INNER] = wp.float64(cnt[INNER])
    log[row, LOG_SXX] = wp.float64(red[RED_SXX])
    log[row, LOG_SXX_NODE] = wp.float64(cnt[SXX_NODE])
    log[row, LOG_RELEASED] = wp.float64(cnt[RELEASED])
    ind[WORK] = ind[WORK] - ind[FORCE] * (ind[P_NEW] - ind[P_PREV]) * wp.float64(0.5)
    log[row, LOG_WORK] = ind[WORK]
    ind[P_PREV] = ind[P]
    ind[P] = ind[P_NEW]
    ind[FORCE] = force
    cnt[N_CONTACT] = k
