"""Property-based tests (hypothesis) of the public API: (a) scene validation, (b) mirror symmetry of full-width
plane strain under random symmetric surface loads, (c) invariance of the nondimensional answer under the SI
units a scene is given in. Few examples and tiny grids (CPU, float64): the file runs in ~25 s on 2 shared cores.
"""

import dataclasses
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from warpplate.problem import (BOTTOMS, GEOMETRIES, Drive, Indenter, Material, Numerics, Plate, PressureLoad,
                               Problem, Scales)
from warpplate.scenes import lamb_problem, paper_case, run_contact

FEW = settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
RUNS = settings(max_examples=5, deadline=None, suppress_health_check=[HealthCheck.too_slow])

finite = st.floats(allow_nan=False, allow_infinity=False)
not_finite = st.sampled_from([float("nan"), float("inf"), float("-inf")])


def refused(name, fn, *args, **kwargs):
    """fn(...) raises ValueError whose message names the parameter first: "name = value is out of range: allowed
    ..."."""
    with pytest.raises(ValueError) as info:
        fn(*args, **kwargs)
    msg = str(info.value)
    assert msg.startswith(f"{name} = "), msg
    assert "allowed" in msg, msg
    return msg


# ---------------------------------------------------------------------------------------------------------------
# (a) scene validation
# ---------------------------------------------------------------------------------------------------------------
# (constructor of a valid object with one parameter replaced, parameter name, out-of-range values)
OUT_OF_RANGE = {
    "poisson": (lambda v: Material(poisson=v), finite.filter(lambda x: x <= -1.0 or x >= 0.5) | not_finite),
    "young": (lambda v: Material.from_young(v, 0.25, 7800.0), st.floats(max_value=0.0) | not_finite),
    "density": (lambda v: Material.from_young(2e11, 0.25, v), st.floats(max_value=0.0) | not_finite),
    "c1": (lambda v: Material(poisson=0.25, c1=v), st.floats(max_value=0.0) | not_finite),
    "mu": (lambda v: Material.from_lame(1e9, v, 1000.0), st.floats(max_value=0.0) | not_finite),
    "k2": (lambda v: Material.from_speed_ratio(v), finite.filter(lambda x: x <= 0 or x >= 0.75)),
    "thickness": (lambda v: Plate(thickness=v), st.floats(max_value=0.0) | not_finite),
    "bottom": (lambda v: Plate(bottom=v), st.text(max_size=12).filter(lambda s: s not in BOTTOMS)),
    "t_end": (lambda v: Problem(t_end=v), st.floats(max_value=0.0) | st.floats(min_value=1.0001e4) | not_finite),
    "observe": (lambda v: Problem(observe=v), st.floats(max_value=0.0) | not_finite),
    "geometry": (lambda v: Problem(geometry=v), st.text(max_size=12).filter(lambda s: s not in GEOMETRIES)),
    "cells_per_h": (lambda v: Numerics(cells_per_h=v), st.integers(max_value=3) | st.integers(min_value=100001)
                    | st.floats(4.0, 100.0)),
    "cfl": (lambda v: Numerics(cfl=v), st.floats(max_value=0.0) | st.floats(min_value=1.0, exclude_min=True)
            | not_finite),
    "dt": (lambda v: Numerics(dt=v), st.floats(max_value=0.0) | not_finite),
    "boundary_tol": (lambda v: Numerics(face_solve="sweeps", boundary_tol=v),
                     st.floats(max_value=0.0) | st.floats(min_value=1e-2)),
    "boundary_max_sweeps": (lambda v: Numerics(face_solve="sweeps", boundary_max_sweeps=v), st.integers(max_value=0)),
    "face_solve": (lambda v: Numerics(face_solve=v), st.text().filter(lambda s: s not in ("direct", "sweeps"))),
    "mass": (lambda v: Drive(mass=v), st.floats(max_value=0.0) | not_finite),
    "velocity": (lambda v: Drive(velocity=v), st.floats(max_value=0.0) | st.floats(min_value=1.0) | not_finite),
    "tan_theta": (lambda v: Indenter("cone", tan_theta=v), st.floats(max_value=0.0) | st.floats(min_value=10.0,
                                                                                                exclude_min=True)),
    "radius": (lambda v: Indenter("sphere", radius=v), st.floats(max_value=0.0) | st.floats(min_value=1e6,
                                                                                            exclude_min=True)),
    "half_width": (lambda v: PressureLoad(half_width=v), st.floats(max_value=0.0) | not_finite),
    "rise_time": (lambda v: PressureLoad(rise_time=v), st.floats(max_value=0.0) | not_finite),
    "amplitude": (lambda v: PressureLoad(amplitude=v), st.just(0.0) | not_finite),
}


