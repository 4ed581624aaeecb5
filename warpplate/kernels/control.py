"""Device-side control of a time step: counters, error codes and the per-step log.

With these the whole step (interior, surface sweeps to tolerance, contact-edge search, force, indenter ODE) is a
fixed sequence of launches with no host read inside, so it can be captured once as a graph (CUDA, or Warp's CPU
graphs) and replayed; the iterative parts (the sweeps, the contact-edge iteration) loop inside one-block kernels,
and a step runs only while the device has not stopped: each kernel of a step reads the step's go slot (``GO`` + the
parity of its level count, a launch constant of the captured step) and returns at once if it is 0 (``skipped``);
the kernel that closes a step sets the other slot, the next step's, to ``running`` (0 once stopped), and the
closer of a skipped step sets it to 0. So a graph of several steps needs no conditional node, and the kernels of
a step never see a flag that the same step changes (its interior runs beside the closing kernel).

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
