"""CPU and GPU agree on the same scene (runs wherever a CUDA device is present).

The kernels are the same source on both devices; the time step uses no atomics and no reductions (the
Gauss-Seidel convergence test reads a max, which is order-independent), so float64 results agree to rounding
differences of the compilers (fused multiply-adds): asserted to 1e-12 relative; float32 to 1e-5.
"""

import numpy as np
import pytest

from warpplate.device import select_device
from warpplate.problem import Material, Numerics, Plate, PressureLoad, Problem
from warpplate.solver import Solver


def _cuda_available() -> bool:
    import warp as wp

    select_device("cpu")
    return wp.is_cuda_available()


pytestmark = pytest.mark.gpu


def _scene(device: str, precision: str, geometry: str, bottom: str, face_solve: str = "direct") -> Problem:
    return Problem(
        material=Material(poisson=0.3),
        plate=Plate(bottom=bottom),
        geometry=geometry,
        t_end=2.5,
        observe=1.5,
        load=PressureLoad(half_width=0.5, rise_time=0.5, amplitude=1e-3),
        numerics=Numerics(cells_per_h=24, device=device, precision=precision, face_solve=face_solve),
    )


def _run(problem: Problem):
    s = Solver(problem)
    sweeps = []
    for _ in range(s.n_steps):
        s.step()
        sweeps.append(s.last_sweeps)
    u, w = s.displacement()
    return u, w, s.energy()["total"], sweeps


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("precision,tol", [("float64", 1e-12), ("float32", 1e-5)])
@pytest.mark.parametrize("geometry,bottom", [("axisymmetric", "free"), ("plane", "clamped")])
@pytest.mark.parametrize("face_solve", ["direct", "sweeps"])
def test_cpu_and_gpu_agree(precision, tol, geometry, bottom, face_solve):
    """(The direct face solve reduces all the way on the CPU's one thread, in parallel on the GPU's block.)"""
    ref = _run(_scene("cpu", precision, geometry, bottom, face_solve))
    gpu = _run(_scene("cuda", precision, geometry, bottom, face_solve))
    scale = np.abs(ref[1]).max()
    assert scale > 0
    du = np.abs(gpu[0] - ref[0]).max() / scale
    dw = np.abs(gpu[1] - ref[1]).max() / scale
    print(f"{geometry} {bottom} {precision} {face_solve}: max |GPU - CPU| / max |w|: u {du:.2e}, w {dw:.2e}; "
          f"energy {abs(gpu[2] - ref[2]) / abs(ref[2]):.2e}; sweeps CPU {sum(ref[3])} GPU {sum(gpu[3])}")
    assert du < tol and dw < tol
    assert abs(gpu[2] - ref[2]) <= tol * abs(ref[2])


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("case,bottom", [("sphere", "clamped"), ("wedge", "free")])
@pytest.mark.parametrize("face_solve", ["direct", "sweeps"])
def test_cpu_and_gpu_agree_on_contact(case, bottom, face_solve):
    """The contact-edge iteration takes the same decisions on both devices (same contact sets step by step)
    and the force history agrees to 1e-11 relative in float64."""
    import dataclasses

    from warpplate.scenes import paper_case, run_contact

    def problem(d):
        p = paper_case(case, bottom, cells_per_h=16, t_end=3.0, device=d)
        return dataclasses.replace(p, numerics=dataclasses.replace(p.numerics, face_solve=face_solve))

    runs = {d: run_contact(problem(d))[0] for d in ("cpu", "cuda")}
    cpu, gpu = runs["cpu"], runs["cuda"]
    np.testing.assert_array_equal(cpu.contact_radius, gpu.contact_radius)
    df = np.abs(gpu.force - cpu.force).max() / np.abs(cpu.force).max()
    print(f"{case} {bottom} {face_solve}: force max |GPU - CPU| / max |F| = {df:.2e}; trials CPU {cpu.trials.sum()} GPU {gpu.trials.sum()}")
    assert df < 1e-11


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_captured_step_equals_eager_step_on_gpu(precision):
    """The step captured as a CUDA graph (its loops inside its kernels) and the same launches run eagerly
    (host loops on the same conditions) give the same history bit for bit: the graph changes only who launches."""
    from warpplate.scenes import paper_case, run_contact
    from warpplate.solver import Solver

    problem = paper_case("sphere", "free", cells_per_h=16, t_end=3.0, device="cuda", precision=precision)
    runs = []
    for graphs in (True, False):
        s = Solver(problem)
        s.use_graphs = graphs
        runs.append(run_contact(problem, solver=s)[0])
        assert any(s._graphs.values()) == graphs and s.use_graphs == graphs  # captured (no eager fallback)
    np.testing.assert_array_equal(runs[0].force, runs[1].force)
    np.testing.assert_array_equal(runs[0].sweeps, runs[1].sweeps)
    np.testing.assert_array_equal(runs[0].trials, runs[1].trials)


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("graphs", [True, False])
def test_overlapped_step_equals_one_stream_step_on_gpu(precision, graphs):
    """The interior below row 2 on a second stream beside the face solve (``Solver.overlapped``) and the same
    launches on one stream give the same contact history and the same field bit for bit, captured and eager:
    the two branches touch disjoint nodes (a race would change the result from run to run)."""
    from warpplate.scenes import paper_case, run_contact
    from warpplate.solver import Solver

    problem = paper_case("sphere", "free", cells_per_h=16, t_end=3.0, device="cuda", precision=precision)
    runs, fields = [], []
    for overlap, fork_at in ((True, "start"), (True, "search"), (False, "start")):  # (fork_at: Solver.fork_at)
        s = Solver(problem)
        s.use_graphs, s.overlap, s.fork_at = graphs, overlap, fork_at
        runs.append(run_contact(problem, solver=s)[0])
        assert s.overlapped() == overlap and s.use_graphs == graphs and s.overlap == overlap  # no fallback
        if graphs:
            assert any(g for k, g in s._graphs.items() if k[4] == overlap)  # (key[4]: the step's two streams)
        fields.append(s.displacement())
    for other in (1, 2):
        for name in ("force", "sweeps", "trials", "contact_radius"):
            np.testing.assert_array_equal(getattr(runs[0], name), getattr(runs[other], name))
        np.testing.assert_array_equal(fields[0][0], fields[other][0])
        np.testing.assert_array_equal(fields[0][1], fields[other][1])


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
def test_cpu_and_gpu_agree_on_random_scenes():
    """Property-based: random material, geometry, bottom and load; CPU and GPU (float64) agree to 1e-12 of max |w|
    after 40 steps, with the same sweeps."""
    from hypothesis import given, settings
    from hypothesis import strategies as st

    @settings(max_examples=6, deadline=None)
    @given(nu=st.floats(0.0, 0.45), geometry=st.sampled_from(["plane", "axisymmetric"]),
           bottom=st.sampled_from(["clamped", "free", "halfspace"]), half=st.floats(0.2, 0.8),
           rise=st.floats(0.2, 1.0))
    def check(nu, geometry, bottom, half, rise):
        out = []
        for device in ("cpu", "cuda"):
            p = Problem(material=Material(poisson=nu), plate=Plate(bottom=bottom), geometry=geometry, t_end=1.0,
                        observe=1.0, load=PressureLoad(half_width=half, rise_time=rise, amplitude=1e-3),
                        numerics=Numerics(cells_per_h=12, device=device))
            s = Solver(p)
            for _ in range(min(40, s.n_steps)):
                s.step()
            s.sync()  # CUDA reads the device log in blocks
            out.append((s.displacement(), list(s.sweeps)))
        (uc, wc), sc = out[0]
        (ug, wg), sg = out[1]
        scale = np.abs(wc).max()
        assert max(np.abs(ug - uc).max(), np.abs(wg - wc).max()) <= 1e-12 * scale
        assert sc == sg

    check()


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("precision,tol", [("float64", 1e-10), ("float32", 1e-4)])
@pytest.mark.parametrize("case,bottom", [("sphere", "free"), ("cone", "halfspace")])
def test_direct_solve_and_sweeps_agree_on_gpu(case, bottom, precision, tol):
    """On the GPU the direct face solve runs as parallel cyclic reduction in a block of 256 threads (barriers by
    __syncthreads): a contact run with it and one with the sweeps take the same contact sets at every step and
    give the same force to the sweeps' tolerance (float64 1e-12, float32 1e-6 of the face displacement)."""
    import dataclasses

    from warpplate.scenes import paper_case, run_contact

    runs = {}
    for face_solve in ("direct", "sweeps"):
        p = paper_case(case, bottom, cells_per_h=16, t_end=3.0, device="cuda", precision=precision)
        runs[face_solve] = run_contact(dataclasses.replace(
            p, numerics=dataclasses.replace(p.numerics, face_solve=face_solve)))[0]
    di, sw = runs["direct"], runs["sweeps"]
    df = np.abs(di.force - sw.force).max() / np.abs(sw.force).max()
    print(f"{case} {bottom} {precision}: max |F_direct - F_sweeps| / max |F| = {df:.2e}; trials "
          f"{di.trials.sum()} / {sw.trials.sum()}")
    np.testing.assert_array_equal(di.contact_radius, sw.contact_radius)
    assert di.sweeps.sum() == 0 and sw.sweeps.sum() > 0 and df < tol