@pytest.mark.parametrize("name", sorted(OUT_OF_RANGE))
def test_out_of_range_is_refused_naming_the_parameter(name):
    """Every out-of-range value drawn for the parameter (including NaN / inf where a float is asked for, and
    non-integers for cells_per_h) raises ValueError "name = value is out of range: allowed ..."."""
    build, values = OUT_OF_RANGE[name]

    @FEW
    @given(values)
    def check(v):
        refused(name, build, v)

    check()


@FEW
@given(case=st.sampled_from(["wedge", "cone", "sphere"]), bottom=st.sampled_from(BOTTOMS),
       cells=st.integers(max_value=3) | st.integers(min_value=100001), t_end=st.floats(max_value=0.0))
def test_scenes_refuse_naming_the_parameter(case, bottom, cells, t_end):
    """The named scenes pass their arguments through the same validation: a bad cells_per_h, t_end, poisson or
    case raises ValueError naming it."""
    refused("cells_per_h", paper_case, case, bottom, cells_per_h=cells)
    refused("t_end", paper_case, case, bottom, t_end=t_end)
    refused("cells_per_h", lamb_problem, "plane", cells_per_h=cells)
    refused("t_end", lamb_problem, "axisymmetric", t_end=t_end)
    refused("case", paper_case, case + "x", bottom)


@FEW
@given(nu=finite.filter(lambda x: x <= -1.0 or x >= 0.5), geometry=st.sampled_from(GEOMETRIES))
def test_lamb_scene_refuses_poisson(nu, geometry):
    refused("poisson", lamb_problem, geometry, poisson=nu)


@st.composite
def valid_problems(draw):
    """A random in-range Problem: a pressure load or an indenter with a drive, any bottom and geometry."""
    geometry = draw(st.sampled_from(GEOMETRIES))
    material = draw(st.one_of(
        st.builds(Material, poisson=st.floats(-0.999, 0.499)),
        st.builds(Material.from_young, st.floats(1e3, 1e13), st.floats(-0.99, 0.499), st.floats(1e-2, 1e5))))
    plate = Plate(bottom=draw(st.sampled_from(BOTTOMS)), thickness=draw(st.floats(1e-6, 1e3)))
    sweeps = draw(st.none() | st.fixed_dictionaries(dict(
        face_solve=st.just("sweeps"), boundary_tol=st.none() | st.floats(1e-15, 9e-3),
        boundary_max_sweeps=st.none() | st.integers(1, 10**6))))
    numerics = Numerics(cells_per_h=draw(st.integers(4, 100000)), cfl=draw(st.floats(1e-6, 1.0)), device="cpu",
                        **(sweeps or {}))
    t_end, observe = draw(st.floats(1e-6, 1e4)), draw(st.floats(1e-3, 1e4))
    common = dict(material=material, plate=plate, geometry=geometry, t_end=t_end, observe=observe,
                  numerics=numerics)
    if draw(st.booleans()):
        load = PressureLoad(half_width=draw(st.floats(1e-6, 1.0)) * observe, rise_time=draw(st.floats(1e-6, 1e3)),
                            amplitude=draw(st.floats(1e-9, 1e3)) * draw(st.sampled_from([-1.0, 1.0])))
        return Problem(load=load, symmetric=geometry == "axisymmetric" or draw(st.booleans()), **common)
    shape = draw(st.sampled_from(["sphere", "paraboloid", "flat", "wedge" if geometry == "plane" else "cone"]))
    indenter = Indenter(shape, tan_theta=draw(st.floats(1e-6, 10.0)), radius=draw(st.floats(1e-6, 1e6)))
    drive = Drive(velocity=draw(st.floats(1e-6, 0.999)), mass=draw(st.none() | st.floats(1e-9, 1e9)))
    return Problem(indenter=indenter, drive=drive, **common)


