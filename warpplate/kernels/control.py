"""Device-side control of a time step: counters, error codes and the per-step log.

With these the whole step (interior, surface sweeps to tolerance, contact-edge search, force, indenter ODE) is a
fixed sequence of launches with no host read inside, so it can be captured once as a graph (CUDA, or Warp's CPU
graphs) and replayed; the iterative parts (the sweeps, the contact-edge iteration) loop inside one-block kernels,
and a step runs only while the device has not stopped: each kernel of a step reads the step's go slot (``GO`` + the
parity of its level count, a launch constant of the captured step) and returns at once if it is 0 (``skipped``);
the kernel that closes a step sets the other slot, the next step's, to ``running`` (0 once stopped), and the
closer of a skipped step sets it to 0. So a graph of several steps needs no conditional node, and the kernels of
a step never see a flag that the same step changes (its interior runs beside the closing kernel). The one-block
kernels' barrier (``block_sync``) and block reductions (``block_reduction``) are here too.

``ctl`` (int32) slots, and the error codes a step can stop with (the host turns them into exceptions):
"""

from typing import Any

import warp as wp

wp.set_module_options({"enable_backward": False})  # no adjoints: compile the forward kernels only

STEP = wp.constant(0)  # time levels completed on the device
SWEEPS = wp.constant(1)  # sweeps of the current surface solve
STEP_SWEEPS = wp.constant(2)  # sweeps of the current step, all contact trials
ERROR = wp.constant(3)  # 0, or the first error code
ERROR_STEP = wp.constant(4)  # the step that raised it
GO = wp.constant(5)  # GO + p, p = the level count's parity: whether a step of that parity runs (1) or is skipped
ALWAYS = wp.constant(7)  # a slot that stays 1: the go slot of launches outside a step (diagnostics, a lone solve)
CTL_SIZE = 8

BOUNDARY_NOT_CONVERGED = wp.constant(1)
CONTACT_NOT_RESOLVED = wp.constant(2)
CONTACT_BEYOND_OBSERVE = wp.constant(3)

# columns of the per-step log (float64 rows, one per step, a ring of LOG_ROWS rows)
LOG_STEP = wp.constant(0)
LOG_SWEEPS = wp.constant(1)
LOG_PENETRATION = wp.constant(2)
LOG_PREVIOUS = wp.constant(3)  # penetration at the level before
LOG_FORCE = wp.constant(4)
LOG_NODES = wp.constant(5)  # outermost contact node + 1
LOG_TRIALS = wp.constant(6)
LOG_OUTCOME = wp.constant(7)
LOG_TENSION = wp.constant(8)
LOG_OVERLAP = wp.constant(9)
LOG_ZONES = wp.constant(10)
LOG_INNER = wp.constant(11)  # innermost contact node
LOG_SXX = wp.constant(12)  # largest sigma_xx (sigma_rr) on the face
LOG_SXX_NODE = wp.constant(13)
LOG_KINETIC = wp.constant(14)  # plate kinetic energy at n + 1/2 (NaN where not logged)
LOG_STRAIN = wp.constant(15)  # plate strain energy (1/2) u^{n+1}.K u^n
LOG_WORK = wp.constant(16)  # work done on the plate by the indenter so far
LOG_RELEASED = wp.constant(17)  # contact nodes released in tension during this step's search
LOG_COLUMNS = 18


@wp.func
def skipped(ctl: wp.array(dtype=wp.int32), slot: int):
    # a kernel of a step after the device stopped: it does nothing
    return ctl[slot] == 0


@wp.func
def set_next_go(ctl: wp.array(dtype=wp.int32), slot: int, go: int):
    # the closer of a step (one thread): the next step's go slot (the other parity's; none outside a step)
    if slot != ALWAYS:
        ctl[GO + GO + 1 - slot] = go


@wp.func
def pass_on_skip(ctl: wp.array(dtype=wp.int32), slot: int):
    # the closer of a skipped step (one thread): the next step is skipped too
    set_next_go(ctl, slot, 0)


@wp.func_native("WP_TILE_SYNC();")
def block_sync():
    # all threads of the block wait here and see each other's earlier writes (__syncthreads; the CPU's blocks
    # of cooperative threads alike)
    ...


# Block reductions (every thread of the block calls one and gets the same bits): on CUDA, where the block is a
# power of two of whole warps, the values are combined across each warp's 32 lanes by butterfly shuffles
# (x = join(x, x of lane l xor t), t = 16, 8, .., 1), each warp's result goes through a shared buffer (one
# barrier), and every group of `warps` lanes joins the buffer's values by butterflies again; else (the CPU, one
# lane a warp; other CUDA blocks) the threads' values go through the buffer REDUCE_SLOTS at a time and every
# thread joins them in the same order. One barrier more before the buffer is reused.
REDUCE_SLOTS = wp.constant(32)  # the buffer: a warp's result each (up to 1024 CUDA threads), or a round's values


@wp.func_native("""
#if defined(__CUDA_ARCH__)
return 32;
#else
return 1;
#endif
""")
def warp_lanes() -> int:
    # threads a warp has (the CPU: 1)
    ...


LANE_XOR = """
#if defined(__CUDA_ARCH__)
return __shfl_xor_sync(0xffffffffu, x, offset);
#else
return x;
#endif
"""


@wp.func_native(LANE_XOR)
def lane_xor(x: wp.float64, offset: int) -> wp.float64:
    # x of lane (this lane xor offset) of the warp, every lane taking part (the CPU: x)
    ...


