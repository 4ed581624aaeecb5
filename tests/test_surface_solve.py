"""The surface solve against the discretised surface conditions themselves, evaluated by the general force
(``nodal_force``, the kernel that the banded solve replaces during the sweeps):

* the banded form is the force: for any field, F at the face nodes = body + band . (face values), where body
  is computed from another field with the same interior (F is linear and reaches one node along the face);
* after ``solve_surfaces`` the face nodes satisfy F_s + f_s = 0 (prescribed traction on the top, free bottom)
  and, where the top displacement is prescribed, w_s equals it and the shear condition holds;
on plane strain and axisymmetric grids, clamped and free bottoms, half (mirror) and full-width grids.
"""

import dataclasses

import numpy as np
import pytest

from warpplate.kernels.surfaces import DISPLACEMENT
from warpplate.scenes import lamb_problem
from warpplate.solver import Solver

CASES = [(g, b, sym) for g in ("plane", "axisymmetric") for b in ("clamped", "free") for sym in (True, False)
         if sym or g == "plane"]


def make_solver(geometry, bottom, symmetric, face_solve="direct", cells=8):
    p = lamb_problem(geometry, cells_per_h=cells, t_end=0.5, observe=1.0, device="cpu")
    p = dataclasses.replace(p, plate=dataclasses.replace(p.plate, bottom=bottom), symmetric=symmetric,
                            numerics=dataclasses.replace(p.numerics, face_solve=face_solve))
    return Solver(p)


def random_field(s, seed):
    rng = np.random.default_rng(seed)
    u = rng.standard_normal(s.grid.shape)
    w = rng.standard_normal(s.grid.shape)
    fixed = s.fixed_mask()
    u[fixed] = w[fixed] = 0.0
    if s.grid.mirror:
        u[:, 0] = 0.0
    return u, w


def to_device(s, a):
    return s._wp.array(a.astype(s.np_dtype), dtype=s.dtype, device=s.device)


def moving_faces(s):
    rows = [0, s.grid.ny - 1][: s.free_faces]
    swept = np.ones((s.free_faces, s.grid.nx), dtype=bool)
    swept[:, -1] = False
    if not s.grid.mirror:
        swept[:, 0] = False
    return rows, swept


@pytest.mark.parametrize("geometry,bottom,symmetric", CASES)
def test_banded_force_is_the_force(geometry, bottom, symmetric):
    s = make_solver(geometry, bottom, symmetric)
    wp = s._wp
    rows, swept = moving_faces(s)
    u0, w0 = random_field(s, 1)
    u1, w1 = u0.copy(), w0.copy()
    du, dw = random_field(s, 2)
    u1[rows] = du[rows]  # new face values, same body
    w1[rows] = dw[rows]
    a0, b0, a1, b1 = (to_device(s, x) for x in (u0, w0, u1, w1))
    wp.launch(s._k_surf.face_body_force, dim=(s.free_faces, s.grid.nx), device=s.device,
              inputs=[a0, b0, s._stencil, s._flags[1], s._body, s._ctl, s._slot])
    body = s._body.numpy()
    band = s._band.numpy()
    fu, fw = s.face_force(a1, b1)
    nx = s.grid.nx
    for side, j in enumerate(rows):
        for out, f in ((0, fu), (1, fw)):
            pred = body[side, :, out].copy()
            for d in range(-1, 2):
                t = np.arange(nx) + d
                ok = (t >= 0) & (t < nx)
                pred[ok] += band[side, ok, 6 * out + d + 1] * u1[j, t[ok]]
                pred[ok] += band[side, ok, 6 * out + 3 + d + 1] * w1[j, t[ok]]
            m = swept[side] if out == 1 else swept[side] & (np.arange(nx) > 0 if s.grid.mirror else True)
            scale = np.abs(f[side][m]).max()
            assert scale > 1.0
            assert np.abs(pred[m] - f[side][m]).max() <= 1e-12 * scale


