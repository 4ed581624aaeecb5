"""Validation of the frozen problem descriptions (warpplate.problem): every invalid value is refused with a
ValueError naming the parameter and its allowed range; the SI constructors agree with each other.

These tests are pure Python (no warp), except the last one, which builds a Solver to check that an explicit
time step above the stability limit is refused.
"""

import math

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from warpplate.problem import Material, Numerics, Plate, PressureLoad, Problem

NAN, INF = float("nan"), float("inf")


def _refused(match_name: str, match_range: str, fn, *args, **kwargs):
    """fn(*args, **kwargs) raises ValueError whose message names the parameter and shows the allowed range."""
    with pytest.raises(ValueError) as info:
        fn(*args, **kwargs)
    msg = str(info.value)
    assert msg.startswith(f"{match_name} = "), msg
    assert "allowed" in msg and match_range in msg, msg
    return msg


# -- Material ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("nu", [-1.0, -1.5, 0.5, 0.6, NAN, INF, "0.3x", None])
def test_material_poisson_out_of_range(nu):
    """Poisson's ratio of an isotropic, positive-definite solid lies in (-1, 0.5), both ends excluded (nu = 0.5
    is incompressible: c1 infinite; nu = -1: zero bulk modulus). Non-numbers and non-finite values are refused."""
    _refused("poisson", "-1 < nu < 0.5", Material, poisson=nu)


@pytest.mark.parametrize("kw,name,rng", [
    (dict(c1=0.0), "c1", "c1 > 0"),
    (dict(c1=-1.0), "c1", "c1 > 0"),
    (dict(c1=NAN), "c1", "c1 > 0"),
    (dict(density=0.0), "density", "density > 0"),
    (dict(density=-2.0), "density", "density > 0"),
    (dict(density=INF), "density", "density > 0"),
])
def test_material_scales_out_of_range(kw, name, rng):
    """The SI reference speed and density must be positive and finite (they only convert SI quantities)."""
    _refused(name, rng, Material, poisson=0.25, **kw)


@pytest.mark.parametrize("args,name,rng", [
    ((0.0, 0.25, 7800.0), "young", "E > 0"),
    ((-2e11, 0.25, 7800.0), "young", "E > 0"),
    ((NAN, 0.25, 7800.0), "young", "E > 0"),
    ((2e11, 0.5, 7800.0), "poisson", "-1 < nu < 0.5"),
    ((2e11, -1.0, 7800.0), "poisson", "-1 < nu < 0.5"),
    ((2e11, 0.25, 0.0), "density", "rho > 0"),
    ((2e11, 0.25, -1.0), "density", "rho > 0"),
])
def test_from_young_refuses(args, name, rng):
    """E > 0, -1 < nu < 0.5, rho > 0 for from_young."""
    _refused(name, rng, Material.from_young, *args)


@pytest.mark.parametrize("args,name,rng", [
    ((1.0, 0.0), "mu", "mu > 0"),
    ((1.0, -1.0), "mu", "mu > 0"),
    ((-1.0, 1.5), "lam", "3 lambda + 2 mu > 0"),  # 3 lam + 2 mu = 0: nu = -1
    ((-2.0, 1.0), "lam", "3 lambda + 2 mu > 0"),
    ((NAN, 1.0), "lam", "3 lambda + 2 mu > 0"),
    ((1.0, 1.0, 0.0), "density", "rho > 0"),
])
def test_from_lame_refuses(args, name, rng):
    """mu > 0 and 3 lambda + 2 mu > 0 (positive bulk modulus, i.e. -1 < nu < 0.5), rho > 0 for from_lame."""
    _refused(name, rng, Material.from_lame, *args)


@pytest.mark.parametrize("args,name,rng", [
    ((0.0, 1.0), "c1", "c1 > 0"),
    ((-1.0, 0.5), "c1", "c1 > 0"),
    ((1.0, 0.0), "c2", "0 < c2 < c1*sqrt(3/4)"),
    ((1.0, math.sqrt(0.75)), "c2", "0 < c2 < c1*sqrt(3/4)"),  # nu = -1
    ((1.0, 1.0), "c2", "0 < c2 < c1*sqrt(3/4)"),
    ((1.0, 0.5, 0.0), "density", "density > 0"),
])
def test_from_speeds_refuses(args, name, rng):
    """0 < c2 < c1 sqrt(3/4) (nu = -1 at c2/c1 = sqrt(3/4), nu = 0.5 at c2 = 0); the density is still checked
    (by the Material constructor, which names it 'density')."""
    _refused(name, rng, Material.from_speeds, *args)