def _wide_run(scene: str, device: str, steps: int = 40, nx: int = 700):
    """A run on faces wider than the GPU's block of 256 threads (``nx`` columns, the whole width every step):
    where the faces' equations do not fit the block four a thread, the direct solve's cyclic reduction down to
    256 equations, then its parallel levels in shared memory; where two or four a thread fit, those in
    registers (``surfaces.solve_paired_system``, ``solve_quad_system``). Returns the displacement, the
    contact's forces and nodes a step, ``Solver.held()`` and whether the top face's tail is condensed."""
    import dataclasses

    from warpplate.grid import Grid
    from warpplate.problem import Drive, Indenter

    num = Numerics(cells_per_h=40, device=device, precision="float64", face_solve="direct")
    if scene == "contact":  # one face (clamped bottom), a flat punch
        p = Problem(plate=Plate(bottom="clamped"), indenter=Indenter(shape="flat", radius=0.5),
                    drive=Drive(velocity=0.01), t_end=2.0, observe=1.0, numerics=num)
    else:  # two faces (free bottom), a pressure load
        p = Problem(plate=Plate(bottom="free"), load=PressureLoad(half_width=0.5, rise_time=0.2, amplitude=1e-3),
                    t_end=2.0, observe=1.0, numerics=num)
    g = Grid.for_problem(p)
    s = Solver(p, dataclasses.replace(g, nx=nx, reason="wide faces"))
    s.use_active_region = False
    for _ in range(steps):
        s.step()
    s.sync()
    forces = [r.force for r in s.contact.history] if s.contact is not None else []
    nodes = [r.contact_nodes for r in s.contact.history] if s.contact is not None else []
    return s.displacement(), forces, nodes, s.held(), s.contact is not None and s.contact.tail() is not None


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("scene,nx,held", [("contact", 1100, 0), ("load", 700, 0), ("contact", 540, 4),
                                           ("load", 400, 4), ("contact", 400, 2), ("load", 250, 2)])