@FEW
@given(valid_problems())
def test_in_range_scenes_construct(problem):
    """In-range values construct (no exception) and are kept as given; the Problem is frozen."""
    assert 0 < problem.t_end <= 1e4 and problem.numerics.cells_per_h >= 4
    assert -1.0 < problem.material.poisson < 0.5 and 0 < problem.material.k2 < 0.75
    assert problem.source_extent <= problem.observe
    with pytest.raises(dataclasses.FrozenInstanceError):
        problem.t_end = 1.0


@FEW
@given(case=st.sampled_from(["wedge", "cone", "sphere"]), bottom=st.sampled_from(BOTTOMS),
       cells=st.integers(4, 1000), t_end=st.floats(1e-3, 1e3), exact=st.booleans())
def test_paper_cases_construct(case, bottom, cells, t_end, exact):
    p = paper_case(case, bottom, cells_per_h=cells, t_end=t_end, exact_sphere=exact, device="cpu")
    assert p.plate.bottom == bottom and p.numerics.cells_per_h == cells and p.t_end == t_end
    assert p.observe >= 0.5


# ---------------------------------------------------------------------------------------------------------------
# (b) mirror symmetry of the full width
# ---------------------------------------------------------------------------------------------------------------
@RUNS
@given(seed=st.integers(0, 2**32 - 1), bottom=st.sampled_from(BOTTOMS), nu=st.floats(0.05, 0.4),
       kind=st.sampled_from(["PressureLoad", "random profile"]))