@pytest.mark.parametrize("k2", [0.0, -0.1, 0.75, 0.9, NAN])
def test_from_speed_ratio_refuses(k2):
    """(c2/c1)^2 in (0, 3/4) is the same range as -1 < nu < 0.5."""
    _refused("k2", "0 < (c2/c1)^2 < 3/4", Material.from_speed_ratio, k2)


def test_material_round_trips():
    """Steel-like SI constants: from_young, from_lame (with lambda, mu computed from E, nu by the textbook
    formulas), from_speeds (with c1, c2 = sqrt((lambda+2mu)/rho), sqrt(mu/rho)) and from_speed_ratio all describe
    the same material: Poisson's ratio, k2 = mu/(lambda+2mu) and c1 agree to rounding (1e-12 relative)."""
    E, nu, rho = 2.1e11, 0.29, 7850.0
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    c1, c2 = math.sqrt((lam + 2 * mu) / rho), math.sqrt(mu / rho)
    mats = [Material.from_young(E, nu, rho), Material.from_lame(lam, mu, rho), Material.from_speeds(c1, c2, rho),
            Material.from_speed_ratio((c2 / c1) ** 2)]
    for m in mats:
        assert m.poisson == pytest.approx(nu, rel=1e-12)
        assert m.k2 == pytest.approx(mu / (lam + 2 * mu), rel=1e-12)
        assert m.lam == pytest.approx(lam / (lam + 2 * mu), rel=1e-12)
        assert m.c2 == pytest.approx(c2 / c1, rel=1e-12)
    for m in mats[:3]:
        assert m.c1 == pytest.approx(c1, rel=1e-12)
        assert m.density == rho
    # and back: from_speed_ratio(k2) of a material gives the same Poisson's ratio
    for nu2 in (-0.9, -0.3, 0.0, 0.25, 0.45, 0.499):
        assert Material.from_speed_ratio(Material(poisson=nu2).k2).poisson == pytest.approx(nu2, rel=1e-12, abs=1e-15)


@settings(max_examples=200, deadline=None)
@given(E=st.floats(1e3, 1e13), nu=st.floats(-0.99, 0.499), rho=st.floats(1e-2, 1e5), scale=st.floats(1e-6, 1e6))
def test_k2_depends_only_on_poisson(E, nu, rho, scale):
    """SI scaling invariance: the nondimensional k2 = (c2/c1)^2 = (1 - 2 nu) / (2 (1 - nu)) depends only on nu:
    scaling E (stress unit) or rho (mass unit) by any factor changes c1 but not k2. Relative tolerance 1e-12
    (a few float64 roundings, the formula divides by 1 - nu >= 0.5 and 1 - 2nu >= 0.002)."""
    k2 = (1 - 2 * nu) / (2 * (1 - nu))
    a = Material.from_young(E, nu, rho)
    b = Material.from_young(E * scale, nu, rho)
    c = Material.from_young(E, nu, rho * scale)
    for m in (a, b, c):
        assert m.k2 == pytest.approx(k2, rel=1e-12)
        assert 0 < m.k2 < 0.75
    assert b.c1 == pytest.approx(a.c1 * math.sqrt(scale), rel=1e-12)
    assert c.c1 == pytest.approx(a.c1 / math.sqrt(scale), rel=1e-12)


# -- Plate, load ---------------------------------------------------------------------------------------------
@pytest.mark.parametrize("bottom", ["Clamped", "rigid", "", None, "half-space"])
def test_plate_unknown_bottom(bottom):
    """bottom is one of clamped | free | halfspace (case-sensitive)."""
    _refused("bottom", "clamped | free | halfspace", Plate, bottom=bottom)


@pytest.mark.parametrize("thickness", [0.0, -1.0, NAN, INF])
def test_plate_thickness(thickness):
    """H > 0 and finite."""
    _refused("thickness", "H > 0", Plate, thickness=thickness)


@pytest.mark.parametrize("kw,name,rng", [
    (dict(half_width=0.0), "half_width", "> 0"),
    (dict(rise_time=-1.0), "rise_time", "> 0"),
    (dict(amplitude=0.0), "amplitude", "nonzero"),
    (dict(amplitude=NAN), "amplitude", "nonzero"),
])
def test_pressure_load_refuses(kw, name, rng):
    """A load has a positive half-width and rise time and a nonzero finite amplitude."""
    _refused(name, rng, PressureLoad, **kw)