def test_cpu_and_gpu_agree_on_wide_faces(scene, nx, held):
    """Faces of 1099 moving nodes (one, under a flat punch) and 699 (two, a free plate under a pressure load):
    on the GPU the direct solve reduces cyclically to at most 256 equations, solves those by parallel levels
    through shared memory and substitutes back (the punch's face with its tail condensed); of 539 (one face,
    its tail too short to condense) and 399 (two), four equations a thread of the block (``Solver.held`` = 4:
    two levels of cyclic reduction in registers and the shared buffer first); of 399 (one face) and 249 (two),
    two a thread (``Solver.held`` = 2); on the CPU one thread reduces all the way. float64 agrees to 1e-12 of
    max |w|, the contact's force to 1e-12 of its largest, with the same contact nodes at every step."""
    (uc, wc), fc, nc, _, _ = _wide_run(scene, "cpu", nx=nx)
    (ug, wg), fg, ng, held_gpu, tail_gpu = _wide_run(scene, "cuda", nx=nx)
    assert held_gpu == held and tail_gpu == (scene == "contact" and nx == 1100)
    scale = np.abs(wc).max()
    assert scale > 0
    d = max(np.abs(ug - uc).max(), np.abs(wg - wc).max()) / scale
    print(f"wide faces, {scene}: max |GPU - CPU| / max |w| = {d:.2e}")
    assert d < 1e-12
    assert nc == ng
    if fc:
        assert np.abs(np.array(fg) - np.array(fc)).max() <= 1e-12 * np.abs(fc).max() and np.abs(fc).max() > 0


