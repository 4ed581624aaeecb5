"""The elastodynamic plate solver: state on the device and a time step made of a fixed sequence of launches."""

from __future__ import annotations

import math
import os
from contextlib import nullcontext
from dataclasses import dataclass

import numpy as np

from .device import (node_priority_available, numpy_dtype, prepare_kernels, resident_blocks, run_by_node_priority,
                     select_device, warp_dtype)
from .face_tail import CHUNK_NODES
from .grid import Grid
from .problem import Problem

__all__ = ["Solver", "State", "BoundaryNotConverged", "stable_time_step", "spectral_time_step",
           "face_relaxation", "face_solve_for"]


CPU_SPLIT_POINTS = 600_000  # from this many points of the step's box the CPU's interior is one row block a core from
# parallel threads, below one launch in the step's graph (then several steps a graph): with the interior one row a
# thread, vectorised, threads cost 1.1-2.1x a step of the contact scene from 2e4 to 1e5 points, were even at 2e5 and 5e5
# and paid from 7e5 (0.79 / 0.96, float32 / float64) and 1e6 (0.78 / 0.79); whole runs to c1 t/H = 5 with the threshold
# at 2e4, the march's value, were 1.04-1.81x slower (``benchmarks/cpu_split.py --sizes 2e4 5e4 1e5 2e5 5e5 1e6 --split
# 2e4 never --runs 40 80``, docs/performance.md, eighteenth session)
ACTIVE_MARGIN_CELLS = 24  # cells beyond c1 t that the active region keeps (the scheme's signal ahead of c1 t)
ACTIVE_CHUNKS = 8  # the active region grows in steps of 1/8 of the grid (one captured graph per size)
ACTIVE_MIN_POINTS = 20000  # below this the captures of the region's sizes cost more than the region saves
LOG_ROWS = 256  # steps the device log holds between two host reads
CONDENSE_TAIL_FROM = 512  # CUDA: tail nodes from which the top face's tail is condensed (``condense_tail_for``) ...
CONDENSE_TAIL_FROM_FLOAT32_SWEEPS = 2048  # ... and with the float32 sweeps (few sweeps a step, so a whole face
# costs less, and the tails' kernels pay only on longer faces)
SPARE_SM_BELOW = 10_000_000  # CUDA: grid points below which the interior leaves an SM free (``spare_sm_for``)
FORK_AT_SEARCH_FROM = 100_000  # CUDA: grid points from which the second stream forks just before the search
DIRECT_FROM_FLOAT32 = 39_000_000  # CUDA: grid points from which float32's wide faces take the direct solve
PAIRS_FROM_CUDA = 8_000_000  # CUDA: grid points from which float32's march goes two columns a thread
PRIORITY_FROM = {"float32": 16_000_000, "float64": 16_000_000}  # CUDA: grid points from which the step's chain
# runs at the higher priority, the second stream forked at the start (``search_priority_for``) ...
PRIORITY_ROWS_BELOW = 20_000_000  # ... and below which the interior beside it marches PRIORITY_ROWS[precision]
PRIORITY_ROWS = {"float32": 3, "float64": 8}  # rows a thread at most (shorter blocks: ``priority_rows_for``),
# and the rows a thread of the interior's lead (``Solver.interior_lead``: its first blocks, dispatched first)
GRAPH_STEPS = (32, 8, 2)  # steps one graph of ``Solver.advance`` holds (the largest that fits is launched) ...
GRAPH_AMORTIZE_CPU = 64  # ... where the box of the active region serves this many times more steps (CPU) ...
GRAPH_AMORTIZE_CUDA = 256  # ... (CUDA; ``graph_steps_for``)
FACE_BODY_IN_BLOCK = 1024  # up to this many face nodes the one-block solve computes their body force itself (a
# few nodes per thread, one kernel fewer); wider faces get a launch of face_body_force over them first
FACE_BLOCK = 256  # threads of the one block that solves the faces on CUDA (one thread on the CPU; a module is
# compiled per block size, so it is fixed)
# rows one thread of advance_interior marches down (``interior_rows``): on the CPU's march (``Solver.interior_by_rows``
# False; the CPU's own interior is one row a thread, ``interior_by_rows_for``; one core runs the threads in turn) 8
# keeps the rows a column touches in the caches (the interior at 1e7 points: 101 / 99 ms against 143 / 202 ms with 16,
# float32 / float64, bench_step --scene contact); on CUDA 16 (the one value measured on a GPU so far), halved while the
# launch would have fewer than INTERIOR_THREADS_CUDA threads, about one wave of the H100 at the kernel's registers (132
# SMs x 672 threads in float32): with 16 rows a grid of 1e4 points has ~600 threads, each a chain of 16 dependent nodes
# (not yet measured on a GPU: benchmarks/interior_rows.py)
INTERIOR_ROWS_CPU = 8
INTERIOR_ROWS_CUDA = 16
INTERIOR_THREADS_CUDA = 1 << 16
INTERIOR_ROWS_FLOAT32_CUDA = 31  # ... and in float32 where 16 fill that and the step's chain is not at the higher
# priority (``interior_rows``) ...
INTERIOR_ROWS_PAIRS_CUDA = 8  # ... and two columns a thread (``Solver.interior_pairs``) where 16 fill it
INTERIOR_AHEAD_CPU = 1  # nodes a thread of the march loads ahead (``interior_ahead_for``)
INTERIOR_AHEAD_CUDA = {"float32": 1, "float64": 2}
# rows ahead whose lines the march fetches into L2 on CUDA (0: none; measured with the nodes ahead:
# ``interior_ahead_for``)
INTERIOR_PREFETCH_CUDA = {"float32": 4, "float64": 4}
INTERIOR_BLOCK = 256  # threads per block of the interior update
ENERGY_ROWS_CUDA = 64  # rows of a column one thread of the energy's sums adds up on CUDA (one atomic add each)
_POOL = None