# -- Numerics ------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kw,name,rng", [
    (dict(cells_per_h=3), "cells_per_h", "an integer 4 ... 100000"),
    (dict(cells_per_h=0), "cells_per_h", "an integer 4 ... 100000"),
    (dict(cells_per_h=12.0), "cells_per_h", "an integer 4 ... 100000"),
    (dict(cells_per_h=12.5), "cells_per_h", "an integer 4 ... 100000"),
    (dict(cells_per_h="12"), "cells_per_h", "an integer 4 ... 100000"),
    (dict(cfl=0.0), "cfl", "0 < cfl <= 1"),
    (dict(cfl=-0.5), "cfl", "0 < cfl <= 1"),
    (dict(cfl=1.0000001), "cfl", "0 < cfl <= 1"),
    (dict(cfl=NAN), "cfl", "0 < cfl <= 1"),
    (dict(dt=0.0), "dt", "dt > 0"),
    (dict(dt=-1e-3), "dt", "dt > 0"),
    (dict(dt=INF), "dt", "dt > 0"),
    (dict(precision="float16"), "precision", "float32 | float64"),
    (dict(precision="double"), "precision", "float32 | float64"),
    (dict(device="gpu"), "device", "auto | cpu | cuda | cuda:N"),
    (dict(device="CPU"), "device", "auto | cpu | cuda | cuda:N"),
    (dict(boundary_tol=0.0), "boundary_tol", "0 < tol < 1e-2"),
    (dict(boundary_tol=0.1), "boundary_tol", "0 < tol < 1e-2"),
    (dict(boundary_max_sweeps=0), "boundary_max_sweeps", "an integer >= 1"),
    (dict(face_solve="thomas"), "face_solve", "direct | sweeps"),
    (dict(boundary_tol=1e-8), "boundary_tol", "only with face_solve = 'sweeps'"),
    (dict(boundary_max_sweeps=50, face_solve="direct"), "boundary_max_sweeps", "only with face_solve = 'sweeps'"),
])
def test_numerics_refuses(kw, name, rng):
    """cells_per_h an integer >= 4 (the scheme needs a few cells per thickness), 0 < cfl <= 1, dt > 0, a known
    precision and device, a known face solve, a sane Gauss-Seidel tolerance and sweep budget (for the sweeps
    only: the direct solve has neither)."""
    _refused(name, rng, Numerics, **kw)


def test_numerics_accepts_edges():
    """The closed ends of the allowed ranges are accepted: cells_per_h = 4, cfl = 1."""
    n = Numerics(cells_per_h=4, cfl=1.0, device="cpu")
    assert n.h == 0.25 and n.tolerance == 1e-12
    assert Numerics(precision="float32").tolerance == 1e-6


# -- Problem -------------------------------------------------------------------------------------------------
@pytest.mark.parametrize("kw,name,rng", [
    (dict(geometry="cylindrical"), "geometry", "plane | axisymmetric"),
    (dict(geometry="3d"), "geometry", "plane | axisymmetric"),
    (dict(t_end=0.0), "t_end", "0 < c1 t/H <= 1e4"),
    (dict(t_end=-1.0), "t_end", "0 < c1 t/H <= 1e4"),
    (dict(t_end=NAN), "t_end", "0 < c1 t/H <= 1e4"),
    (dict(observe=0.0), "observe", "0 < x/H <= 1e4"),
    (dict(observe=-0.5), "observe", "0 < x/H <= 1e4"),
    (dict(geometry="axisymmetric", symmetric=False), "symmetric", "True for axisymmetric geometry"),
    (dict(observe=0.5, load=PressureLoad(half_width=0.6)), "load.half_width", "<= observe (0.5)"),
])
def test_problem_refuses(kw, name, rng):
    """Known geometry, positive t_end and observe, mirror symmetry required for axisymmetric geometry (the axis is
    a mirror), and the loaded region inside the observed one."""
    _refused(name, rng, Problem, **kw)


def test_problem_accepts_plane_full_width():
    """symmetric=False is allowed in plane strain (full width -L .. L)."""
    p = Problem(geometry="plane", symmetric=False, load=PressureLoad(half_width=1.0), observe=1.0)
    assert p.source_extent == 1.0


# -- Solver-level refusal ------------------------------------------------------------------------------------
def test_solver_refuses_dt_above_limit():
    """An explicit Numerics(dt=...) above the scheme's stability limit is refused when the Solver is built, with a
    ValueError naming dt and giving the allowed range; a dt just below the limit is accepted and used as is."""
    import dataclasses

    from warpplate.grid import Grid
    from warpplate.solver import Solver

    base = Problem(plate=Plate(bottom="clamped"), geometry="plane", t_end=1.0, observe=1.0,
                   numerics=Numerics(cells_per_h=12, device="cpu"))
    grid = dataclasses.replace(Grid.for_problem(base), nx=25)
    limit = Solver(base, grid).dt_limit
    for dt in (1.01 * limit, 2.0 * limit, 10.0):
        bad = dataclasses.replace(base, numerics=dataclasses.replace(base.numerics, dt=dt))
        msg = _refused("dt", "allowed 0 < dt <=", Solver, bad, grid)
        assert f"{limit:.6g}" in msg
    ok = dataclasses.replace(base, numerics=dataclasses.replace(base.numerics, dt=0.999 * limit))
    s = Solver(ok, grid)
    assert s.dt == 0.999 * limit and s.n_steps == math.ceil(1.0 / (0.999 * limit) - 1e-9)