def _punch_on_gpu(cells: int, nx: int, precision: str):
    """(problem, grid): a flat punch (radius H/2) pressed at V = 0.01 c1 into a clamped plate, on the GPU, at
    ``cells`` cells/H and ``nx`` columns (wider than the problem's own grid)."""
    import dataclasses

    from warpplate.grid import Grid
    from warpplate.problem import Drive, Indenter

    num = Numerics(cells_per_h=cells, device="cuda", precision=precision)
    p = Problem(plate=Plate(bottom="clamped"), indenter=Indenter(shape="flat", radius=0.5),
                drive=Drive(velocity=0.01), t_end=0.5, observe=0.8, numerics=num)
    return p, dataclasses.replace(Grid.for_problem(p), nx=nx, reason=f"{nx} columns for the interior's launch")


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("registers,pairs", [(None, False), (64, False), (None, True)])
def test_interior_leaving_an_sm_free_equals_every_sm_on_gpu(precision, registers, pairs):
    """An overlapped step whose interior runs in the blocks of ``Solver._spare_sm`` (one per SM but one, a
    grid-stride loop; a grid of 200 cells/H and 12000 columns, more interior threads than those blocks hold, also
    the 131 blocks of 1024 threads that a cap of 64 registers gives on an H100 or H200)
    gives the same contact history and field bit for bit as the interior over every SM and as one stream; the
    march as compiled and with a register cap (``Solver.interior_registers``), each against the march as
    compiled on one stream; and the march two columns a thread (``Solver.interior_pairs``) likewise over every SM,
    and to rounding on one stream (where the march, not the edge kernel, does row 2) and against the one-column
    march on one stream (``test_every_march_build_equals_the_solvers_on_gpu``)."""
    # 12000 columns at 16 rows a thread: 13 x 11996 interior threads, more than the 131 blocks of 1024 threads
    # that a cap of 64 registers gives on an H100 or H200 hold (8000 columns were fewer: the cap did not apply,
    # and the test failed); two columns a thread at 4 rows: 50 x 5998
    p, g = _punch_on_gpu(200, 12000, precision)
    results = []
    for overlap, spare, regs, two in ((True, True, registers, pairs), (True, False, registers, pairs),
                                      (False, False, registers, pairs), (False, False, None, False)):
        s = Solver(p, g)
        s.use_active_region, s.overlap, s.spare_sm, s.interior_registers = False, overlap, spare, regs
        s.interior_pairs, s.interior_rows = two, (4 if two else 16)
        for _ in range(30):
            s.step()
        s.sync()
        assert s.overlapped() == overlap
        capped = s.interior_blocks[1] > 0
        assert capped == spare, s.interior_blocks  # the cap applied exactly where asked
        if spare:
            assert s.interior_blocks == (s._spare_sm()[0], s.device.sm_count - 1)
        results.append((s.displacement(), [r.force for r in s.contact.history],
                        [r.contact_nodes for r in s.contact.history]))
    (u0, w0), f0, n0 = results[0]
    assert np.abs(w0).max() > 0 and n0[-1] > 0
    # (two columns a thread: on one stream the march does row 2 as well, which an overlapped step's edge kernel
    # does: the same formula, rounded otherwise, so those runs agree to rounding)
    for (u, w), f, n in results[1:2] + ([] if pairs else results[2:]):
        np.testing.assert_array_equal(u, u0)
        np.testing.assert_array_equal(w, w0)
        assert f == f0 and n == n0
    for (u, w), f, n in results[2:] if pairs else []:
        rounding = {"float64": 1e-12, "float32": 1e-5}[precision] * np.abs(w0).max()
        np.testing.assert_allclose(u, u0, rtol=0, atol=rounding)
        np.testing.assert_allclose(w, w0, rtol=0, atol=rounding)
        np.testing.assert_allclose(f, f0, rtol=1e-4 if precision == "float32" else 1e-11)
        assert n == n0