def solve_random_faces(s, threads=None):
    """The surface solve of s on a random field, with a random compressive stress on the top and a prescribed
    displacement 0.3 over its first quarter (``threads``: the one-block kernel's threads, cooperative on the
    CPU); returns the field before and after, the top condition and the sweeps."""
    import warp as wp

    nx = s.grid.nx
    u, w = random_field(s, 3)
    rng = np.random.default_rng(4)
    sigma = -rng.uniform(0.0, 1.0, nx)  # prescribed normal stress on the top (compressive)
    mode = np.zeros(nx, dtype=np.int32)
    mode[: nx // 4] = int(DISPLACEMENT)  # and a prescribed displacement over the first quarter
    value = np.where(mode == int(DISPLACEMENT), 0.3, sigma)
    s.top_mode.assign(mode)
    s.top_value.assign(value.astype(s.np_dtype))
    a, b = to_device(s, u), to_device(s, w)
    old = wp.config.enable_cpu_blocks
    try:
        if threads is not None:
            wp.config.enable_cpu_blocks = threads > 1
            s._face_threads = threads
        sweeps = s.solve_surfaces(a, b)
    finally:
        wp.config.enable_cpu_blocks = old
    return (u, w), (a, b), (mode, value), sweeps


def assert_surface_conditions(s, before, after, top, tol):
    """F_s + f_s = 0 at the moving face nodes after the solve, by the general force (not the band), to ``tol``
    of the forces' scale; the prescribed w exactly; and the random field's faces far from it before."""
    (u, w), (a, b), (mode, value) = before, after, top
    rows, swept = moving_faces(s)
    nx = s.grid.nx
    fu, fw = s.face_force(a, b)
    wn = b.numpy()
    area = s.lateral_measure()
    scale = max(np.abs(fu).max(), np.abs(fw).max(), np.abs(value * area).max())
    # the interior forces of the random field are O(1 / h^2); the solve must cancel them at the faces
    top_u = swept[0] & ((np.arange(nx) > 0) if s.grid.mirror else True)
    assert np.abs(fu[0][top_u]).max() <= tol * scale
    trac = swept[0] & (mode == 0)
    assert np.abs(fw[0][trac] + (-value * area)[trac]).max() <= tol * scale
    pressed = swept[0] & (mode == int(DISPLACEMENT))
    assert pressed.sum() >= 2 and np.all(wn[0][pressed] == s.np_dtype(0.3))
    if s.free_faces == 2:
        bot_u = swept[1] & ((np.arange(nx) > 0) if s.grid.mirror else True)
        assert max(np.abs(fu[1][bot_u]).max(), np.abs(fw[1][swept[1]]).max()) <= tol * scale
    # the fixed nodes untouched
    fixed = ~swept
    for side, j in enumerate(rows):
        assert np.all(a.numpy()[j][fixed[side]] == u[j][fixed[side]])
        assert np.all(wn[j][fixed[side]] == w[j][fixed[side]])
    # the random body forces are far from satisfying the conditions before the solve (the check can fail)
    fu0, fw0 = s.face_force(to_device(s, u), to_device(s, w))
    assert np.abs(fw0[0][trac]).max() > 1e-3 * scale


@pytest.mark.parametrize("geometry,bottom,symmetric", CASES)
def test_sweeps_satisfy_the_surface_conditions(geometry, bottom, symmetric):
    s = make_solver(geometry, bottom, symmetric, face_solve="sweeps")
    before, after, top, sweeps = solve_random_faces(s)
    assert sweeps > 2
    assert_surface_conditions(s, before, after, top, 1e-9)


@pytest.mark.parametrize("threads", [1, 4, 64])
@pytest.mark.parametrize("geometry,bottom,symmetric", CASES)
def test_direct_solve_satisfies_the_surface_conditions(geometry, bottom, symmetric, threads):
    """The block-tridiagonal cyclic reduction solves the face conditions to rounding (1e-13 of the forces'
    scale; the sweeps stop at their 1e-12 tolerance), on any block: one thread reduces all the way (cyclic
    reduction), 4 threads reduce until 4 equations remain and then all of them at once (parallel cyclic
    reduction), 64 threads the latter from the start on faces of 22 moving nodes and after one level of cyclic
    reduction on two faces of 44 (16 cells/H)."""
    s = make_solver(geometry, bottom, symmetric, cells=16)
    before, after, top, sweeps = solve_random_faces(s, threads)
    assert sweeps == 0
    assert_surface_conditions(s, before, after, top, 1e-13)


@pytest.mark.parametrize("precision,cells", [("float64", 16), ("float64", 15), ("float64", 14), ("float32", 16)])
def test_held_faces_solve_as_the_general_kernel(precision, cells, monkeypatch):
    """Faces whose equations fit the block's threads, one, two or four a thread, get kernels of their own
    (``Solver.held`` = 1, 2 or 4: each thread sets its equations in registers, no ``system``). ``held`` says which
    exactly, up to four times the block's threads (a free plate's two faces of m moving nodes need 2 ceil(m / k)
    threads for k a thread); with one equation a thread (2 m threads) the general kernel on the same faces (its
    equations through ``system``, in the field's precision) gives the same solution, float64 bit for bit; with
    two or four a thread (one or two levels of cyclic reduction first: each odd node eliminated from its even
    neighbours' equations, then with four the nodes 4l + 2 from the nodes 4l) the surface conditions hold as
    tightly, prescribed values exactly, and the solution is the general kernel's (2 m threads) to rounding; and
    the held kernel given faces that do not fit reports a failed solve instead of a wrong one (on one of the
    grids)."""
    from warpplate.solver import BoundaryNotConverged

    def solver():
        p = lamb_problem("axisymmetric", cells_per_h=cells, t_end=0.5, observe=1.0, device="cpu",
                         precision=precision)
        return Solver(dataclasses.replace(p, plate=dataclasses.replace(p.plate, bottom="free")))

    s = solver()
    m = min(s._box[1], s.grid.nx - 1)
    odd = 1 if precision == "float32" else cells % 2  # (a float32 mirror grid has an even nx, Grid.for_problem)
    assert s.free_faces == 2 and m > 8 and m % 2 == odd  # (odd m: a face's last thread has no odd node)
    need = {k: 2 * -(-m // k) for k in (1, 2, 4)}  # threads for k equations a thread: k nodes of each face
    for threads, per_thread in ((1, 0), (need[4] - 1, 0), (need[4], 4), (need[2] - 1, 4), (need[2], 2),
                                (need[1] - 1, 2), (need[1], 1), (256, 1)):
        s._face_threads = threads
        assert s.held() == per_thread
    general = None  # the general kernel's solution (2 m threads), which each held kernel must give
    for threads, per_thread in ((need[1], 0), (need[1], 1), (need[2], 2), (need[4], 4)):
        s = solver()
        monkeypatch.setattr(Solver, "held", lambda self, tail=None, h=per_thread: h)
        before, after, top, sweeps = solve_random_faces(s, threads=threads)
        if precision == "float64":  # (float32: a prescribed value comes out within an ulp, not exactly)
            assert_surface_conditions(s, before, after, top, 1e-13)
        x = [a.numpy() for a in after]
        if general is None:
            general = x
            continue
        for a, b in zip(x, general):
            if precision == "float64" and per_thread == 1:
                np.testing.assert_array_equal(a, b)
            elif precision == "float64":
                np.testing.assert_allclose(a, b, rtol=0, atol=1e-12 * np.abs(b).max())
            else:
                np.testing.assert_allclose(a, b, rtol=0, atol=1e-5 * np.abs(b).max())
    # (on one grid: each block size is a kernel build on the CPU)
    short = ((need[1] - 1, 1), (need[2] - 1, 2), (need[4] - 1, 4)) if (precision, cells) == ("float64", 16) else ()
    for threads, per_thread in short:
        s = solver()
        monkeypatch.setattr(Solver, "held", lambda self, tail=None, h=per_thread: h)
        with pytest.raises(BoundaryNotConverged):
            solve_random_faces(s, threads=threads)


def solvers_with_face_threads(problem, counts=(1, 64)):
    """Solvers of ``problem`` whose one-block kernels run with each of ``counts`` threads per block, the CPU
    running several as cooperative fibers (``wp.config.enable_cpu_blocks``, on while each is used)."""
    import warp as wp

    old = wp.config.enable_cpu_blocks
    try:
        for threads in counts:
            wp.config.enable_cpu_blocks = threads > 1
            s = Solver(problem)
            s._face_threads = threads
            yield s
    finally:
        wp.config.enable_cpu_blocks = old


@pytest.mark.parametrize("case,bottom", [("sphere", "free"), ("wedge", "clamped"), ("cone", "halfspace")])
def test_one_block_kernels_agree_across_block_sizes(case, bottom):
    """The one-block kernels (solve_faces, search_contact) share the face nodes among the threads of a block and
    order them with block reductions. Warp's CPU backend can run a block of 64 threads as cooperative fibers
    (``wp.config.enable_cpu_blocks``): a missing barrier there lets a thread read what another has not written
    yet. The contact search with 64 threads gives the one-thread result: the same trials and sweeps at every
    step, the force to rounding (the reductions add in another order)."""
    from warpplate.scenes import paper_case, run_contact

    problem = paper_case(case, bottom, cells_per_h=12, t_end=2.5, device="cpu")
    one, many = (run_contact(problem, solver=s)[0] for s in solvers_with_face_threads(problem))
    assert len(one.force) == len(many.force) > 30
    np.testing.assert_array_equal(one.trials, many.trials)
    np.testing.assert_array_equal(one.sweeps, many.sweeps)
    np.testing.assert_array_equal(one.contact_radius, many.contact_radius)
    np.testing.assert_array_equal(one.released, many.released)
    scale = np.abs(one.force).max()
    assert scale > 0 and np.abs(one.force - many.force).max() <= 1e-13 * scale


@pytest.mark.parametrize("geometry,bottom", [("axisymmetric", "free"), ("plane", "clamped")])
@pytest.mark.parametrize("face_solve", ["sweeps", "direct"])
def test_one_block_face_solve_agrees_across_block_sizes(geometry, bottom, face_solve):
    """The same for solve_faces under a pressure load (both faces solved on the free plate): 64 cooperative
    threads give the one-thread displacement to rounding and the same sweeps at every step (the direct solve:
    none)."""
    p = lamb_problem(geometry, cells_per_h=12, t_end=1.5, observe=1.0, device="cpu")
    p = dataclasses.replace(p, plate=dataclasses.replace(p.plate, bottom=bottom),
                            numerics=dataclasses.replace(p.numerics, face_solve=face_solve))
    out = []
    for s in solvers_with_face_threads(p):
        for _ in range(s.n_steps):
            s.step()
        out.append((s.displacement(), list(s.sweeps)))
    ((u1, w1), sw1), ((u2, w2), sw2) = out
    assert sw1 == sw2 and (sum(sw1) > 100 if face_solve == "sweeps" else sum(sw1) == 0)
    scale = np.abs(w1).max()
    assert scale > 0 and max(np.abs(u1 - u2).max(), np.abs(w1 - w2).max()) <= 1e-13 * scale


@pytest.mark.parametrize("case,bottom", [("sphere", "free"), ("wedge", "clamped")])
def test_face_body_in_block_equals_its_own_launch(case, bottom, monkeypatch):
    """Narrow faces get their body force inside the solve's block, wide ones from a launch of face_body_force
    before it: the same formula, so a contact run (both faces swept with a free bottom) is the same bit for bit
    either way."""
    import warpplate.solver as solver_module
    from warpplate.scenes import paper_case, run_contact

    problem = paper_case(case, bottom, cells_per_h=8, t_end=2.0, device="cpu")
    runs = []
    for limit in (solver_module.FACE_BODY_IN_BLOCK, 0):
        monkeypatch.setattr(solver_module, "FACE_BODY_IN_BLOCK", limit)
        s = Solver(problem)
        assert s._body_here() == (limit > 0)
        runs.append(run_contact(problem, solver=s)[0])
    assert np.abs(runs[0].force).max() > 0
    np.testing.assert_array_equal(runs[0].force, runs[1].force)
    np.testing.assert_array_equal(runs[0].sweeps, runs[1].sweeps)
    np.testing.assert_array_equal(runs[0].contact_radius, runs[1].contact_radius)


@pytest.mark.parametrize("case,bottom", [("sphere", "free"), ("wedge", "clamped"), ("cone", "halfspace")])
def test_direct_solve_and_sweeps_give_the_same_contact(case, bottom):
    """The two face solves are two solvers of the same equations: a contact run with each has the same contact
    history (trials, radius, releases) at every step and the same force to the sweeps' tolerance (1e-12 of the
    face displacement; measured 2.4e-13, 5.5e-13, 6.4e-13 of max |F|)."""
    from warpplate.scenes import paper_case, run_contact

    problem = paper_case(case, bottom, cells_per_h=12, t_end=2.5, device="cpu")
    runs = {}
    for face_solve in ("sweeps", "direct"):
        p = dataclasses.replace(problem, numerics=dataclasses.replace(problem.numerics, face_solve=face_solve))
        runs[face_solve] = run_contact(p)[0]
    sw, di = runs["sweeps"], runs["direct"]
    assert len(sw.force) == len(di.force) > 30 and sw.sweeps.sum() > 0 and di.sweeps.sum() == 0
    np.testing.assert_array_equal(sw.trials, di.trials)
    np.testing.assert_array_equal(sw.contact_radius, di.contact_radius)
    np.testing.assert_array_equal(sw.released, di.released)
    scale = np.abs(sw.force).max()
    print(f"{case}: max |dF| / max |F| = {np.abs(sw.force - di.force).max() / scale:.2e}")
    assert scale > 0 and np.abs(sw.force - di.force).max() <= 1e-10 * scale


@pytest.mark.parametrize("geometry,bottom,symmetric", CASES)
def test_face_system_is_symmetric_positive_definite(geometry, bottom, symmetric):
    """The direct solve eliminates without pivoting because the face system on the moving components is the
    energy's Hessian: -band, assembled over a face's moving (u, w), is symmetric (measured <= 8e-18 relative)
    and positive definite (smallest eigenvalue 0.16 .. 0.36 at 8 cells/H)."""
    s = make_solver(geometry, bottom, symmetric)
    _, swept = moving_faces(s)
    for side in range(s.free_faces):
        k = s.face_matrix(side)
        moving = np.repeat(swept[side], 2)
        moving[0] = False  # u of node 0: prescribed (the axis / mirror) or fixed (a full-width grid's edge)
        k = k[np.ix_(moving, moving)]
        asym = np.abs(k - k.T).max() / np.abs(k).max()
        low = np.linalg.eigvalsh(0.5 * (k + k.T)).min()
        print(f"{geometry} {bottom} side {side}: asymmetry {asym:.1e}, smallest eigenvalue {low:.3f}")
        assert asym <= 1e-14 and low > 0.1


@pytest.mark.parametrize("contact", [False, True])
def test_direct_solve_reports_a_value_that_is_not_finite(contact):
    """A field that is not finite (the scheme blew up) makes the direct solve's values not finite (a NaN in one
    equation reaches every unknown through the reduction, so every thread flags it): the block's reduction
    hands the flag to the step (``solve_faces``, or with the trial's reaction in ``search_contact``), and the
    host raises BoundaryNotConverged naming the step, with one thread and with 64."""
    from warpplate.scenes import paper_case
    from warpplate.solver import BoundaryNotConverged

    if contact:
        problem = paper_case("sphere", "free", cells_per_h=12, t_end=2.0, device="cpu")
    else:
        problem = lamb_problem("axisymmetric", cells_per_h=12, t_end=2.0, observe=1.0, device="cpu")
        problem = dataclasses.replace(problem, plate=dataclasses.replace(problem.plate, bottom="free"))
    for s in solvers_with_face_threads(problem):
        s.use_active_region = False
        for _ in range(3):
            s.step()
        u = s.state.u.numpy()
        u[1, s.grid.nx // 2 + 1] = np.nan  # next to the top face, at a node of thread 1 + nx // 2 (mod 64)
        s.state.u.assign(u)
        with pytest.raises(BoundaryNotConverged, match="not finite at step 4"):
            for _ in range(3):
                s.step()
        assert s.stopped