@wp.func_native(LANE_XOR)
def lane_xor(x: wp.float32, offset: int) -> wp.float32:
    # the float32 overload
    ...


@wp.func_native(LANE_XOR)
def lane_xor(x: wp.int32, offset: int) -> wp.int32:
    # the int32 overload
    ...


def block_reduction(join, exchange):
    """A block reduction (above) by ``join`` (a @wp.func of two values); ``exchange(x, t)``: x of lane (this lane
    xor t) (``lane_xor`` for scalars, ``vector_lane_xor`` for vectors)."""

    @wp.func
    def reduce(x: Any, lane: int, threads: int):
        # join over the `threads` threads' x of the block; `lane` this thread's index in it
        part = wp.tile_empty(shape=(REDUCE_SLOTS,), dtype=type(x), storage="shared")
        warps = threads >> 5
        if warp_lanes() == 32 and warps * 32 == threads and (warps & (warps - 1)) == 0:
            # CUDA, a power of two of whole warps: butterflies within each warp, its result to the buffer, then
            # each group of `warps` lanes of every warp joins the buffer by butterflies again
            x = join(x, exchange(x, 16))
            x = join(x, exchange(x, 8))
            x = join(x, exchange(x, 4))
            x = join(x, exchange(x, 2))
            x = join(x, exchange(x, 1))
            wp.tile_scatter_masked(part, lane >> 5, x, (lane & 31) == 0)  # (a barrier)
            x = part[lane & (warps - 1)]
            t = warps >> 1
            while t > 0:
                x = join(x, exchange(x, t))
                t = t >> 1
            block_sync()
            return x
        # else (the CPU's one lane a warp; other CUDA blocks): the threads' values REDUCE_SLOTS at a time, joined
        # in order
        r = x
        base = int(0)
        while base < threads:
            k = lane - base
            wp.tile_scatter_masked(part, k, x, k >= 0 and k < REDUCE_SLOTS)  # (a barrier)
            for q in range(wp.min(REDUCE_SLOTS, threads - base)):
                v = part[q]
                if base == 0 and q == 0:
                    r = v
                else:
                    r = join(r, v)
            block_sync()
            base = base + REDUCE_SLOTS
        return r

    return reduce


@wp.func
def larger(a: Any, b: Any):
    return wp.max(a, b)


@wp.func
def plus(a: Any, b: Any):
    return a + b


@wp.func
def vector_lane_xor(v: Any, offset: int):
    # lane_xor of each component
    r = v
    for k in range(len(v)):
        r[k] = lane_xor(v[k], offset)
    return r


block_max = block_reduction(larger, lane_xor)  # the largest value (float32, float64, int32)
block_sum = block_reduction(plus, lane_xor)  # the sum
block_vector_sum = block_reduction(plus, vector_lane_xor)  # the sum of vectors (float64 components)
block_vector_max = block_reduction(larger, vector_lane_xor)  # the largest of each component of vectors


@wp.func_native("""
#if defined(__CUDA_ARCH__)
return clock64();
#else
return 0;
#endif
""")
def sm_clock() -> wp.int64:
    # the SM's cycle counter (0 on the CPU): the phase stamps of a timed kernel
    ...


@wp.func_native("""
#if defined(__CUDA_ARCH__)
long long t;
asm volatile("mov.u64 %0, %%globaltimer;" : "=l"(t));
return t;
#else
return 0;
#endif
""")
def global_ns() -> wp.int64:
    # the device's global timer in ns (0 on the CPU): converts a timed kernel's cycles to seconds
    ...


@wp.func
def close_step(ctl: wp.array(dtype=wp.int32), running: wp.array(dtype=wp.int32), log: wp.array2d(dtype=wp.float64),
               energy: wp.array(dtype=wp.float64), logged: int, slot: int):
    # close the step (one thread): its row of the log (with the plate's energies if they were computed), the step
    # counter (the step's sweep count starts again from zero); an error stops all further steps
    n = ctl[STEP] + 1
    row = (n - 1) % log.shape[0]
    log[row, LOG_STEP] = wp.float64(n)
    log[row, LOG_SWEEPS] = wp.float64(ctl[STEP_SWEEPS])
    ctl[STEP_SWEEPS] = 0
    nan = wp.float64(wp.nan)
    log[row, LOG_KINETIC] = nan
    log[row, LOG_STRAIN] = nan
    if logged == 1:
        log[row, LOG_KINETIC] = energy[0]
        log[row, LOG_STRAIN] = energy[1]
    ctl[STEP] = n
    if ctl[ERROR] != 0:
        running[0] = 0
    set_next_go(ctl, slot, running[0])


@wp.kernel
def finish_step(ctl: wp.array(dtype=wp.int32), running: wp.array(dtype=wp.int32), log: wp.array2d(dtype=wp.float64),
                energy: wp.array(dtype=wp.float64), logged: int, slot: int):
    # the step's close after its energies (otherwise the step's one-block kernel closes it)
    if skipped(ctl, slot):
        pass_on_skip(ctl, slot)
        return
    close_step(ctl, running, log, energy, logged, slot)


@wp.kernel
def load_at_step(
    top_value: wp.array(dtype=Any),
    profile: wp.array(dtype=Any),
    factor: wp.array(dtype=wp.float64),
    ctl: wp.array(dtype=wp.int32),
    slot: int,
):
    # prescribed normal stress at the new level: factor[n + 1] * profile
    if skipped(ctl, slot):
        return
    i = wp.tid()
    top_value[i] = profile.dtype(factor[ctl[STEP] + 1]) * profile[i]