def interior_rows(cpu: bool, rows: int, width: int, long_rows: bool = False, pairs: bool = False,
                  most: int = 0) -> int:
    """Rows one thread of ``advance_interior`` marches down, for an update of ``rows`` x ``width`` threads' columns
    (``pairs``: each thread two columns, ``Solver.interior_pairs``), at most ``most`` where that is not 0
    (``priority_rows_for``: on CUDA only). On CUDA 16, halved while the launch would
    have fewer than INTERIOR_THREADS_CUDA threads; where 16 fill that, INTERIOR_ROWS_PAIRS_CUDA with ``pairs``
    (two columns of 8 rows are the work of one column of 16: on an H100 the interior alone was fastest with 8 at
    4000^2, 5000^2 and 10000^2 points, 157.9 / 240.8 / 929.1 us against 160.5 / 250.4 / 983.3 with 16 and 165.9
    / 243.5 / 947.5 with 31, ``interior_rows.py --interior pairs --rows 8 16 31``), else with ``long_rows``
    (the solver: float32, the step's chain not at the higher priority) INTERIOR_ROWS_FLOAT32_CUDA.
    Measured on an H100 (docs/performance.md, fourteenth session; ``interior_rows.py --rows``, the interior
    alone, float32): 31 rows took 168.5 / 260.4 us / 1.01 ms against 16's 171.3 / 266.0 us / 1.02 ms at 4000^2 /
    5000^2 / 10000^2 points and never more than 1% above the best of 15 to 32 rows, where 20, 28 and 32 were up
    to 9% slower on some grids; the contact step (``bench_step.py --interior march marchr16``, the chain beside
    the interior forked at the search) 213.2 against 221.6 us at 1.6e7 points (30 rows) and 305.3 against 314.4
    at 2.5e7. In float64 16 was the best or within 1% (287.6 / 448.0 us / 1.73 ms); with the chain at the
    higher priority 16 was faster (float32 at 4e7 439.3 against 464.1 us with 27 rows, float64 at 2.5e7 462.2
    against 499.1 with 31): the chain's kernels wait for the interior's blocks to end, and longer rows make
    longer blocks."""
    if cpu:
        r = INTERIOR_ROWS_CPU
    else:
        r = INTERIOR_ROWS_CUDA
        while r > 1 and width * -(-rows // r) < INTERIOR_THREADS_CUDA:
            r //= 2
        if r == INTERIOR_ROWS_CUDA:
            r = INTERIOR_ROWS_PAIRS_CUDA if pairs else INTERIOR_ROWS_FLOAT32_CUDA if long_rows else r
    return min(r, most) if most else r


def priority_rows_for(cuda: bool, points: int, precision: str, priority: bool) -> int:
    """The most rows a thread of the interior marches beside the step's chain at the higher priority
    (``search_priority``) below PRIORITY_ROWS_BELOW grid points on CUDA: PRIORITY_ROWS[precision] (0: no limit).
    The chain's kernels wait among the interior's blocks for room on an SM, the longer the blocks the longer;
    shorter blocks make the interior itself slower (more threads, each row's neighbours loaded by more of them),
    which the larger grids, whose interior outlasts the chain the more, do not repay. On an H100 and an H200
    (docs/performance.md, nineteenth session; the contact step, ``bench_step.py --overlap priority --fork start
    --interior pairsrN``, float32 two columns a thread): at 1.6e7 points 186.4-189.2 us with 3 rows against
    204.2-210.3 with 8 (H100; H200 167.3 against 175.5-177.3), at 1.9e7 213.6 against 228.8 (H100), at 2.2e7
    243.7 against 240.7 (H100; H200 222.5 against 207.5); float64 (the march, ``marchrN``) at 1.6e7 323.7-325.1
    us with 8 against 333.2-336.2 with 16 and 351.6 with 4, at 2.2e7 415.2 against 418.3 (H100), at 2.5e7 468.4
    against 458.7 (H100; H200 419.1 against 394.5)."""
    return PRIORITY_ROWS[precision] if cuda and priority and points < PRIORITY_ROWS_BELOW else 0


def interior_ahead_for(cpu: bool, precision: str) -> int:
    """Nodes a thread of the interior march loads ahead of the one it updates (``elastodynamics.march_kernel``).
    CUDA: float32 1 and float64 2, with the lines 4 rows ahead fetched into L2 (``INTERIOR_PREFETCH_CUDA``), the
    fastest on an H200 (tenth session, docs/performance.md): the interior alone (``interior_rows.py --interior
    march+2p0 march+3p0 march+1p4 march+2p2 march+2p3 march+2p4 march+2p6 march+3p2 ...``) at 1e8 points, 16 rows a
    thread, float32 936.2 us with 1p4 against 956.7 with 2p4 and 1.02 ms with 3 and no prefetch (the defaults
    before), float64 1.59 ms with 2p4 against 1.58 with 1p4 and 1.78 with 2 and none; the contact step at 1e8
    (``bench_step.py --interior march+1p4 march+2p4``) 958.2 against 978.5 us (float32) and 1.53 against 1.58
    ms (float64). Without the prefetch the best was float32 3, float64 2 (ninth session). CPU: 1, the fewest
    registers and instructions (the prefetch compiles to nothing there); the three are within this 2-core machine's
    noise (``--device cpu --sizes 1e6``, two runs:
    float32 17.7-19.5 / 23.4-26.6 / 21.2-24.7 ms with 1 / 2 / 3 ahead, float64 17.8-18.8 / 18.2-28.5 /
    19.6-28.2 ms)."""
    if cpu:
        return INTERIOR_AHEAD_CPU
    return INTERIOR_AHEAD_CUDA[precision]


def interior_by_rows_for(cpu: bool) -> bool:
    """``Solver.interior_by_rows`` for None: on the CPU, where the compiler vectorises the loop along a row (on this
    2-core AMD EPYC, AVX-512: 16 float32 or 8 float64 nodes an instruction, ``benchmarks/cpu_interior.py
    --remarks``) and not a march down a column. The contact step's batch of 64 steps (``bench_step.py --device cpu
    --scene contact --sizes 1e4 1e5 1e6 1e7 --interior rows march pairs``, docs/performance.md, eighteenth session),
    a step: 48.3 against 146.1 us at 1e4 points and 16.1 against 133.7 ms at 1e7 in float32 (against two columns a
    thread, the default it replaced), 103.9 against 235.9 us and 26.5 against 207.8 ms in float64 (against the
    march); bit for bit the march's field (tests/test_interior_launch.py). Not on CUDA, where a warp's threads must
    take neighbouring columns for their loads to coalesce."""
    return cpu


def interior_pairs_for(cuda: bool, precision: str, points: int = 0) -> bool:
    """``Solver.interior_pairs`` for ``auto``: two columns a thread in float32, on the CPU's march (where the
    interior goes by rows, ``interior_by_rows_for``, it is not used) and on CUDA from PAIRS_FROM_CUDA grid
    ``points``. On the CPU the field is the same bits as one column's
    (tests/test_interior_launch.py) and this 2-core machine ran the interior alone
    (``interior_rows.py --device cpu --sizes 1e5 1e6 --interior march pairs march pairs --rows 8``, process CPU
    time) in 1.71 / 1.71 ms against 1.91 / 1.85 at 1e5 points and 17.10 / 16.98 against 18.44 / 20.74 ms at
    1e6, and the contact step (``bench_step.py --device cpu --scene contact --sizes 1e5 1e6 --precision float32
    --interior march pairs march pairs``) in 1.50 / 1.64 against 1.75 / 1.82 ms and 10.69 / 10.95 against 12.69
    / 13.08 ms; float64 even (18.81 / 19.03 against 18.56 / 18.68 ms at 1e6). On an H100 (docs/performance.md,
    fifteenth session, ``bench_step.py --interior march pairs``) the float32 contact step took 206.7-209.1
    against 214.7-215.6 us at 1.6e7 points, 293.8-297.4 against 307.3-308.1 at 2.5e7, 411.6 against 438.8 at 4e7 and
    944 against 1040 at 1e8; even at 8e6 (139.7 against 140.9), 2e5 and 1e4, slower at 4e6 (179.7 against 177.2)
    and 1e6 (52.6 against 50.7). Its GPU tests pass (to rounding against one column: the compiler fuses the two
    nodes' operations its own way)."""
    return precision == "float32" and (not cuda or points >= PAIRS_FROM_CUDA)


def held_equations(faces: int, m: int, slots: int, most: int = 4) -> int:
    """Equations a thread of a one-block direct solve of ``slots`` threads takes where ``faces`` faces of ``m``
    moving nodes fit it one (1), two (2) or four (4) to a thread, at most ``most`` (in registers:
    ``surfaces.solve_held_system``, ``solve_paired_system``, ``solve_quad_system``), else 0 (through
    ``system``); 0 with one thread (the CPU).
    Four a thread, on an H100 (docs/performance.md, seventeenth session): the float64 contact step at 1e5 points
    (633 columns, one face, its tail too short to condense) 49.1-50.4 against 52.7-53.8 us through ``system``;
    where the tail is long enough to condense, the condensed tail is the faster (47.1 against 56.7 us at 2e5),
    and float32's sweeps beat four a thread (``face_solve_for``)."""
    if m < 2 or slots < 2:
        return 0
    return next((k for k in (1, 2, 4) if k <= most and faces * -(-m // k) <= slots), 0)


def face_solve_for(face_solve: str, cuda: bool, precision: str, faces: int, m: int, points: int = 0) -> str:
    """The surface solve that runs: ``face_solve`` as given, or for ``auto`` the faster one where measured side by
    side (the contact step, ``bench_step.py --scene contact --face-solve direct sweeps``, docs/performance.md,
    "On an H100 on 2026-12-15 (eighth session)"): float64 direct (22.5 against 62.5 us at 1e4 points, 30.9
    against 68.2 at 2e4, 50.1 against 97.0 at 2e5, 0.51 against 0.69 ms at 1.6e7); float32 direct while the
    ``faces`` faces of ``m`` moving nodes fit the one block two equations a thread or one (``held_equations``
    with FACE_BLOCK threads: 20.7 against 25.0 us at 1e4 points, 200 columns; 24.9 / 24.9 / 25.3 against 26.3 /
    26.3 / 27.3 at 2e4 / 3e4 / 5e4, 282 / 345 / 446 columns), else the sweeps, which the cyclic reduction
    through ``system`` needed beyond makes the faster (32.7 against 40.9 us at 1e5 points, 633 columns; 307
    against 327 us at 1.6e7; in the thirteenth session 34.2 against 45.5 us at 2e5, 49.7 against 51.7 at 1e6,
    221.3 against 226.7 at 1.6e7, even at 2.5e7; and against four equations a thread, ``solve_quad_system``, on
    an H100 in the seventeenth session: 31.2 against 37.5 us at 1e5, 33.4 against 42.2 at 2e5, 33.4 against
    42.7 at 2.6e5, 1019 moving nodes), except from DIRECT_FROM_FLOAT32 grid ``points``, where
    the step's chain runs at the higher priority beside the interior (``search_priority_for``) and direct was
    the faster or even (438.9 against 472.3 us at 4e7, even at 6.4e7 and 1e8); on the CPU direct (263-266
    against 271-317 us at 1e4)."""
    if face_solve != "auto":
        return face_solve
    wide = held_equations(faces, m, FACE_BLOCK, 2) == 0
    sweeps = cuda and precision == "float32" and wide and points < DIRECT_FROM_FLOAT32
    return "sweeps" if sweeps else "direct"


def condense_tail_for(cuda: bool, face_solve: str, precision: str) -> int | None:
    """``Solver.condense_tail_from`` for ``auto``: never on the CPU (its one-thread search solves in O(nx) already:
    at 1e6 points 11.74 against 11.71 ms a step, float64, condensed against whole); on CUDA from
    CONDENSE_TAIL_FROM tail nodes, from CONDENSE_TAIL_FROM_FLOAT32_SWEEPS with the float32 sweeps (the contact
    step on an H200, condensed against whole, the second stream forked before the search: float64 direct 80.5
    against 89.1 us at 2e5 points (666 tail nodes), 114 against 158 us at 1e6, 259 against 344 us at 4e6:
    docs/performance.md, "The condensed tail, the fork and several steps a graph on an H200"). The float32
    sweeps' threshold as measured in the sixteenth session (an H200, ``gpu_session.sh s33``, ``bench_step.py --tail
    auto on``): condensed against whole 53.4 against 50.7 us at 1e6 points (1497 tail nodes), 68.4 against 77.0
    at 2e6 (2119), 90.9 against 162.4 at 4e6 (2997), 109.1 against 202.0 at 6e6 (3670)."""
    if not cuda:
        return None
    float32_sweeps = face_solve == "sweeps" and precision == "float32"
    return CONDENSE_TAIL_FROM_FLOAT32_SWEEPS if float32_sweeps else CONDENSE_TAIL_FROM


def fork_at_for(cuda: bool, points: int, priority: bool = False) -> str:
    """``Solver.fork_at`` for ``auto``: where the second stream forks. At the step's start where the step's chain
    runs at the higher priority (``priority``, ``search_priority_for``); else just before the search from
    FORK_AT_SEARCH_FROM grid points on CUDA (the kernels before it then have the whole device: on an H200 the
    contact step at 1.6e7 points, float64 direct, 508 against 678 us, float32 sweeps 345 against 442 us; at 1e6
    and 4e6 4-18% faster, at 2e5 within 6% either way), else at the step's start (at 1e4 points 1.2-2.4 us
    faster: 42.6 against 43.9 us, float32 direct)."""
    if priority:
        return "start"
    return "search" if cuda and points >= FORK_AT_SEARCH_FROM else "start"


def search_priority_for(cuda: bool, points: int, precision: str) -> bool:
    """``Solver.search_priority`` for ``auto``: from PRIORITY_FROM[precision] grid points on CUDA, the step's
    chain (edges, face body, tails, search) is captured at the higher priority and the interior forked at the
    step's start beside all of it. On an H100 (docs/performance.md, thirteenth session; the contact step,
    side by side with the fork at the search) it paid from 4e7 points in float32 (12650 x 3162: 434.4 against
    464.8 us; at 1e8 1.04 against 1.09 ms) and from 2.5e7 in float64 (453.6 against 492.6 us; at 1e8 1.76
    against 1.82 ms), and cost at 2.5e7 in float32 (327.0 against 312.4 us) and 1.6e7 (267.2 against 223.7;
    float64 340.5 against 338.7): there the chain, its kernels starting among the interior's blocks, outlasts
    it (the search itself is as fast beside the interior as alone). With float32's march two columns a thread
    (``interior_pairs_for``, fifteenth session) the interior is shorter and the chain's priority pays from fewer
    points: 274.0-282.4 against 293.8-297.4 us at 2.5e7, even at 2.2e7 (264.5 against 264.4), and it costs at
    1.6e7 (219.3 against 209.1), all with the interior's blocks as long as over every SM. With shorter blocks
    beside the chain below PRIORITY_ROWS_BELOW (``priority_rows_for``, nineteenth session) it pays from fewer
    points still, on an H100: float32 at 1.6e7 186.4-189.2 against 204.0 us (the fork at the search), float64
    323.7-325.1 against 337.5 at 1.6e7 and 418.3 (its 16 rows there; 415.2 with 8) against 441.8 at 2.2e7; at
    1.2e7 even (float32 167.8 against 165.9, float64 276.7 against 275.2); at 8e6 it costs (float32 142.1
    against 132.3); so both from 1.6e7 (the 8000 x 2000 grid measured). An H200 agreed at 1.6e7 (float32 167.3
    against 178.9-181.3, float64 279.6 against 291.3-292.1) and 8e6 (129.0 against 118.1)."""
    return cuda and points >= PRIORITY_FROM[precision]


def spare_sm_for(points: int) -> bool:
    """``Solver.spare_sm`` for ``auto``: the interior of an overlapped CUDA step leaves an SM free for the one-block
    search below SPARE_SM_BELOW grid points, and runs over every SM from there. On an H200 (docs/performance.md,
    ninth session; side by side, the contact step) the free SM paid at 1e6 points in float64 (76.3 against
    80.9 us), was even at 1e4, 2e5 and 4e6 (within 2%), and cost 5-12% from 1.6e7 points (float32 sweeps 274.8
    against 255.8 us, float64 direct 422.8 against 393.5 us; at 1e8 1.20 against 1.09 ms and 2.01 against 1.82 ms):
    there the interior is longer than the search beside it, and its blocks in a grid-stride loop over one SM
    fewer are slower than the hardware's own dispatch of many."""
    return points < SPARE_SM_BELOW


def graph_steps_for(cuda: bool, steps_left: int) -> tuple[int, ...]:
    """``Solver.steps_per_graph`` for ``auto``: the sizes of GRAPH_STEPS worth capturing for a box of the active
    region that serves ``steps_left`` more steps, those whose steps the box serves GRAPH_AMORTIZE_CPU (CPU) or
    GRAPH_AMORTIZE_CUDA (CUDA) times over, else one step a graph. Capturing a graph of k steps records k steps'
    launches for each level parity, once a box; a step in it saves the host's loop, launch and (on the CPU) log
    read of a step. On the CPU (``benchmarks/run_profile.py --device cpu --graph-steps many one``, the sphere to
    c1 t/H = 5 at 10 / 20 / 40 cells/H, 66 / 133 / 265 steps): the captures of graphs of 32, 8 and 2 steps took
    145-166 ms of runs of 150-259 ms, against 13-85 ms one step a graph; to c1 t/H = 15 at 40 cells/H (794
    steps) 114-160 ms of capture bought back as much or more (693 against 876 ms, 880 against 864 ms, two
    runs), i.e. some 30-370 us a step (the walls, less the captures; this machine varies that much) against
    3.6 ms for each step of the graphs captured; with this rule (``--graph-steps auto one many``) 16 / 122 / 703 ms
    against 18 / 137 / 795 ms one step a graph and 158 / 271 / 933 ms with every size, at 10 and 40 cells/H to
    t = 5 and 40 to 15. On CUDA a graph of several steps saved 1 us a step at 1e4 points and
    up to 16% of the step from 1e6 points on an H200 (``bench_step.py`` columns step and batch,
    docs/performance.md); its capture on a GPU host is not yet measured (``run_profile.py --device cuda``,
    column captures), so GRAPH_AMORTIZE_CUDA is the CPU's capture cost over those savings, within the 60-3600
    that range gives."""
    amortize = GRAPH_AMORTIZE_CUDA if cuda else GRAPH_AMORTIZE_CPU
    return tuple(g for g in GRAPH_STEPS if steps_left >= amortize * g) or (1,)


def _cpu_pool():
    """One thread per core, shared by all solvers, for the CPU row-block launches."""
    global _POOL
    if _POOL is None:
        from concurrent.futures import ThreadPoolExecutor

        _POOL = ThreadPoolExecutor(max_workers=os.cpu_count() or 1, thread_name_prefix="warpplate-cpu")
    return _POOL


class BoundaryNotConverged(RuntimeError):
    """The surface solve failed: the sweeps did not reach their tolerance within the allowed sweeps, or a solve
    gave a value that is not finite."""


def stable_time_step(h: float, k2: float) -> float:
    """Stability limit of the three-level scheme, dt <= h / sqrt(c1^2 + c2^2) (nondimensional c1 = 1).

    Von Neumann analysis of the interior operator: with s_x = sin^2(k_x h/2), s_y = sin^2(k_y h/2) the
    amplification matrix of L h^2 has the largest eigenvalue 4 (c1^2 + c2^2), reached at k_x h = k_y h = pi
    (the cross terms vanish there), and the leapfrog needs dt^2 * max eig(-L) <= 4.
    """
    return h / math.sqrt(1.0 + k2)


def face_relaxation(k2: float) -> float:
    """Over-relaxation of the red-black face sweeps: Young's optimum 2 / (1 + sqrt(1 - rho_J^2)) with the Jacobi
    spectral radius of the face system in the long-wave limit, rho_J = (lambda + 2 mu) / (lambda + 3 mu) =
    1 / (1 + k2) (the lateral stiffness of a face row over its diagonal). Measured to halve the sweeps at
    nu = 1/4 (41 -> 19 per step) and to be within 0.05 of the best omega for nu = 0.1 and 0.45."""
    rho = 1.0 / (1.0 + k2)
    return 2.0 / (1.0 + math.sqrt(1.0 - rho * rho))


def spectral_time_step(problem: Problem, grid: Grid, iterations: int = 120) -> float:
    """Stability limit 2 / sqrt(lambda_max(M^-1 K)) of the leapfrog, from the scheme's own operator.

    K is symmetric and M diagonal, so the three-level scheme is stable exactly when dt^2 lambda_max <= 4.
    lambda_max is found by a Lanczos iteration (in the M inner product, fully reorthogonalised, faces condensed
    by the Gauss-Seidel solve) on a patch of the grid that keeps its corner at the axis / mirror, its top face and
    its bottom condition, PATCH_COLUMNS wide and up to PATCH_ROWS deep: the largest eigenvalues live on the finest
    local features (the axis, the faces). The axisymmetric axis mode is spread along the axis and its eigenvalue
    grows with depth (1.044, 1.0515, 1.0526 x the interior bound at 16, 41, 321 rows, nu = 1/4:
    docs/stability.md section 7), hence the deep patch; a power iteration on a 24 x 16 patch missed it for
    0.42 <= nu <= 0.48, where it is ~1% above a dense cluster of interior modes, and Lanczos separates it.
    The Ritz value approaches lambda_max from below, so 1% is added. M^-1 K scales as 1/h^2, so lambda_max h^2
    is computed once per (geometry, bottom, material, patch shape) and cached.
    """
    import dataclasses

    patch = dataclasses.replace(grid, nx=min(grid.nx, PATCH_COLUMNS), ny=min(grid.ny, PATCH_ROWS))
    key = (problem.material.k2, problem.plate.bottom, problem.numerics.precision, problem.numerics.device,
           patch.nx, patch.ny, patch.mirror, patch.axisymmetric, iterations)
    if key not in _SPECTRAL_CACHE:
        _SPECTRAL_CACHE[key] = _largest_eigenvalue(problem, patch, iterations) * patch.h**2
    return 2.0 * grid.h / math.sqrt(1.01 * _SPECTRAL_CACHE[key])


PATCH_COLUMNS, PATCH_ROWS = 16, 64
_SPECTRAL_CACHE: dict = {}


def _largest_eigenvalue(problem: Problem, patch: Grid, iterations: int) -> float:
    probe = Solver(problem, patch, _time_step=float("nan"))
    wp = probe._wp
    fixed = probe.fixed_mask()
    faces = np.zeros(patch.shape, dtype=bool)
    faces[0] = True
    if probe.free_faces == 2:
        faces[-1] = True
    moving = ~fixed & ~faces
    if patch.mirror:
        moving_u = moving.copy()
        moving_u[:, 0] = False  # u = 0 on the axis / mirror
    else:
        moving_u = moving
    mass = probe.node_mass()
    st = probe.state

    def apply(v):  # M^-1 K v on the moving nodes (the faces condensed)
        with wp.ScopedDevice(probe.device):
            st.u.assign(np.where(moving_u, v[0], 0.0).astype(probe.np_dtype))
            st.w.assign(np.where(moving, v[1], 0.0).astype(probe.np_dtype))
            probe.solve_surfaces(st.u, st.w)
            st.u_prev.zero_()
            st.w_prev.zero_()
            # u_prev <- 2 x + F(x) / m on the moving nodes: the acceleration is F/m = -M^-1 K x
            probe.advance_interior()
            cur = [st.u.numpy().astype(np.float64), st.w.numpy().astype(np.float64)]
            nxt = [st.u_prev.numpy().astype(np.float64), st.w_prev.numpy().astype(np.float64)]
        return np.stack([np.where(moving_u, 2.0 * cur[0] - nxt[0], 0.0), np.where(moving, 2.0 * cur[1] - nxt[1], 0.0)])

    def dot(a, b):  # the M inner product (A = M^-1 K is self-adjoint in it)
        return float(np.sum(mass * (a[0] * b[0] + a[1] * b[1])))

    rng = np.random.default_rng(12345)
    v = np.stack([np.where(moving_u, rng.standard_normal(patch.shape), 0.0),
                  np.where(moving, rng.standard_normal(patch.shape), 0.0)])
    v /= math.sqrt(dot(v, v))
    m2 = np.stack([mass, mass]).ravel()
    basis, alphas, betas = [v], [], []
    q = v.ravel()[None, :]  # the basis as rows, for the reorthogonalisation's products
    lam = 0.0
    for k in range(min(iterations, 2 * int(moving.sum()))):
        w = apply(basis[-1])
        alphas.append(dot(w, basis[-1]))
        flat = w.ravel()
        for _ in range(2):  # full reorthogonalisation, twice (classical Gram-Schmidt in the M inner product)
            flat -= q.T @ (q @ (m2 * flat))
        beta = math.sqrt(max(dot(w, w), 0.0))
        t = np.diag(alphas) + np.diag(betas, 1) + np.diag(betas, -1)
        lam_new = float(np.linalg.eigvalsh(t)[-1])
        if beta < 1e-12 * max(abs(lam_new), 1e-300) or (k > 20 and abs(lam_new - lam) <= 1e-12 * lam_new):
            return lam_new
        lam = lam_new
        betas.append(beta)
        basis.append(w / beta)
        q = np.vstack([q, basis[-1].ravel()])
    return lam


@dataclass
class State:
    """Displacements at two time levels (the three-level scheme writes level n+1 over level n-1)."""

    u: object  # wp.array2d, lateral displacement at level n
    w: object  # wp.array2d, displacement into the plate at level n
    u_prev: object
    w_prev: object
    step: int = 0
    time: float = 0.0

    def swap(self, dt: float, steps: int = 1) -> None:
        """Advance the level counter by ``steps`` (negative: back), exchanging the levels once per step."""
        if steps % 2:
            self.u, self.u_prev = self.u_prev, self.u
            self.w, self.w_prev = self.w_prev, self.w
        self.step += steps
        self.time = self.step * dt


class Solver:
    """Explicit FD solver of Navier's equations on a plate, with the surface conditions solved each step.

    ``step()`` advances one time level: the interior update, the top-surface condition for the new time (a
    prescribed pressure from ``problem.load``, the contact-edge iteration of ``contact``, or whatever the caller
    put in ``top_mode``/``top_value``), then red-black Gauss-Seidel sweeps of the top (and a free bottom) to
    ``numerics.tolerance``. The step has no host read inside: its loops run inside one-block kernels (the
    sweeps, the contact-edge iteration) and its counters on the device (``kernels.control``); it is captured
    once as a graph (CUDA; on the CPU all but the multithreaded interior)
    and replayed, and each step writes a row of a device log. ``sync()`` reads the log (every step on the CPU,
    every ``LOG_ROWS`` steps or when asked on CUDA) into ``sweeps`` and the contact history, and raises
    :class:`BoundaryNotConverged` (or the contact's errors) for the step where a solve failed; the device
    does no step after an error. ``use_graphs = False`` runs the same launches eagerly.
    """

    use_graphs = True
    use_active_region = True  # from rest, update only where the waves can have reached (``active_region``)
    log_energy = False  # also log the plate's kinetic and strain energy at every step (two full-grid passes)
    overlap = True  # CUDA: the interior below row 2 runs on a second stream beside the face solve (``overlapped``)
    spare_sm = "auto"  # CUDA, overlapped steps: the interior leaves an SM free for the one-block kernel
    # (``_spare_sm``), or runs over every SM (False); auto: ``spare_sm_for``
    search_priority = "auto"  # CUDA, overlapped steps: the step is captured on a stream of higher priority than
    # the interior's and its graph run by its nodes' priorities (``device.run_by_node_priority``), so that the
    # block scheduler dispatches the chain's kernels (edges, face body, tails, search or face solve) ahead of the
    # interior's waiting blocks; auto: ``search_priority_for`` (and then fork_at auto forks at the start)
    fork_at = "auto"  # CUDA, overlapped steps: where the second stream forks: at the step's "start", or at the
    # "search" (after the edges, the face body and the condensed tails' kernels, which then run on the whole device
    # and not on the SM the interior leaves free); auto: ``fork_at_for``
    interior_registers = None  # CUDA: at most this many registers a thread of the march (``march_kernel``); None:
    # the compiler's count (64 / 118, float32 / float64, on sm_90 with 1 / 2 ahead and the prefetch:
    # benchmarks/kernel_registers.py)
    interior_pairs = "auto"  # the march two columns a thread, each row's two values one load
    # (``march_pairs_kernel``; grids of an even number of columns; one node ahead, no register cap); auto:
    # ``interior_pairs_for``
    cpu_split_points = None  # the CPU: boxes of at least this many points split the interior into one row block a
    # core, launched from parallel threads (``row_blocks``); None: CPU_SPLIT_POINTS
    interior_by_rows = None  # each thread one whole row (``advance_interior_rows``: the loop along the row, which
    # the CPU compiler vectorises) in place of the march (whose settings, interior_pairs to interior_prefetch, are
    # then not used); None: ``interior_by_rows_for`` (on the CPU)
    interior_rows = None  # rows a thread of the march goes down; None: ``interior_rows`` (by device and precision)
    interior_lead = 0.0  # the share (0 to 1) of the march's rows that its first blocks, dispatched first, go
    # down PRIORITY_ROWS[precision] rows a thread, the rest at ``interior_rows`` (not limited by
    # ``priority_rows_for``): short blocks while the step's chain runs beside them, long ones after; 0: none
    # (every thread the same rows; the default, as no GPU measured so far repays a lead: docs/performance.md,
    # twentieth session; ``bench_step.py --interior pairslP`` times a lead of P percent)
    interior_ahead = None  # nodes a thread of the march loads ahead (1 to 3, ``march_kernel``); None:
    # ``interior_ahead_for`` (by device and precision)
    interior_prefetch = None  # CUDA: rows ahead whose lines the march fetches into L2 (0: none, 2 to 64,
    # ``march_kernel``; no effect on the CPU); None: ``INTERIOR_PREFETCH_CUDA`` by precision
    condense_tail_from = "auto"  # contact (either face solve): from this many traction-free nodes beyond observe on,
    # the top face's tail is condensed out of the search, and a free bottom whole (``warpplate.face_tail``); None:
    # never; auto: ``condense_tail_for``
    tail_chunk_nodes = CHUNK_NODES  # nodes a chunk of a condensed tail's partitioned solve at least (``face_tail``)
    steps_per_graph = "auto"  # ``advance``: the steps one graph may hold (the largest that fits is launched), or
    # auto: ``graph_steps_for`` the box's steps left

    def __init__(self, problem: Problem, grid: Grid | None = None, *, _time_step: float | None = None):
        import warp as wp

        from .kernels import control, diagnostics, elastodynamics, surfaces

        self._wp, self._k_elasto, self._k_surf, self._k_diag = wp, elastodynamics, surfaces, diagnostics
        self._k_ctl = control
        self.problem = problem
        self.grid = grid or Grid.for_problem(problem)
        num = problem.numerics
        self.device = select_device(num.device)
        self.dtype = warp_dtype(num.precision)
        self.np_dtype = numpy_dtype(num.precision)
        k2 = problem.material.k2
        h = self.grid.h
        self.tolerance = num.tolerance
        self.max_sweeps = num.max_sweeps
        self.free_faces = 2 if problem.plate.bottom == "free" else 1
        self.sweeps: list[int] = []  # surface sweeps of every step done (all contact trials)
        self.stopped = False  # the device does no more steps (after an error, or a requested stop)
        self._synced = 0
        self._graphs = {}
        self._box_ends = {}  # {box: ``_box_end``}

        dt_ = self.dtype
        self._k2, self._h = dt_(k2), dt_(h)
        self._flags = (int(self.grid.axisymmetric), int(self.grid.mirror))
        self._bottom_free = int(self.free_faces == 2)
        self.omega = face_relaxation(k2)
        self._threads = min(os.cpu_count() or 1, self.grid.ny // 8) if self.device.is_cpu else 1
        self._row_blocks = self.row_blocks(self.grid.ny, self.grid.nx)
        self.from_rest = True  # the plate starts at rest: only the region the waves can have reached is updated
        self._box = self.grid.shape
        self._face_threads = 1 if self.device.is_cpu else FACE_BLOCK
        self._two_streams, self._side, self._fork = self.device.is_cuda, None, None  # (``overlapped``)
        self._priority = None  # (``_priority_stream``)
        self._spare = {}  # {the march's build (``_march``): ``_spare_sm``}
        self._recorded = {}  # the threaded CPU interior's recorded launches (``_cpu_launches``)
        self._views = None  # (``_host_views``)
        with wp.ScopedDevice(self.device):
            z = lambda: wp.zeros(self.grid.shape, dtype=dt_)  # noqa: E731
            self.state = State(z(), z(), z(), z())
            self.top_mode = wp.zeros(self.grid.nx, dtype=wp.int32)
            self.top_value = wp.zeros(self.grid.nx, dtype=dt_)
            self._energy = wp.zeros(3, dtype=wp.float64)
            self._not_finite = wp.zeros(1, dtype=wp.int32)
            self._no_tail = (wp.zeros((1, 1), dtype=wp.float64), wp.zeros(1, dtype=wp.float64))  # (not read)
            self._ctl = wp.array(self._ctl_start(), dtype=wp.int32)
            self._slot = self._k_ctl.ALWAYS  # the go slot of the launches being issued (``_step_body``: the step's)
            self._running = wp.ones(1, dtype=wp.int32)
            self._log = wp.zeros((LOG_ROWS, self._k_ctl.LOG_COLUMNS), dtype=wp.float64)
            self._profile = self._load_factor = None
            if problem.load is not None:
                self._profile = wp.array(problem.load.profile(self.grid.x).astype(self.np_dtype), dtype=dt_)
            self.face_solve = face_solve_for(num.face_solve, self.device.is_cuda, num.precision, self.free_faces,
                                             self.grid.nx - 1, self.grid.points)
            if self.condense_tail_from == "auto":
                self.condense_tail_from = condense_tail_for(self.device.is_cuda, self.face_solve, num.precision)
            if self.search_priority == "auto":
                self.search_priority = (search_priority_for(self.device.is_cuda, self.grid.points, num.precision)
                                        and node_priority_available())  # (else the fork at the start would cost)
            if self.fork_at == "auto":
                self.fork_at = fork_at_for(self.device.is_cuda, self.grid.points, self.search_priority)
            if self.spare_sm == "auto":
                self.spare_sm = spare_sm_for(self.grid.points)
            if self.interior_pairs == "auto":
                self.interior_pairs = interior_pairs_for(self.device.is_cuda, num.precision, self.grid.points)
            self.direct = self.face_solve == "direct"
            if _time_step is None:  # (before the first launch; a probe for the stability limit: its solver's)
                self._prepare_kernels()
            self._stencil, self._band = self._edge_stencil()
            self._body = wp.zeros((self.free_faces, self.grid.nx, 2), dtype=dt_)
            # the direct solve's equations, one row per face (``surfaces.solve_face_system``)
            self._system = wp.zeros((self.free_faces, self.grid.nx if self.direct else 1,
                                     self._k_surf.EQUATION), dtype=dt_)
        if _time_step is not None:  # a probe for the stability limit
            self.dt_limit = self.dt = _time_step
            self._dt2 = dt_(1.0)
            self._layer = self._absorbing_layer(damped=False)  # the undamped operator
            self.far_field = False
            self.n_steps = 0
            self.contact = None
            return
        self.dt_limit = min(stable_time_step(h, k2), spectral_time_step(problem, self.grid))
        if num.dt is not None:
            if num.dt > self.dt_limit:
                raise ValueError(
                    f"dt = {num.dt!r} is out of range: allowed 0 < dt <= {self.dt_limit:.6g} (the stability "
                    f"limit of the scheme at cells_per_h = {num.cells_per_h})"
                )
            self.dt = float(num.dt)
            self.n_steps = int(math.ceil(problem.t_end / self.dt - 1e-9))
        else:  # the largest step <= cfl * limit that lands on t_end
            self.n_steps = int(math.ceil(problem.t_end / (num.cfl * self.dt_limit) - 1e-9))
            self.dt = problem.t_end / self.n_steps
        self._dt2 = dt_(self.dt**2)
        self._layer = self._absorbing_layer()
        # an axisymmetric half-space ended by an absorbing layer: its outer edges follow the 1/R decay of the
        # quasi-static field (``far_field_edge``) instead of staying fixed
        self.far_field = (problem.absorbing is not None and problem.plate.bottom == "halfspace"
                          and self.grid.axisymmetric)
        self.contact = None
        if problem.load is not None:
            self._load_factor = self.time_table(lambda t: -problem.load.amplitude * problem.load.ramp(t))
        if problem.indenter is not None:
            from .contact import Contact

            self.contact = Contact(self)

    # -- set-up ---------------------------------------------------------------------------------------------
    def _prepare_kernels(self) -> None:
        """The kernels of this solver's precision declared, and the modules a run of it launches built, before its
        first launch (``device.prepare_kernels``; the stability limit's probe, made later, uses them). Which face solve
        and contact search a run builds depends on the box of the active region (``held``, the condensed tail):
        those of the whole grid's box are built here, others at their first launch."""
        wp = self._wp
        k = [v for m in (self._k_ctl, self._k_diag, self._k_elasto, self._k_surf) for v in vars(m).values()
             if isinstance(v, wp.Kernel)]
        build = [self._k_ctl.finish_step, self._k_diag.strain_product, self._k_elasto.advance_edges, self._march(),
                 self._face_kernel()]
        if self.problem.indenter is not None:
            from .contact import search_kernel

            build.append(search_kernel(self))
        if self.device.is_cuda or not self._body_here():
            build.append(self._k_surf.face_body_force)
        prepare_kernels(k + build, self.dtype, self.device, build)

    def fixed_mask(self) -> np.ndarray:
        """True at the Dirichlet nodes (far lateral edge, clamped bottom or far half-space edge), which stay 0."""
        m = np.zeros(self.grid.shape, dtype=bool)
        m[:, -1] = True
        if not self.grid.mirror:
            m[:, 0] = True
        if self.free_faces == 1:
            m[-1, :] = True
        return m

    def node_mass(self) -> np.ndarray:
        """Lumped mass of each node (zero on the free faces, whose half cell sits on the next row)."""
        g, h = self.grid, self.grid.h
        ny = g.ny
        row = np.full(ny, h)
        row[0], row[1] = 0.0, 1.5 * h
        if self.free_faces == 2:
            row[-1], row[-2] = 0.0, 1.5 * h
        lat = self.lateral_measure()
        return np.where(self.fixed_mask(), 0.0, np.outer(row, lat))

    def set_initial(self, u0: np.ndarray, w0: np.ndarray) -> None:
        """Start at rest from the displacement (u0, w0) (arrays of the grid's shape; u^{-1} = u^0). Values on the
        Dirichlet nodes and u on the axis / mirror are set to zero. The whole grid is updated from then on (set
        ``from_rest = False`` likewise before writing the state arrays directly)."""
        wp = self._wp
        for name, a in (("u0", u0), ("w0", w0)):
            if np.shape(a) != self.grid.shape:
                raise ValueError(f"{name} has shape {np.shape(a)}: allowed {self.grid.shape} (ny, nx)")
        self.from_rest = False
        fixed = self.fixed_mask()
        u0 = np.where(fixed, 0.0, u0)
        w0 = np.where(fixed, 0.0, w0)
        if self.grid.mirror:
            u0[:, 0] = 0.0
        with wp.ScopedDevice(self.device):
            for dst, src in ((self.state.u, u0), (self.state.u_prev, u0), (self.state.w, w0), (self.state.w_prev, w0)):
                wp.copy(dst, wp.array(np.ascontiguousarray(src, dtype=self.np_dtype), dtype=self.dtype))
        self.state.step, self.state.time = 0, 0.0

    # -- the time step --------------------------------------------------------------------------------------
    def row_blocks(self, rows: int, cols: int) -> list[tuple[int, int]]:
        """The interior rows [2, min(rows, ny - 2)) of a box rows x cols, split into one block per core on the CPU
        (one block on CUDA, or below ``cpu_split_points`` points, where a single launch is faster)."""
        last = min(rows, self.grid.ny - 2)
        if last <= 2:
            return []
        split = CPU_SPLIT_POINTS if self.cpu_split_points is None else self.cpu_split_points
        if self._threads > 1 and rows * cols >= split:
            edges = np.linspace(2, last, self._threads + 1).round().astype(int)
            return [(int(a), int(b)) for a, b in zip(edges[:-1], edges[1:])]
        return [(2, last)]

    def active_region(self, step: int) -> tuple[int, int]:
        """(rows, columns) updated by the step that computes level ``step + 1``. From rest, the waves leave the loaded
        part of the face (|x| <= the problem's source extent) at c1 = 1, so at t = (step + 1) dt they fill at
        most x <= source extent + t, depth <= t; the scheme's signal ahead of c1 t decays exponentially, and
        ACTIVE_MARGIN_CELLS more cells keep it to rounding (tests/test_active_region.py). Outside, the
        displacement is exactly zero and is not touched. The region grows in ACTIVE_CHUNKS steps (each size is
        one captured graph). Full-width grids, grids under ACTIVE_MIN_POINTS, runs from a given initial state and
        runs whose top load the caller sets (no ``load`` or ``indenter`` in the problem: the source is unknown)
        update everything."""
        g, p = self.grid, self.problem
        if not (self.use_active_region and self.from_rest and g.mirror and g.points >= ACTIVE_MIN_POINTS
                and (p.load is not None or p.indenter is not None)):
            return g.ny, g.nx
        reach = (step + 1) * self.dt / g.h + ACTIVE_MARGIN_CELLS

        def size(n, cells):
            chunk = max(8, -(-n // ACTIVE_CHUNKS))
            return min(n, -(-int(math.ceil(cells)) // chunk) * chunk)

        return size(g.ny, reach + 1), size(g.nx, self.problem.source_extent / g.h + reach + 1)

    def _box_end(self, box) -> int:
        """The first level count from which the active region is larger than ``box``, at most ``n_steps`` (the
        region only grows: a bisection, once a box)."""
        if box not in self._box_ends:
            lo, hi = self.state.step, max(self.state.step, self.n_steps)
            while lo < hi:  # the first step in [lo, hi) whose region is not box, else hi
                mid = (lo + hi) // 2
                if self.active_region(mid) == box:
                    lo = mid + 1
                else:
                    hi = mid
            self._box_ends[box] = lo
        return self._box_ends[box]

    def time_table(self, f) -> object:
        """f at the levels n dt, n = 0 .. n_steps + 1, as a float64 device array (a prescribed history the
        captured step reads at its device step counter)."""
        wp = self._wp
        n = np.arange(self.n_steps + 2, dtype=np.float64)
        with wp.ScopedDevice(self.device):
            return wp.array(np.array([f(t) for t in n * self.dt], dtype=np.float64), dtype=wp.float64)

    def step(self) -> None:
        """One time level (nothing once ``stopped``)."""
        self.advance(1)

    def advance(self, steps: int) -> None:
        """``steps`` time levels, as many calls of ``step()`` would do them (fewer if the device stops): where the
        step is captured, up to the largest of ``steps_per_graph`` steps go in one graph launch (the
        steps of a graph share the box of the active region and fit the device log and a tabulated history), so
        the host's part of a step, the Python and the launch, is paid once for many (``benchmarks/bench_step.py``,
        column 'batch')."""
        wp = self._wp
        s = self.state
        self._check_interior()
        tabled = self._load_factor is not None or (self.contact is not None and not self.contact.drive.impact)
        while steps > 0 and not self.stopped:
            if s.step >= self.n_steps and tabled:  # a prescribed history is tabulated to t_end
                raise ValueError(f"step {s.step + 1} is out of range: allowed up to n_steps = {self.n_steps} "
                                 f"(t_end = {self.problem.t_end})")
            box = self._box = self.active_region(s.step)
            self._row_blocks = self.row_blocks(*box)
            if self.contact is not None:
                self.contact.tail()  # (the box's condensed tail set up outside a capture)
            threaded = len(self._row_blocks) > 1
            k = 1
            if self.use_graphs and not threaded:  # the most steps one graph can take from here
                room = min(steps, LOG_ROWS - (s.step - self._synced),
                           self.n_steps - s.step if tabled else steps)
                sizes = self.steps_per_graph
                if sizes == "auto":
                    sizes = graph_steps_for(self.device.is_cuda, self._box_end(box) - s.step)
                k = next((g for g in sizes
                          if g <= room and self.active_region(s.step + g - 1) == box), 1)
            with wp.ScopedDevice(self.device):
                if threaded:
                    self.advance_interior()
                graphs = None
                while self.use_graphs and graphs is None:
                    side = self.overlapped(not threaded)
                    # (captured again if dt or the launches changed)
                    key = (box, threaded, self._dt2, self.log_energy, side, self.spare_sm, self.search_priority,
                           self._march(), self.interior_rows, self.interior_lead, self.fork_at, k)
                    if key not in self._graphs:
                        try:
                            self._graphs[key] = self._capture(box, interior=not threaded, steps=k)
                        except Exception as err:  # a speed-up only: the eager launches give the same result
                            import warnings

                            then = ("capturing it on one stream" if side else "running the same launches eagerly")
                            warnings.warn(f"warpplate: capturing the step{' on two streams' if side else ''} as a "
                                          f"graph failed on {self.device} ({type(err).__name__}: {err}); {then}",
                                          RuntimeWarning, stacklevel=2)
                            if side:
                                self.overlap = False
                                continue
                            self.use_graphs = False
                            self._graphs[key] = []
                    graphs = self._graphs[key]
                if graphs:
                    wp.capture_launch(graphs[s.step % 2])
                else:
                    k = 1
                    self._step_body(box, interior=not threaded)
            s.swap(self.dt, k)
            steps -= k
            if self.device.is_cpu or not graphs or s.step - self._synced >= LOG_ROWS:
                self.sync()

    def _capture(self, box, interior: bool, steps: int = 1):
        """The step captured ``steps`` times in a graph, for each parity of the level count at its start
        (graphs[p] serves a start at level count p mod 2). No conditional node: the kernels' go slots skip the
        steps after the device stopped (``kernels.control``)."""
        wp = self._wp
        graphs = [None, None]
        if self.overlapped(interior) and self.spare_sm:
            self._spare_sm()  # (loads the interior for its block size before the capture)
        prioritized = self.overlapped(interior) and self.search_priority
        swapped = 0
        try:
            for parity in (0, 1):
                if self.state.step % 2 != parity:
                    self.state.swap(self.dt)
                    swapped += 1
                with (wp.ScopedStream(self._priority_stream()) if prioritized else nullcontext(),
                      wp.ScopedCapture(device=self.device) as cap):
                    for _ in range(steps):
                        self._step_body(box, interior=interior)
                        self.state.swap(self.dt)
                        swapped += 1
                if prioritized and not run_by_node_priority(cap.graph):
                    import warnings

                    warnings.warn("warpplate: search_priority needs the CUDA driver library libcuda.so.1, not found "
                                  "here; the step's graph runs at its launch stream's priority", RuntimeWarning,
                                  stacklevel=3)
                    self.search_priority = False
                graphs[parity] = cap.graph
        finally:
            self.state.swap(self.dt, -swapped)
        return graphs

    def overlapped(self, interior: bool = True) -> bool:
        """Whether the step runs the interior below row 2 on a second stream, beside the edges and the face
        solve (CUDA), from the step's start. The face solve and the contact search read the new level only in
        the rows 0 and 1 (the faces' stencil) and 2 (the face stress' one-sided depth derivative,
        ``diagnostics.d_depth``), and the bottom face's two rows; those come from the edge kernel, whose last
        threads do row 2 (``advance_edges``), which reads level n only; the interior reads only level n and its
        own nodes of level n-1, which neither writes: the two branches touch disjoint nodes and the result is
        bitwise the same (tests/test_threads.py runs the interior before the edges and after the search).
        Not with the far-field edges, which read the face row's first guess after the interior."""
        return (self.overlap and interior and self._two_streams and not self.far_field
                and self._interior_width(self._box[1]) > 0
                and len(self._row_blocks) == 1 and self._row_blocks[0][1] - self._row_blocks[0][0] > 1)

    def _step_body(self, box, interior: bool = True) -> None:
        """The step's launches, each with the go slot of the step's level parity (``kernels.control``: a step
        after the device stopped does nothing, with no conditional node around it)."""
        self._slot = self._k_ctl.GO + self.state.step % 2
        try:
            self._step_launches(box, interior)
        finally:
            self._slot = self._k_ctl.ALWAYS

    def _step_launches(self, box, interior: bool) -> None:
        wp = self._wp
        s = self.state
        ctl = self._k_ctl
        side = self.overlapped(interior)
        if side and self.fork_at == "start":  # the rows below row 2 need nothing of this step (level n, and their
            self._fork_point()  # own nodes of n-1): they wait for its start only (or, fork_at = "search", for the
        if interior:  # kernels before the one-block search: those then have the whole device), but are issued
            self.advance_interior(side)  # after the face solve, so that the solve's block is dispatched first
        if self._load_factor is not None:
            wp.launch(ctl.load_at_step, dim=self.grid.nx,
                      inputs=[self.top_value, self._profile, self._load_factor, self._ctl, self._slot])
        close = int(not self.log_energy)  # the one-block kernel closes the step, unless the energies come after
        late = self._fork_point if side and self.fork_at == "search" else None
        if self.contact is not None:
            self.contact.search(s.u_prev, s.w_prev, close, before=late)
        else:
            self.surface_solve(s.u_prev, s.w_prev, close, before=late)
        if side:
            j0, j1 = self._row_blocks[0]
            self._launch_rows(self._interior_args(), j0 + 1, j1, self._interior_width(box[1]),
                              self._fork_side(self._fork))
            self._join_side()
        if self.log_energy:  # the energy between the new level (in u_prev) and level n
            self._launch_energy(s.u_prev, s.w_prev, s.u, s.w)
            wp.launch(ctl.finish_step, dim=1, inputs=[self._ctl, self._running, self._log, self._energy, 1,
                                                     self._slot])

    def _interior_args(self) -> list:
        """The march's arguments before its rows: the four state arrays' pointers and shape, the scheme's constants
        and the absorbing layer (``march_kernel``; the arrays are contiguous, made by ``wp.zeros``)."""
        s, wp = self.state, self._wp
        return [wp.uint64(a.ptr) for a in (s.u, s.w, s.u_prev, s.w_prev)] + [*self.grid.shape, self._k2, self._h,
                                                                              self._dt2, self._flags[0], *self._layer]

    def _absorbing_layer(self, damped: bool = True) -> list:
        """(first column, first row, width in cells, gamma_max dt / 2) of the absorbing layer (none, or not
        ``damped``: beyond the grid)."""
        layer, g = self.problem.absorbing, self.grid
        if layer is None or not damped:
            return [1 << 30, 1 << 30, self.dtype(1.0), self.dtype(0.0)]
        cells = layer.width / g.h
        i0 = g.nx - 1 - int(round(cells))
        j0 = g.ny - 1 - int(round(cells)) if self.problem.plate.bottom == "halfspace" else 1 << 30
        return [i0, j0, self.dtype(cells), self.dtype(0.5 * layer.gamma_max * self.dt)]

    def advance_interior(self, side: bool = False) -> None:
        """The update of every moving node of the box ``_box``, level n-1 -> n+1 in place: the nodes within two
        of a face or an edge with the general force (one launch over them), the interior with the branch-free
        one (``advance_interior``). On the CPU, where a Warp launch runs on one core, the interior rows are split
        into one block per core and the blocks are launched from parallel threads (Warp releases the GIL during
        a CPU launch); all nodes are independent, so the result is bitwise the same. ``side`` (inside an
        ``overlapped`` step): the edges and row 2 only, in one launch; the step launches the rows below on the
        second stream."""
        rows, cols = self._box
        width = self._interior_width(cols)
        blocks = [] if side else self._row_blocks
        if width > 0 and len(blocks) > 1:  # CPU threads: the row blocks from the pool, the edges from here
            edges, row_launches, far = self._cpu_launches(rows, cols, width, blocks)
            futures = [_cpu_pool().submit(launch.launch) for launch in row_launches]
            for launch in edges:
                launch.launch()
            for f in futures:
                f.result()
            for launch in far:
                launch.launch()
            return
        self._launch_edges(rows, cols, width if side else 0)
        if width > 0 and blocks:
            self._launch_rows(self._interior_args(), *blocks[0], width)
        self._launch_far_field()

    def _launch_far_field(self, record: bool = False) -> list:
        """With ``far_field``: the quasi-static far-field edges (``far_field_edge``: the right edge, then the
        bottom), after the interior, whose face-row first guess they read (``record``: recorded, not launched)."""
        if not self.far_field:
            return []
        s, g = self.state, self.grid
        return [self._wp.launch(self._k_elasto.far_field_edge, dim=n,
                                inputs=[s.u_prev, s.w_prev, side, self._ctl, self._slot],
                                device=self.device, record_cmd=record) for side, n in ((0, g.ny - 1), (1, g.nx))]

    def _interior_width(self, cols: int) -> int:
        """Columns of ``advance_interior`` (from column 2) in a box ``cols`` wide."""
        return min(cols, self.grid.nx - 2) - 2

    def _cpu_launches(self, rows: int, cols: int, width: int, blocks) -> tuple:
        """The launches of a threaded CPU interior update: the edges' (``_launch_edges``), one per row block, and
        the far-field edges' (``_launch_far_field``), recorded once for each level parity, box
        and dt (``wp.launch(record_cmd=True)``) and replayed: a replay costs ~5 us of Python where a launch of
        these generic kernels costs ~70 us (their argument types inferred and packed each time), which a step
        paid per launch, in part under the GIL."""
        s = self.state
        key = (id(s.u), rows, cols, width, tuple(blocks), float(self._dt2), self._march(), self.interior_rows,
               self.interior_lead, self._slot)
        if key not in self._recorded:
            if len(self._recorded) >= 4 * ACTIVE_CHUNKS:  # (boxes of a grown active region are not used again)
                self._recorded.clear()
            args = self._interior_args()
            self._recorded[key] = (self._launch_edges(rows, cols, 0, record=True),
                                   [self._launch_rows(args, j0, j1, width, record=True) for j0, j1 in blocks],
                                   self._launch_far_field(record=True))
        return self._recorded[key]

    def _launch_edges(self, rows: int, cols: int, row_two: int, record: bool = False) -> list:
        """The box's edge nodes, and the first ``row_two`` nodes of row 2 from column 2: ``advance_edges`` a node
        a thread, where the interior goes by rows (the CPU's, ``_by_rows``) after ``advance_edge_rows`` over the
        whole edge rows (``record``: not launched, returned as ``wp.Launch``es; the launches, none where there is
        nothing to launch)."""
        s, wp = self.state, self._wp
        edges = self._edge_nodes(rows, cols)
        common = [s.u, s.w, s.u_prev, s.w_prev, self._stencil, self._dt2, self._flags[1], self._bottom_free,
                  *self._layer, rows, cols]
        launches = []
        whole = self._edge_rows(rows) if self._by_rows() else 0
        if whole:
            launches.append(wp.launch(self._k_elasto.advance_edge_rows, dim=whole,
                                      inputs=common + [self._ctl, self._slot], device=self.device,
                                      record_cmd=record))
        first = whole * cols
        if edges - first + row_two:
            launches.append(wp.launch(self._k_elasto.advance_edges, dim=edges - first + row_two,
                                      inputs=common + [edges, first, self._k2, self._h, self._flags[0], self._ctl,
                                                       self._slot], device=self.device, record_cmd=record))
        return launches

    def _edge_rows(self, rows: int) -> int:
        """The whole rows of a box ``rows`` deep outside the interior: its top rows 0, 1 and those from ny - 2."""
        return min(rows, 2) + max(0, rows - max(2, self.grid.ny - 2))

    def _edge_nodes(self, rows: int, cols: int) -> int:
        """The number of nodes of the box outside the interior [2, ny-2) x [2, nx-2) (``edge_node``'s order)."""
        ny, nx = self.grid.ny, self.grid.nx
        middle = max(0, min(rows, ny - 2) - 2)
        per_row = min(cols, 2) + max(0, cols - max(2, nx - 2))
        return self._edge_rows(rows) * cols + middle * per_row

    def _launch_rows(self, args, j0: int, j1: int, width: int, stream=None, record: bool = False):
        """The interior update of rows [j0, j1) and ``width`` columns from column 2, each thread one whole row
        (``_by_rows``: the CPU's) or marching down rows of a column (``advance_interior``); on the second stream of
        an ``overlapped`` step (``stream``) in the blocks of ``_spare_sm`` where the launch would fill every SM
        (``record``: not launched, returned as a ``wp.Launch``)."""
        wp = self._wp
        self._check_interior()
        if self._by_rows():  # one whole row a thread
            self.interior_blocks, self.interior_rows_used = (INTERIOR_BLOCK, 0), 1
            with wp.ScopedDevice(self.device):
                return wp.launch(self._march(), dim=j1 - j0, inputs=args + [j0, width, self._ctl, self._slot],
                                 stream=stream, record_cmd=record)
        cpu = self.device.is_cpu
        precision = self.problem.numerics.precision
        long_rows = precision == "float32" and not self.search_priority
        pairs = self._pairs()
        columns = -(-width // 2) if pairs else width  # threads a row of threads
        n = j1 - j0
        share = self._lead_share()
        most = 0 if share else priority_rows_for(not cpu, self.grid.points, precision, self.search_priority)
        rows = self.interior_rows or interior_rows(cpu, n, columns, long_rows, pairs, most)
        lead = (0, rows)  # (thread rows of the lead, its rows a thread): ``elastodynamics.thread_rows``
        if share:
            lead_rows = PRIORITY_ROWS[precision]
            lead = (min(-(-round(share * n) // lead_rows), -(-n // lead_rows)), lead_rows)
        dim = [lead[0] + -(-max(0, n - lead[0] * lead[1]) // rows), columns]
        block_dim, max_blocks = INTERIOR_BLOCK, 0
        if stream is not None and self.spare_sm:
            spare_dim, spare_blocks = self._spare_sm()
            if spare_blocks and dim[0] * dim[1] / spare_dim > spare_blocks:
                block_dim, max_blocks = spare_dim, spare_blocks
        self.interior_blocks = (block_dim, max_blocks)  # the last launch's (block size, cap; 0: none)
        self.interior_rows_used = rows  # the last launch's rows a thread (beyond its lead)
        self.interior_lead_used = lead  # ... and its lead: (thread rows, rows a thread)
        with wp.ScopedDevice(self.device):
            return wp.launch(self._march(), dim=dim, inputs=self._march_inputs(args, j0, j1, rows, width, lead),
                             stream=stream, block_dim=block_dim, max_blocks=max_blocks, record_cmd=record)

    def _check_interior(self) -> None:
        """One clear error for a march setting out of range (before a capture, which would hide it)."""
        if self.interior_rows is not None and not 1 <= self.interior_rows <= 1024:
            raise ValueError(f"Solver.interior_rows = {self.interior_rows}: allowed 1 to 1024 rows a thread, or "
                             "None (the solver's choice)")
        self._lead_share()

    def _lead_share(self) -> float:
        """The share of the march's rows in its lead (``interior_lead``; 0: none)."""
        share = self.interior_lead
        if isinstance(share, bool) or not isinstance(share, (int, float)) or not 0 <= share <= 1:
            raise ValueError(f"Solver.interior_lead = {share!r}: allowed a share from 0 to 1 of the interior's "
                             "rows (0: none)")
        return float(share)

    def _march_inputs(self, args: list, j0: int, j1: int, rows: int, width: int, lead=(0, 1)) -> list:
        """The inputs of the march's launch (``_march``) over rows [j0, j1) and ``width`` columns from column 2,
        ``rows`` rows a thread beyond a lead of ``lead[0]`` thread rows of ``lead[1]`` rows each, after ``args``
        (``_interior_args``)."""
        return args + [j0, j1, rows, *lead] + [width] * self._pairs() + [self._ctl, self._slot]

    def _pairs(self) -> bool:
        """Whether the march goes two columns a thread (``interior_pairs``, on a grid of an even number of
        columns; not where the interior goes by rows, ``_by_rows``)."""
        return bool(self.interior_pairs) and self.grid.nx % 2 == 0 and not self._by_rows()

    def _by_rows(self) -> bool:
        """Whether the interior goes one whole row a thread (``interior_by_rows``: the CPU's; refused on CUDA,
        where its loads would not coalesce and the overlapped step's blocks are sized for the march)."""
        if self.interior_by_rows is None:
            return interior_by_rows_for(self.device.is_cpu)
        if self.interior_by_rows and not self.device.is_cpu:
            raise ValueError(f"Solver.interior_by_rows = {self.interior_by_rows!r} on {self.device}: allowed on the "
                             "CPU only; on CUDA False or None (the march)")
        return bool(self.interior_by_rows)

    def _spare_sm(self) -> tuple[int, int]:
        """(threads per block, blocks) of an interior launch that leaves one SM free, or (256, 0) where none
        does. The one-block kernel (search or face solve) needs a whole SM (256 threads x ~255 registers), and the
        block scheduler gives it one only when one is empty: an interior launched in thousands of blocks is
        dispatched first and keeps every SM busy to its end, so its branch and the search's ran one after the
        other (docs/performance.md, "Two streams on CUDA"). Instead the interior runs in blocks of the largest
        size (a multiple of 32 threads from 256 to 1024) of which one SM holds one at a time (by the kernel's
        registers: 1024 threads at the float32 march's 64 on sm_90, 512 at float64's 118), at most one
        block per SM but one (a grid-stride loop); whichever of the two is dispatched first, an SM stays free
        for the other's block."""
        kernel = self._march()
        if kernel not in self._spare:
            wp = self._wp
            self._spare[kernel] = (INTERIOR_BLOCK, 0)
            args = self._march_inputs(self._interior_args(), 0, 0, 1, 0)
            overload = kernel.add_overload(kernel.infer_argument_types(args)) if kernel.is_generic else kernel
            regs = wp.get_cuda_kernel_properties(overload, self.device, INTERIOR_BLOCK)["register_count"]
            for block_dim in range(1024, INTERIOR_BLOCK - 1, -32):  # the largest block an SM holds once
                if resident_blocks(regs, block_dim, self.device.arch) == 1:
                    wp.get_cuda_kernel_properties(overload, self.device, block_dim)  # (loaded for it)
                    self._spare[kernel] = (block_dim, self.device.sm_count - 1)
                    break
        return self._spare[kernel]

    def _march(self):
        """The interior's kernel: one row a thread (``advance_interior_rows``) where it goes by rows (``_by_rows``),
        else the march (``march_kernel``, ``march_pairs_kernel``): ``interior_ahead`` nodes ahead, at most
        ``interior_registers``, ``interior_prefetch`` rows fetched into L2 ahead."""
        if self._by_rows():
            return self._k_elasto.advance_interior_rows
        precision = self.problem.numerics.precision
        ahead = self.interior_ahead or interior_ahead_for(self.device.is_cpu, precision)
        prefetch = self.interior_prefetch
        if prefetch is None:
            prefetch = 0 if self.device.is_cpu else INTERIOR_PREFETCH_CUDA[precision]
        if self._pairs():
            return self._k_elasto.march_pairs_kernel(precision, prefetch)
        return self._k_elasto.march_kernel(ahead, self.interior_registers or 0, prefetch)

    def _side_stream(self):
        """The second CUDA stream of ``overlapped`` steps (made at its first use)."""
        if self._side is None:
            self._side = self._wp.Stream(self.device)
        return self._side

    def _priority_stream(self):
        """The CUDA stream of ``search_priority`` steps, of the higher of Warp's two priorities (made at its first
        use; the second stream has the default, the lower)."""
        if self._priority is None:
            self._priority = self._wp.Stream(self.device, priority=-1)
        return self._priority

    def _fork_point(self):
        """Record ``_fork`` on the step's stream: where the second stream of an ``overlapped`` step starts."""
        if self._fork is None:
            self._fork = self._wp.Event(self.device)
        return self._wp.record_event(self._fork)

    def _fork_side(self, fork):
        """The second stream, made to wait for the event ``fork``."""
        stream = self._side_stream()
        stream.wait_event(fork)
        return stream

    def _join_side(self) -> None:
        """The step's stream waits for the second one (the end of an ``overlapped`` step)."""
        self._wp.wait_stream(self._side_stream())

    def surface_solve(self, u, w, close: int = 0, before=None) -> None:
        """Red-black Gauss-Seidel sweeps of the surface conditions on (u, w) until the largest change is at most
        ``tolerance`` times the largest surface displacement: the body's part of the face forces, then all sweeps
        in one launch of one block (``solve_faces``), its sweeps and a failure counted in the control array
        (``close`` = 1: the last of a step's launches, which closes the step; ``before``: called just before
        that launch)."""
        self.face_body_force(u, w)
        if before is not None:
            before()
        self._wp.launch(self._face_kernel(), dim=self._face_threads,
                        block_dim=self._face_threads, inputs=self.face_solve_args(u, w, close))

    def _face_kernel(self):
        """The build of ``surfaces.solve_faces`` for this solver's face solve and its box (``held``)."""
        return self._k_surf.solve_faces_kernel(self.direct, self.held())

    def face_solve_args(self, u, w, close: int, tail=None) -> list:
        """The arguments of ``solve_faces``, which ``search_contact`` takes first too: the faces of (u, w), the
        top condition, the band and body forces, the sweep parameters, the control array, what closing the
        step needs (``close`` = 1: the kernel closes it, ``kernels.control.close_step``), the stencil with
        whether the kernel computes the face body itself (``face_body_force``), and the condensed tail's
        coefficients and chunk ends (``tail``, a ``Contact`` tail, with which the kernel solves the top face
        only: a free bottom is condensed whole; or None: arrays that are not read)."""
        axi, mirror = self._flags
        coef, z = self._no_tail if tail is None else (tail.coef, tail.z)
        return [u, w, self.top_mode, self.top_value, self._band, self._body, self._h, axi, mirror,
                self.free_faces if tail is None else 1, self._box[1], self.dtype(self.tolerance), self.max_sweeps,
                self._ctl, self._running, self._log, self._energy, int(close), self._slot, self._stencil,
                int(tail is None and self._body_here()), self._system, coef, z]

    def held(self, tail=None) -> int:
        """How many equations a thread of the one-block kernel the direct solve's faces need where that is at
        most four (1, 2 or 4), or the top face's head where its tail is condensed (``tail``) at most two; the
        kernel is then built with ``surfaces.solve_held_system``, ``solve_paired_system`` or
        ``solve_quad_system`` only (each thread sets its equations in registers, no ``system`` but the quads'
        parking); else 0, and never with one thread a block (the CPU). A head four a thread is not taken: with
        it the float64 step at 2e6 / 4e6 points (heads of 709 / 1002 nodes) was 6-9% slower on an H100 than at
        76ac119 (whose reductions were Warp's; the shuffles alone were even / 3% slower on an H200), its search
        kernel 1024 B of stack a thread against 312 through ``system`` (docs/performance.md, seventeenth
        session)."""
        m = min(self._box[1], self.grid.nx - 1)
        faces, most = self.free_faces, 4
        if tail is not None:
            m, faces, most = min(m, tail.head), 1, 2
        slots = min(self._face_threads, int(self._k_surf.PCR_SLOTS))
        return held_equations(faces, m, slots, most) if self.direct else 0

    def _body_here(self) -> bool:
        """Whether the one-block solve computes the face body force itself (up to FACE_BODY_IN_BLOCK face nodes)."""
        return self.free_faces * self._box[1] <= FACE_BODY_IN_BLOCK

    def face_body_force(self, u, w, every: bool = False) -> None:
        """The part of the face forces that the face values do not change (``surfaces.face_body``), for the
        banded sweeps that follow on the same interior: one launch over wide faces (or ``every`` face: a
        condensed tail's solve needs it before the search); narrow ones (``_body_here``) get it inside the
        solve's block, and nothing is launched here."""
        if every or not self._body_here():
            self._wp.launch(self._k_surf.face_body_force, dim=(self.free_faces, self._box[1]),
                            inputs=[u, w, self._stencil, self._flags[1], self._body, self._ctl, self._slot])

    def solve_surfaces(self, u, w) -> int:
        """The surface solve on its own, run now (not part of a step): returns the sweeps used, raises
        :class:`BoundaryNotConverged`."""
        wp = self._wp
        with wp.ScopedDevice(self.device):
            self.surface_solve(u, w)
            ctl = self._ctl.numpy()
        c = self._k_ctl
        if ctl[c.ERROR] == c.BOUNDARY_NOT_CONVERGED:
            self._ctl.assign(self._ctl_start())
            raise BoundaryNotConverged(self._boundary_message(int(ctl[c.STEP]) + 1))
        ctl[c.STEP_SWEEPS] = 0  # not a step's sweeps
        self._ctl.assign(ctl)
        return int(ctl[c.SWEEPS])

    def _boundary_message(self, step: int) -> str:
        if self.direct:
            return (f"the direct surface solve gave a value that is not finite at step {step} (the field it was "
                    "given was not finite: the scheme blew up)")
        return (f"surface Gauss-Seidel did not converge at step {step}: the change stayed above "
                f"{self.tolerance:.1e} x the largest face displacement (or was not finite) after "
                f"{self.max_sweeps} sweeps (boundary_max_sweeps = {self.max_sweeps})")

    def sync(self) -> None:
        """Read the device log of the steps since the last read: ``sweeps``, the contact history, ``stopped``;
        raise the error of a failed step (the state is then that of the failed step)."""
        c = self._k_ctl
        ctl, log, running = self._host_views()
        done = int(ctl[c.STEP])
        if done > self._synced:
            log = self._log.numpy() if log is None else log
            rows = log[(np.arange(self._synced, done)) % LOG_ROWS]
            self.sweeps.extend(rows[:, c.LOG_SWEEPS].astype(np.int64).tolist())
            if self.contact is not None:
                self.contact.record(rows)
            self._synced = done
        if self.state.step != done:  # the device stopped before the steps launched since
            self.state.swap(self.dt, done - self.state.step)
        self.stopped = bool((self._running.numpy() if running is None else running)[0] == 0)
        error, at = int(ctl[c.ERROR]), int(ctl[c.ERROR_STEP])
        if error == c.BOUNDARY_NOT_CONVERGED:
            raise BoundaryNotConverged(self._boundary_message(at))
        if error:
            from .contact import ContactNotResolved

            raise ContactNotResolved(self.contact.error_message(error, at))

    def _ctl_start(self) -> np.ndarray:
        """The control array as a run starts: counters and error zero, every go slot 1."""
        c = self._k_ctl
        ctl = np.zeros(c.CTL_SIZE, dtype=np.int32)
        ctl[[c.GO, c.GO + 1, c.ALWAYS]] = 1
        return ctl

    def _host_views(self):
        """(ctl, log, running) as the host reads them: on the CPU numpy views of the same memory, made once (the
        CPU reads the log every step); on CUDA the control array copied now, the others None (copied where
        needed)."""
        if self.device.is_cuda:
            return self._ctl.numpy(), None, None
        if self._views is None:
            self._views = (self._ctl.numpy(), self._log.numpy(), self._running.numpy())
        return self._views

    @property
    def last_sweeps(self) -> int:
        """Surface sweeps of the last step."""
        self.sync()
        return self.sweeps[-1] if self.sweeps else 0

    @property
    def total_sweeps(self) -> int:
        self.sync()
        return int(sum(self.sweeps))

    def edge_coordinates(self) -> tuple[np.ndarray, np.ndarray]:
        """(j, i) of the edge nodes of the whole grid in ``elastodynamics.edge_node``'s order: rows 0, 1, the rows
        from ny - 2, then columns 0, 1 and those from nx - 2 of the rows in between."""
        ny, nx = self.grid.shape
        j_bottom = max(2, ny - 2)
        rows = np.r_[0:2, j_bottom:ny]
        cols = np.r_[0:min(nx, 2), max(2, nx - 2):nx]
        mid = np.arange(2, j_bottom)
        j = np.r_[np.repeat(rows, nx), np.repeat(mid, cols.size)]
        i = np.r_[np.tile(np.arange(nx), rows.size), np.tile(cols, mid.size)]
        return j, i

    def face_force(self, u, w) -> tuple[np.ndarray, np.ndarray]:
        """F = -dE/du of the general force (``nodal_force``) at the face nodes of (u, w): two float64 arrays
        (faces, nx), zero at the fixed nodes (the face conditions' residual, the reactions under a prescribed
        displacement)."""
        wp = self._wp
        axi, mirror = self._flags
        ny, nx = self.grid.shape
        with wp.ScopedDevice(self.device):
            out = wp.zeros((2, self._edge_nodes(ny, nx)), dtype=self.dtype)
            wp.launch(self._k_elasto.edge_force, dim=out.shape[1],
                      inputs=[u, w, self._k2, self._h, axi, mirror, self._bottom_free, out])
        f = out.numpy().astype(np.float64)
        return tuple(np.stack([f[c, at] for at in self._face_nodes()]) for c in (0, 1))

    def _face_nodes(self) -> list[np.ndarray]:
        """The positions of the free faces' nodes (row 0, and row ny - 1 if free) in the edge order, by column."""
        j, i = self.edge_coordinates()
        rows = [0, self.grid.ny - 1][: self.free_faces]
        return [np.flatnonzero(j == row)[np.argsort(i[j == row])] for row in rows]

    def _edge_stencil(self):
        """The general force at every edge node (``edge_coordinates``) as a 3 x 3 stencil of coefficients on the
        neighbours' u and w, and the face band (``surfaces.BAND``'s layout band[side, i, 6 out + 3 in + d + 1]:
        the face row of the face nodes' stencil), by probing F = -K v with unit displacements on a lattice five
        apart in both directions near the edges (25 offsets x 2 components): the force reaches at most two
        nodes (a node term's gradients at a neighbour), so each edge node sees exactly one probe of each offset
        within two. The stencil is stencil[18 out + 9 in + 3 (dj + 1) + di + 1, edge node], divided by the
        node's mass where it has one (the acceleration; the massless faces keep the force). A coupling at
        distance two is an error: the stencil has none, and the red-black sweeps update the face nodes of a
        colour in parallel; the face's diagonal -dF_s/du_s must be positive."""
        wp = self._wp
        k = self._k_surf
        axi, mirror = self._flags
        ny, nx = self.grid.shape
        j, i = self.edge_coordinates()
        n = j.size
        coef = np.zeros((2, 2, 5, 5, n))  # out, in, dj + 2, di + 2, node
        rows, cols = np.arange(ny), np.arange(nx)
        strips = [(rows[:4], cols), (rows[max(0, ny - 4):], cols), (rows, cols[:4]), (rows, cols[max(0, nx - 4):])]
        view = lambda a, r, c: a[int(r[0]):int(r[-1]) + 1, int(c[0]):int(c[-1]) + 1]  # noqa: E731
        nodes = np.arange(n)
        with wp.ScopedDevice(self.device):
            zero = wp.zeros(self.grid.shape, dtype=self.dtype)
            probe = wp.zeros(self.grid.shape, dtype=self.dtype)
            out = wp.zeros((2, n), dtype=self.dtype)
            for comp in (0, 1):
                uu, ww = (probe, zero) if comp == 0 else (zero, probe)
                for oj in range(5):
                    for oi in range(5):
                        for r, c in strips:  # the lattice within two of the edge nodes, strip by strip
                            view(probe, r, c).assign(
                                np.outer(r % 5 == oj, c % 5 == oi).astype(self.np_dtype))
                        out.zero_()
                        wp.launch(self._k_elasto.edge_force, dim=n,
                                  inputs=[uu, ww, self._k2, self._h, axi, mirror, self._bottom_free, out])
                        dj = (oj - j + 2) % 5  # + 2: the probe node (j + dj - 2, i + di - 2) that node sees
                        di = (oi - i + 2) % 5
                        coef[:, comp, dj, di, nodes] = out.numpy()
                        for r, c in strips:
                            view(probe, r, c).zero_()
        far = coef.copy()
        far[:, :, 1:4, 1:4] = 0.0
        if np.any(far != 0.0):
            raise RuntimeError(f"the force couples nodes two apart (|dF/du| = {np.abs(far).max():.3g}): the edge "
                               "stencil reaches one node, and the red-black face sweeps update a colour in parallel")
        mass = self.node_mass()[j, i]
        near = coef[:, :, 1:4, 1:4].reshape(36, n)
        stencil = np.where(mass > 0.0, near / np.where(mass > 0.0, mass, 1.0), near)
        faces = self.free_faces
        band = np.zeros((faces, nx, k.BAND))
        for side, at in enumerate(self._face_nodes()):
            for out_ in (0, 1):
                for comp in (0, 1):
                    band[side, :, 6 * out_ + 3 * comp:6 * out_ + 3 * comp + 3] = coef[out_, comp, 2, 1:4][:, at].T
        swept = np.ones((faces, nx), dtype=bool)
        swept[:, -1] = False  # fixed nodes are never swept
        if not mirror:
            swept[:, 0] = False
        swept_u = swept.copy()
        swept_u[:, 0] = False  # u = 0 on the axis / mirror
        if np.any(-band[:, :, k.U_U][swept_u] <= 0) or np.any(-band[:, :, k.W_W][swept] <= 0):
            raise RuntimeError("face stiffness is not positive: the discrete energy is not convex")
        band[:, :, k.RELAX_U][swept_u] = self.omega / band[:, :, k.U_U][swept_u]
        band[:, :, k.RELAX_W][swept] = self.omega / band[:, :, k.W_W][swept]
        with wp.ScopedDevice(self.device):
            return (wp.array(stencil.astype(self.np_dtype), dtype=self.dtype),
                    wp.array(band.astype(self.np_dtype), dtype=self.dtype))

    def face_matrix(self, side: int = 0) -> np.ndarray:
        """The face solve's equations of face ``side`` as a dense matrix (2 nx x 2 nx, unknowns ordered u_0, w_0,
        u_1, w_1, ...): the face stiffness -dF_s/d(u, w) from the band, for analysis (the solves never assemble
        it; rows and columns of the nodes they do not move are included)."""
        band = self._band.numpy()[side].astype(np.float64)
        nx = band.shape[0]
        k = np.zeros((2 * nx, 2 * nx))
        for out in (0, 1):
            for comp in (0, 1):
                for d in (-1, 0, 1):
                    i = np.arange(max(0, -d), nx - max(0, d))
                    k[2 * i + out, 2 * (i + d) + comp] = -band[i, 6 * out + 3 * comp + d + 1]
        return k

    def displacement(self) -> tuple[np.ndarray, np.ndarray]:
        """(u, w) at the current level as float64 numpy arrays of shape (ny, nx)."""
        return self.state.u.numpy().astype(np.float64), self.state.w.numpy().astype(np.float64)

    def stress(self) -> dict[str, np.ndarray]:
        """Stress fields at the current level: sigma_xx (sigma_rr), sigma_yy (sigma_zz), sigma_xy (sigma_rz),
        sigma_tt (sigma_thetatheta; plane strain: the out-of-plane normal stress). Row 0 is the top surface."""
        wp = self._wp
        axi, mirror = self._flags
        with wp.ScopedDevice(self.device):
            out = [wp.empty(self.grid.shape, dtype=self.dtype) for _ in range(4)]
            wp.launch(self._k_diag.compute_stress, dim=self.grid.shape,
                      inputs=[self.state.u, self.state.w, self._k2, self._h, axi, mirror, *out])
        return {k: a.numpy().astype(np.float64) for k, a in zip(("sigma_xx", "sigma_yy", "sigma_xy", "sigma_tt"), out)}

    def face_profiles(self) -> dict[str, np.ndarray]:
        """Profiles along the top face at the current level: sigma_yy (the normal traction: the contact stress
        under an indenter, from the nodal reaction), sigma_xx (sigma_rr), sigma_tt (sigma_thetatheta), sigma_xy
        and w (displacement into the plate)."""
        wp = self._wp
        axi, mirror = self._flags
        nx = self.grid.nx
        with wp.ScopedDevice(self.device):
            out = wp.zeros((4, nx), dtype=self.dtype)
            wp.launch(self._k_diag.face_stress, dim=nx,
                      inputs=[self.state.u, self.state.w, self._k2, self._h, axi, mirror, out])
        o = out.numpy().astype(np.float64)
        area = self.lateral_measure()
        normal = self.face_force(self.state.u, self.state.w)[1][0] / area
        normal[-1] = 0.0
        return {"sigma_yy": normal, "sigma_xx": o[0], "sigma_tt": o[1], "sigma_xy": o[2], "w": o[3]}

    def lateral_measure(self) -> np.ndarray:
        """The lateral measure A_i of each node: h (h/2 on a mirror), or 2 pi r_i h (pi h^2/4 on the axis)."""
        g, h = self.grid, self.grid.h
        if g.axisymmetric:
            a = 2.0 * np.pi * np.arange(g.nx) * h * h
            a[0] = 0.25 * np.pi * h * h
        else:
            a = np.full(g.nx, h)
            if g.mirror:
                a[0] = 0.5 * h
        return a

    def finite(self) -> bool:
        """Whether the displacement at the current level is finite at every node: on CUDA a flag set on the
        device (``diagnostics.flag_not_finite``) and read, so that the host copies one value and not the fields;
        on the CPU numpy tests the fields in place (views of the same memory: no copy, and no launch, whose
        argument packing and one-thread loop were the slower there when tried)."""
        wp = self._wp
        s = self.state
        if self.device.is_cpu:
            return bool(np.isfinite(s.u.numpy()).all() and np.isfinite(s.w.numpy()).all())
        self._not_finite.zero_()
        with wp.ScopedDevice(self.device):
            wp.launch(self._k_diag.flag_not_finite, dim=self.grid.shape,
                      inputs=[s.u, s.w, self._not_finite])
        return int(self._not_finite.numpy()[0]) == 0

    def energy(self) -> dict[str, float]:
        """The energy the scheme conserves between the two stored levels n-1 and n: kinetic
        (1/2) m |u^n - u^{n-1}|^2 / dt^2 and strain (1/2) u^n.K u^{n-1}. Plane strain: per unit length (only
        x >= 0 with a mirror); axisymmetric: the whole body (2 pi r weights)."""
        wp = self._wp
        s = self.state
        with wp.ScopedDevice(self.device):
            self._launch_energy(s.u, s.w, s.u_prev, s.w_prev)
        kin, strain, _ = self._energy.numpy()
        return {"kinetic": float(kin), "strain": float(strain), "total": float(kin + strain)}

    def _launch_energy(self, u_new, w_new, u_old, w_old) -> None:
        """The energy's two sums into ``_energy`` (kinetic, strain), a thread a column's ENERGY_ROWS_CUDA rows
        on CUDA (one atomic add a thread), INTERIOR_ROWS_CPU on the CPU (as the interior's march: the rows a
        column touches stay in the caches; ``benchmarks/check_cost.py --rows 1 8 64 0`` at 2e5 points: the
        kinetic sum 1.9 ms with 8 rows a thread against 5.2 ms with one and 13.0 ms with 64 or the whole
        column, the strain sum 18.7-25.0 ms, the least with one or 8)."""
        rows = INTERIOR_ROWS_CPU if self.device.is_cpu else ENERGY_ROWS_CUDA
        self._energy.zero_()
        self._energy_sum("kinetic", rows, u_new, w_new, u_old, w_old)
        self._energy_sum("strain", rows, u_new, w_new, u_old, w_old)

    def _energy_sum(self, which: str, rows: int, u_new, w_new, u_old, w_old) -> None:
        """One of the energy's sums, ``kinetic`` (``diagnostics.kinetic_energy``) or ``strain``
        (``strain_product``), added into its slot of ``_energy``, ``rows`` rows of a column a thread (0: the
        whole column)."""
        axi, mirror = self._flags
        ny, nx = self.grid.shape
        rows = min(ny, rows or ny)
        kernel, first, slot = ((self._k_diag.kinetic_energy, self.dtype(self.dt), 0) if which == "kinetic"
                               else (self._k_diag.strain_product, self._k2, 1))
        self._wp.launch(kernel, dim=(-(-ny // rows), nx),
                        inputs=[u_new, w_new, u_old, w_old, first, self._h, axi, mirror, self._bottom_free, rows,
                                self._energy[slot:slot + 1]])