def test_material_scales_convert_si_once():
    """Material.scales(H): soda-lime glass (E 70 GPa, nu 0.22, rho 2500 kg/m^3) on a 4 mm plate: time unit
    H / c1, stress unit rho c1^2 = lambda + 2 mu."""
    import math

    from warpplate.problem import Material

    m = Material.from_young(70e9, 0.22, 2500.0)
    sc = m.scales(0.004)
    lam_2mu = 70e9 * (1 - 0.22) / ((1 + 0.22) * (1 - 2 * 0.22))
    assert sc.stress == pytest.approx(lam_2mu, rel=1e-12)
    assert sc.time == pytest.approx(0.004 / math.sqrt(lam_2mu / 2500.0), rel=1e-12)
    with pytest.raises(ValueError, match="thickness"):
        m.scales(-1.0)


def test_face_solve_auto_picks_the_measured_faster_one():
    """``face_solve = 'auto'`` (the default): the sweeps for float32 on a CUDA device where the faces' nodes
    outgrow the one block's solve in registers two equations a thread (``held_equations`` with FACE_BLOCK
    threads, which takes four where two do not fit), below DIRECT_FROM_FLOAT32 grid points, where they were
    faster on an H100 (docs/performance.md),
    else the direct solve; an explicit
    choice is kept; the sweeps' controls are refused unless the sweeps are asked for by name."""
    from warpplate.problem import Numerics
    from warpplate.solver import DIRECT_FROM_FLOAT32, FACE_BLOCK, face_solve_for, held_equations

    assert Numerics().face_solve == "auto"
    for faces in (1, 2):
        fits = 4 * FACE_BLOCK // faces  # the widest faces of four equations a thread
        assert held_equations(faces, fits, FACE_BLOCK) == 4 and held_equations(faces, fits + 1, FACE_BLOCK) == 0
        assert held_equations(faces, fits // 2, FACE_BLOCK) == 2 and held_equations(faces, fits // 2 + 1,
                                                                                    FACE_BLOCK) == 4
        assert held_equations(faces, FACE_BLOCK // faces, FACE_BLOCK) == 1
        pairs = fits // 2  # the widest faces of two equations a thread
        for m in (pairs + 1, fits, fits + 1):
            assert face_solve_for("auto", True, "float32", faces, m) == "sweeps"
        big = DIRECT_FROM_FLOAT32  # (from there direct: the chain at the higher priority beside the interior)
        assert face_solve_for("auto", True, "float32", faces, fits + 1, big - 1) == "sweeps"
        assert face_solve_for("auto", True, "float32", faces, fits + 1, big) == "direct"
        assert face_solve_for("auto", True, "float32", faces, pairs) == "direct"
        assert face_solve_for("auto", True, "float64", faces, 10 * fits) == "direct"
        for m in (fits, 10 * fits):
            assert face_solve_for("auto", False, "float32", faces, m) == "direct"
            assert face_solve_for("auto", False, "float64", faces, m) == "direct"
        assert face_solve_for("direct", True, "float32", faces, 10 * fits) == "direct"
    assert held_equations(2, 3, 4) == 2 and held_equations(2, 5, 4) == 4  # (odd m: ceil(m / k) threads a face)
    assert held_equations(2, 8, 4) == 4 and held_equations(2, 9, 4) == 0
    assert held_equations(2, 4, 4, 2) == 2 and held_equations(2, 5, 4, 2) == 0  # (at most two a thread)
    assert held_equations(1, 2, 1) == 0  # (one thread: never)
    assert face_solve_for("sweeps", False, "float64", 1, 10) == "sweeps"
    with pytest.raises(ValueError, match="boundary_tol"):
        Numerics(boundary_tol=1e-8)
    assert Numerics(face_solve="sweeps", boundary_tol=1e-8).tolerance == 1e-8
    from warpplate.scenes import lamb_problem
    from warpplate.solver import Solver

    s = Solver(lamb_problem(cells_per_h=8, t_end=0.2, device="cpu", precision="float32"))
    assert s.face_solve == "direct" and s.direct