def test_full_width_plane_strain_stays_mirror_symmetric(seed, bottom, nu, kind):
    """Plane strain on the full width -L..L (Problem(symmetric=False), 6 cells/H, t_end = 1.2, ~12 steps) under a
    random symmetric surface load: either a PressureLoad with random half-width, rise and amplitude, or no load
    and a random node-wise profile, mirrored (v_i = v_{nx-1-i}), written into Solver.top_value before every
    step times a random ramp, with the top nodes in a random symmetric pattern of prescribed traction and
    prescribed normal displacement (Solver.top_mode: 0 traction, 1 displacement, as the contact uses them).
    u stays odd and w even in x to 1e-13 of max |w| at every step (test_symmetry measured 2.3e-16 for Lamb's
    scene: the red-black colours map onto themselves under i -> nx-1-i)."""
    from warpplate.solver import Solver

    rng = np.random.default_rng(seed)
    load = None
    if kind == "PressureLoad":
        load = PressureLoad(half_width=float(rng.uniform(0.1, 0.5)), rise_time=float(rng.uniform(0.1, 1.0)),
                            amplitude=float(rng.uniform(1e-4, 1e-2)))
    p = Problem(material=Material(poisson=nu), plate=Plate(bottom=bottom), geometry="plane", t_end=1.2,
                observe=0.5, load=load, symmetric=False, numerics=Numerics(cells_per_h=6, device="cpu"))
    s = Solver(p)
    g = s.grid
    assert not g.mirror and g.nx % 2 == 1 and np.allclose(g.x, -g.x[::-1], atol=1e-12)
    if load is None:
        half = rng.standard_normal(g.nx // 2 + 1)
        profile = np.concatenate([half, half[-2::-1]]) * 1e-3
        mode = rng.integers(0, 2, g.nx // 2 + 1)
        mode = np.concatenate([mode, mode[-2::-1]]).astype(np.int32)
        s.top_mode.assign(mode)
        omega, phase = rng.uniform(1.0, 6.0), rng.uniform(0.0, math.pi)
    worst = wmax = 0.0
    for _ in range(s.n_steps):
        if load is None:
            t_new = (s.state.step + 1) * s.dt
            s.top_value.assign((profile * math.sin(omega * t_new + phase) * min(1.0, t_new)).astype(s.np_dtype))
        s.step()
        u, w = s.displacement()
        wmax = max(wmax, np.abs(w).max())
        worst = max(worst, np.abs(u + u[:, ::-1]).max(), np.abs(w - w[:, ::-1]).max())
    print(f"{kind} {bottom} nu={nu:.3f}: {g.nx} x {g.ny}, {s.n_steps} steps, asymmetry {worst / wmax:.1e}")
    assert wmax > 0 and np.isfinite(wmax)
    assert worst <= 1e-13 * wmax, f"asymmetry {worst / wmax:.2e}"


# ---------------------------------------------------------------------------------------------------------------
# (c) SI units
# ---------------------------------------------------------------------------------------------------------------
# The reference scene, nondimensional: the paper's sphere (paraboloid R0 = 5 H, m = R0^3 rho H^3, V = 0.05 c1,
# nu = 1/4) on a clamped plate, 6 cells/H, to c1 t/H = 2 (~20 steps, the contact grows to ~1 H).
REF_CELLS, REF_T = 6, 2.0
_REF = {}


def reference_sphere():
    if "run" not in _REF:
        _REF["run"] = run_contact(paper_case("sphere", "clamped", cells_per_h=REF_CELLS, t_end=REF_T,
                                             device="cpu"))[0]
    return _REF["run"]


def si_material(how, E, nu, rho):
    """A material given in SI through one of the constructors, from E [Pa], nu, rho [kg/m^3]."""
    lam = E * nu / ((1 + nu) * (1 - 2 * nu))
    mu = E / (2 * (1 + nu))
    if how == "young":
        return Material.from_young(E, nu, rho)
    if how == "lame":
        return Material.from_lame(lam, mu, rho)
    return Material.from_speeds(math.sqrt((lam + 2 * mu) / rho), math.sqrt(mu / rho), rho)


@RUNS
@given(E=st.floats(1e6, 1e12), rho=st.floats(50.0, 2e4), H=st.floats(1e-4, 10.0),
       how=st.sampled_from(["young", "lame", "speeds"]))
def test_si_units_give_the_same_nondimensional_answer(E, rho, H, how):
    """The paper's sphere impact given in SI: a material E, nu = 1/4, rho through from_young / from_lame /
    from_speeds, a plate of thickness H metres, a sphere of radius R = 5 H [m] and mass m = R^3 rho [kg] hitting
    at V = 0.05 c1 [m/s], observed for t = 2 H / c1 [s] over 1.25 x the intersection radius [m]. Converted to the
    solver's units with the SI Scales(length = H, speed = material.c1, density = material.density)
    (t / scales.time, V / scales.speed, lengths / scales.length, m / (scales.density H^3)), the run gives the
    reference nondimensional force and contact radius histories to 1e-12 of max |F| (measured: bitwise equal with
    from_young, whose nu is exact; <= 1e-15 with from_lame / from_speeds, whose nu is recomputed). Scales.stress
    is lambda + 2 mu [Pa] and Scales.time H / c1 [s]."""
    ref = reference_sphere()
    nu = 0.25
    mat = si_material(how, E, nu, rho)
    sc = Scales(length=H, speed=mat.c1, density=mat.density)
    lam_2mu = E * (1 - nu) / ((1 + nu) * (1 - 2 * nu))
    assert sc.stress == pytest.approx(lam_2mu, rel=1e-12)
    assert sc.time == pytest.approx(H / math.sqrt(lam_2mu / rho), rel=1e-12)
    assert mat.poisson == pytest.approx(nu, rel=1e-13)
    # the scene in SI
    R_si = 5.0 * H
    m_si = R_si**3 * rho
    V_si = 0.05 * mat.c1
    t_si = REF_T * H / mat.c1
    observe_si = ref.problem.observe * H
    # converted at the edge
    problem = Problem(material=mat, plate=Plate(bottom="clamped", thickness=H), geometry="axisymmetric",
                      t_end=t_si / sc.time, observe=observe_si / sc.length,
                      indenter=Indenter("paraboloid", radius=R_si / sc.length),
                      drive=Drive(velocity=V_si / sc.speed, mass=m_si / (sc.density * sc.length**3)),
                      numerics=Numerics(cells_per_h=REF_CELLS, device="cpu"))
    run = run_contact(problem)[0]
    scale = np.abs(ref.force).max()
    print(f"{how} E={E:.3g} rho={rho:.3g} H={H:.3g}: {ref.force.size} steps, force diff "
          f"{np.abs(run.force - ref.force).max() / scale:.1e}, time diff {np.abs(run.time - ref.time).max():.1e}")
    assert scale > 0 and run.force.shape == ref.force.shape
    assert np.abs(run.time - ref.time).max() <= 1e-12 * REF_T
    assert np.abs(run.force - ref.force).max() <= 1e-12 * scale
    assert np.abs(run.contact_radius - ref.contact_radius).max() <= 1e-12
    # and the answer back in SI: force [N] = F * (lambda + 2 mu) H^2 scales with E H^2
    assert ref.force[-1] * sc.stress * sc.length**2 == pytest.approx(run.force[-1] * lam_2mu * H * H, rel=1e-11)


_LAMB = {}


def lamb_surface(problem, nodes):
    """w on the surface at the given nodes after every step of a Lamb scene."""
    from warpplate.solver import Solver

    s = Solver(problem)
    out = []
    for _ in range(s.n_steps):
        s.step()
        out.append(s.displacement()[1][0, nodes])
    return np.array(out)


@RUNS
@given(E=st.floats(1e6, 1e12), rho=st.floats(50.0, 2e4), H=st.floats(1e-4, 10.0), nu=st.sampled_from([0.25, 0.3]),
       p_si=st.floats(1e3, 1e8))
def test_si_lamb_surface_displacement(E, rho, H, nu, p_si):
    """Lamb's scene (plane strain half-space, strip load) given in SI: a pressure amplitude p [Pa] over a half
    width a = 0.5 H [m] rising in 0.5 H / c1 [s], to t = 1.5 H / c1, from_young(E, nu, rho) and thickness H.
    With amplitude p / scales.stress and lengths and times scaled, the surface displacement w / H at x = 0,
    0.5 H, 1 H after every step equals the nondimensional scene's (amplitude 1e-3) times the amplitude ratio to
    1e-12 relative (linearity in the load; the reference is run once per nu)."""
    mat = Material.from_young(E, nu, rho)
    sc = Scales(length=H, speed=mat.c1, density=mat.density)
    base = lamb_problem("plane", poisson=nu, cells_per_h=6, t_end=1.5, observe=1.0, half_width=0.5, rise_time=0.5,
                        amplitude=1e-3, device="cpu")
    nodes = np.array([0, 3, 6])
    if nu not in _LAMB:
        _LAMB[nu] = lamb_surface(base, nodes)
    amp = p_si / sc.stress
    load = PressureLoad(half_width=0.5 * H / sc.length, rise_time=0.5 * (H / mat.c1) / sc.time, amplitude=amp)
    si = dataclasses.replace(base, material=mat, plate=Plate(bottom="halfspace", thickness=H),
                             t_end=1.5 * (H / mat.c1) / sc.time, load=load)
    w = lamb_surface(si, nodes)
    ref = _LAMB[nu] * (amp / 1e-3)
    print(f"Lamb E={E:.3g} rho={rho:.3g} H={H:.3g} nu={nu} p={p_si:.3g}: {w.shape[0]} steps, w diff "
          f"{np.abs(w - ref).max() / np.abs(ref).max():.1e}")
    assert w.shape == ref.shape
    assert np.abs(w - ref).max() <= 1e-12 * np.abs(ref).max()


@RUNS
@given(H=st.floats(1e-5, 1e3))
def test_cli_thickness_is_only_a_unit(H):
    """The CLI's only SI input, --thickness H [m] (warpplate_cli.main.build_problem: "sets only the SI length
    scale"), changes nothing nondimensional: the sphere scene built by the CLI with any H equals the one with the
    default H = 1 except for plate.thickness, and its force history is the reference's bitwise."""
    from warpplate_cli.main import build_problem

    params = dict(case="sphere", bottom="clamped", cells_per_h=REF_CELLS, t_end=REF_T, device="cpu")
    p1 = build_problem(params)
    pH = build_problem(dict(params, thickness=H))
    assert pH.plate.thickness == H
    assert dataclasses.replace(pH, plate=p1.plate) == p1
    run = run_contact(pH)[0]
    assert np.array_equal(run.force, reference_sphere().force)