def _kernel_node_priorities(graph) -> list[int]:
    """The priority attribute of each kernel node of a captured CUDA graph, through the driver's API."""
    import ctypes

    cuda = ctypes.CDLL("libcuda.so.1")
    count = ctypes.c_size_t(0)
    assert cuda.cuGraphGetNodes(graph.graph, None, ctypes.byref(count)) == 0
    nodes = (ctypes.c_void_p * count.value)()
    assert cuda.cuGraphGetNodes(graph.graph, nodes, ctypes.byref(count)) == 0
    priorities = []
    for node in nodes:
        kind = ctypes.c_int(-1)
        assert cuda.cuGraphNodeGetType(ctypes.c_void_p(node), ctypes.byref(kind)) == 0
        if kind.value == 0:  # CU_GRAPH_NODE_TYPE_KERNEL
            value = (ctypes.c_int * 16)()  # CUlaunchAttributeValue (64 bytes); priority: its first int
            assert cuda.cuGraphKernelNodeGetAttribute(ctypes.c_void_p(node), 8, value) == 0  # _PRIORITY
            priorities.append(value[0])
    return priorities


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("precision", ["float64", "float32"])
@pytest.mark.parametrize("fork", ["search", "start"])
def test_search_priority_keeps_the_bits_and_ranks_the_interior_below(precision, fork):
    """``Solver.search_priority``: the step captured on the higher-priority stream gives the same contact history
    and field bit for bit as without it (only the block scheduler's order changes), and its graph's kernel nodes
    carry the priorities: the interior's launch (the second stream's one node) the lower, every other node the
    higher; with the second stream forked at the search and at the step's start."""
    p, g = _punch_on_gpu(200, 12000, precision)
    results = []
    for priority in (True, False):
        s = Solver(p, g)
        s.use_active_region, s.spare_sm, s.search_priority, s.steps_per_graph = False, False, priority, (1,)
        s.fork_at = fork
        for _ in range(30):
            s.step()
        s.sync()
        assert s.overlapped()
        graph = list(s._graphs.values())[-1][0]
        ranks = _kernel_node_priorities(graph)
        low = [r for r in ranks if r == max(ranks)]
        if priority:
            assert len(low) == 1 and min(ranks) < max(ranks), ranks
        else:
            assert len(set(ranks)) == 1, ranks
        results.append((s.displacement(), [r.force for r in s.contact.history],
                        [r.contact_nodes for r in s.contact.history]))
    (u0, w0), f0, n0 = results[0]
    (u1, w1), f1, n1 = results[1]
    assert np.abs(w0).max() > 0 and n0[-1] > 0
    np.testing.assert_array_equal(u0, u1)
    np.testing.assert_array_equal(w0, w1)
    assert f0 == f1 and n0 == n1


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_every_march_build_equals_the_solvers_on_gpu(precision):
    """The march loading 1, 2 and 3 nodes ahead (``Solver.interior_ahead``), 3 ahead capped at 64 registers,
    with the lines 4, 8 and 16 rows ahead fetched into L2 (``Solver.interior_prefetch``), and 13, 16 and 31 rows a
    thread (``Solver.interior_rows``), 13 and 7 after a lead of 40% / 50% of the rows (``Solver.interior_lead``,
    its rows 8 a thread in float64, 3 in float32), on the GPU: a flat punch on a clamped plate over the whole
    grid (no active region), 41 x 164 points (one row a thread) and 201 x 8000 (16 rows a thread, 31 in float32,
    8 with two columns a thread), 20 steps,
    gives the same contact history and field bit for bit as the march one column a thread as the solver builds
    it. Two columns a thread (``Solver.interior_pairs``, on CUDA by default from 8e6 points in float32; here
    asked for, with other rows and prefetches)
    gives the same bits as its own default build, and the one-column march's field to rounding (the compiler
    fuses the two nodes' multiplies and adds into FMAs in its own way: on the CPU the bits are the same,
    tests/test_interior_launch.py) with the same contact nodes."""
    from warpplate.solver import INTERIOR_ROWS_FLOAT32_CUDA, interior_rows

    rounding = {"float64": 1e-12, "float32": 1e-5}[precision]
    for cells, nx in ((40, 164), (200, 8000)):
        p, g = _punch_on_gpu(cells, nx, precision)
        runs = {False: [], True: []}
        for ahead, registers, prefetch, rows, pairs, lead in (
                (None, None, None, None, False, 0), (1, None, 0, None, False, 0), (2, None, 0, None, False, 0),
                (3, None, 0, None, False, 0), (3, 64, 0, None, False, 0), (3, None, 8, None, False, 0),
                (2, None, 8, None, False, 0), (3, None, 4, None, False, 0), (2, None, 16, None, False, 0),
                (1, None, 4, None, False, 0), (2, None, 4, None, False, 0), (None, None, None, 16, False, 0),
                (None, None, None, 13, False, 0), (1, None, 4, 31, False, 0), (None, None, None, 13, False, 0.4),
                (None, None, None, None, True, 0), (None, None, 0, 7, True, 0), (None, None, 8, 31, True, 0),
                (None, None, 0, 7, True, 0.5)):
            s = Solver(p, g)
            s.use_active_region, s.interior_ahead, s.interior_registers = False, ahead, registers
            s.interior_prefetch, s.interior_rows, s.interior_pairs = prefetch, rows, pairs
            s.interior_lead = lead
            for _ in range(20):
                s.step()
            s.sync()
            assert s._pairs() is pairs
            if ahead is None and rows is None and prefetch is None:  # the solver's own rows a thread
                own = 8 if pairs else INTERIOR_ROWS_FLOAT32_CUDA if precision == "float32" else 16
                assert s.interior_rows_used == (1 if cells == 40 else own), s.interior_rows_used
                assert interior_rows(False, g.ny - 4, g.nx - 4) == (1 if cells == 40 else 16)
            elif rows:
                assert s.interior_rows_used == rows
            runs[pairs].append((s.displacement(), [r.force for r in s.contact.history],
                                [r.contact_nodes for r in s.contact.history]))
        (u0, w0), f0, n0 = runs[False][0]
        assert np.abs(w0).max() > 0 and f0[-1] < 0
        for group in runs.values():  # each against its group's first, bit for bit
            (ur, wr), fr, nr = group[0]
            for (u, w), f, n in group[1:]:
                np.testing.assert_array_equal(u, ur)
                np.testing.assert_array_equal(w, wr)
                assert f == fr and n == nr
        (u1, w1), f1, n1 = runs[True][0]
        scale = np.abs(w0).max()
        np.testing.assert_allclose(u1, u0, rtol=0, atol=rounding * scale)
        np.testing.assert_allclose(w1, w0, rtol=0, atol=rounding * scale)
        np.testing.assert_allclose(f1, f0, rtol=rounding * 10)
        assert n1 == n0


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("precision,tol", [("float64", 1e-11), ("float32", 2e-4)])
@pytest.mark.parametrize("face_solve", ["direct", "sweeps"])
def test_condensed_tail_on_gpu(precision, tol, face_solve, monkeypatch):
    """The top face's tail condensed out of the search (``warpplate.face_tail``) on the GPU: the same contact
    sets and force as on the CPU, and as the GPU's whole-face search; then a wide face (the contact benchmark's
    flat punch at 2e5 points, 40+ chunks) against its whole-face search."""
    import dataclasses

    import warpplate.solver as solver_module
    from warpplate.scenes import paper_case, run_contact

    monkeypatch.setattr(solver_module, "ACTIVE_MIN_POINTS", 0)
    for bottom in ("clamped", "free"):  # (free: the bottom face condensed whole)
        runs = {}
        for device, cond in (("cpu", 32), ("cuda", 32), ("cuda", None)):
            monkeypatch.setattr(Solver, "condense_tail_from", cond)
            p = paper_case("sphere", bottom, cells_per_h=24, t_end=5.0, device=device, precision=precision)
            p = dataclasses.replace(p, numerics=dataclasses.replace(p.numerics, face_solve=face_solve))
            s = Solver(p)
            runs[device, cond] = run_contact(p, solver=s)[0]
            if cond:
                assert s.contact._tails
        ref = runs["cpu", 32]
        for key in (("cuda", 32), ("cuda", None)):
            np.testing.assert_array_equal(runs[key].contact_radius, ref.contact_radius)
            df = np.abs(runs[key].force - ref.force).max() / np.abs(ref.force).max()
            print(f"sphere {bottom} {precision} {face_solve}: force {key} against the CPU's condensed: {df:.2e}")
            assert df < (tol if face_solve == "direct" else max(tol, 1e-9))  # (the sweeps: to their tolerance)
    from benchmarks.bench_step import build_contact_solver

    fields = {}
    for cond in (512, None):
        monkeypatch.setattr(Solver, "condense_tail_from", cond)
        s = build_contact_solver(2e5, precision, "axisymmetric", "cuda", face_solve=face_solve)
        for _ in range(300):
            s.step()
        s.sync()
        fields[cond] = (np.array([h.force for h in s.contact.history]), *s.displacement())
        if cond:
            assert s.contact.tail() is not None and s.contact.tail().chunks > 40
    df = np.abs(fields[512][0] - fields[None][0]).max() / np.abs(fields[None][0]).max()
    dw = np.abs(fields[512][2] - fields[None][2]).max() / np.abs(fields[None][2]).max()
    print(f"flat punch 2e5 {precision} {face_solve}: condensed against whole: force {df:.2e}, w {dw:.2e}")
    assert df < max(tol, 1e-9) and dw < max(tol, 1e-9)


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("precision", ["float64", "float32"])
def test_advance_equals_single_steps_on_gpu(precision, monkeypatch):
    """``Solver.advance``'s graphs of several steps (two streams, the spare SM, the growing boxes) give the history
    and field of one graph a step, bit for bit."""
    import warpplate.solver as solver_module
    from warpplate.scenes import paper_case

    monkeypatch.setattr(solver_module, "ACTIVE_MIN_POINTS", 0)
    monkeypatch.setattr(Solver, "steps_per_graph", solver_module.GRAPH_STEPS)  # (the default, made sure of)
    problem = paper_case("sphere", "free", cells_per_h=24, t_end=10.0, device="cuda", precision=precision)
    one, many = Solver(problem), Solver(problem)
    for _ in range(one.n_steps):
        one.step()
    many.advance(many.n_steps)
    one.sync()
    many.sync()
    assert max(key[-1] for key in many._graphs) > 1
    h = lambda s: np.array([(c.force, c.contact_nodes, c.max_sigma_xx) for c in s.contact.history])  # noqa: E731
    np.testing.assert_array_equal(h(many), h(one))
    for a, b in zip(many.displacement(), one.displacement()):
        np.testing.assert_array_equal(a, b)


@pytest.mark.skipif(not _cuda_available(), reason="no CUDA device here (CI has none; run on a GPU machine)")
@pytest.mark.parametrize("level", ["u", "w"])
def test_finite_flag_on_gpu(level):
    """``Solver.finite`` on CUDA (``diagnostics.flag_not_finite``, one value read back): a NaN or an infinity at
    one node of the current level is seen, and the field without it passes, as on the CPU."""
    from warpplate.scenes import paper_case

    s = Solver(paper_case("sphere", "clamped", cells_per_h=10, t_end=3.0, device="cuda"))
    for _ in range(5):
        s.step()
    assert s.finite()
    field = getattr(s.state, level)
    clean = field.numpy()
    for bad in (np.nan, np.inf, -np.inf):
        values = clean.copy()
        values[values.shape[0] - 2, values.shape[1] // 3] = bad
        field.assign(values)
        assert not s.finite()
    field.assign(clean)
    assert s.finite()
