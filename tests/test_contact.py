"""Dynamic contact: the paper's conditions at every step, causality, and the quasi-static limits.

Units as in the README: lengths H, time H/c1, stress lambda + 2 mu, force F/((lambda+2mu) H^2) (negative in
compression). E* = E / (1 - nu^2) is, in these units, mu (3 lambda + 2 mu) / ((lambda + mu) (1 - nu^2)).
"""

import dataclasses
import math

import numpy as np
import pytest

from warpplate.problem import Drive, Indenter, Material, Numerics, Plate, Problem
from warpplate.scenes import paper_case, run_contact


def _plane_modulus(mat: Material) -> float:
    lam, mu = mat.lam, mat.mu
    return mu * (3 * lam + 2 * mu) / (lam + mu) / (1 - mat.poisson**2)


@pytest.mark.parametrize("case", ["wedge", "cone", "sphere"])
@pytest.mark.parametrize("bottom", ["halfspace", "clamped", "free"])
def test_contact_conditions_hold_at_every_step(case, bottom):
    """Every step of every preset (12 cells/H to c1 t/H = 5) ends with the contact-edge iteration converged
    (no chatter), (a) sigma_yy <= 0 over the contact and (b) w >= f outside it; the edge search needs at most a
    few trials per step (measured: at most 2) and the contact is never empty once it started."""
    run, _ = run_contact(paper_case(case, bottom, cells_per_h=12, t_end=5.0, device="cpu"))
    assert set(run.outcome) == {"converged"}, {o: int((run.outcome == o).sum()) for o in set(run.outcome)}
    assert np.all(run.tension <= 0.0) and np.all(run.zones == 1) and np.all(run.inner_radius == 0)
    assert np.all(run.overlap <= 1e-9 * np.abs(run.penetration).max())
    assert run.trials.max() <= 4
    assert np.all(run.contact_radius > 0) and np.all(run.force < 0)


@pytest.mark.parametrize("case", ["cone", "sphere"])
def test_plate_equals_halfspace_until_the_bottom_echo(case):
    """A plate cannot feel its bottom before a P wave has gone there and back (c1 t/H = 2): the contact force on
    a clamped and on a free plate equals the half-space force until then, and differs afterwards (> 1%).
    The discrete P front is spread over a few cells and the scheme's numerical domain of dependence is one cell
    per step (~1.35 c1), so the discrete echo starts before t = 2: measured (16 cells/H, cone) differences
    0 up to t = 1.41, then 1e-11 growing to 8e-5 of max |F| at t = 1.9. Tolerances: 1e-9 for t < 1.4,
    1e-3 for t < 1.9."""
    problems = {b: paper_case(case, b, cells_per_h=16, t_end=3.5, device="cpu") for b in ("halfspace", "clamped", "free")}
    from warpplate.solver import Solver

    dt = min(Solver(p).dt for p in problems.values())  # one time step for all (each bottom has its own limit)
    runs = {b: run_contact(dataclasses.replace(p, numerics=dataclasses.replace(p.numerics, dt=dt)))[0]
            for b, p in problems.items()}
    ref = runs["halfspace"]
    scale = np.abs(ref.force).max()
    for b in ("clamped", "free"):
        d = np.abs(runs[b].force - ref.force)
        assert d[ref.time < 1.4].max() <= 1e-9 * scale
        assert d[ref.time < 1.9].max() <= 1e-3 * scale
        assert d[ref.time > 3.0].max() > 1e-2 * scale


def test_hertz_limit_of_a_slow_heavy_impact():
    """A paraboloid (R0 = 5 H) of mass 50 rho H^3 hits a half-space at V/c1 = 0.001: nearly quasi-static, so
    Hertz's theory holds: F = (4/3) E* sqrt(R) p^(3/2), p_max = (15 m V^2 / (16 E* sqrt(R)))^(2/5),
    F_max = (4/3) E* sqrt(R) p_max^(3/2), duration 2.9432 p_max / V, contact radius sqrt(R p).

    The dynamic correction is measured, not assumed: at 5x the speed (V/c1 = 0.005, same m V^2) this solver
    finds p_max 7% and F_max 9% below Hertz and a rebound coefficient 0.85 (resolution-independent: the same at
    20, 40 and 80 cells/H), at V/c1 = 0.001 p_max -2.1%, F_max -1.4%, duration -0.3%, rebound 0.966 at
    20 cells/H. Tolerances: 4% on p_max, F_max and the duration, the median of F / F_Hertz(p) within 3%, the
    largest contact radius within 4% + h/2 of sqrt(R p_max); the rebound velocity is below V and above 0.9 V
    (energy goes into waves, never out of them)."""
    R, V, m, cells = 5.0, 0.001, 50.0, 20
    mat = Material(poisson=0.25)
    es = _plane_modulus(mat)
    pmax = (15 * m * V**2 / (16 * es * math.sqrt(R))) ** 0.4
    fmax = 4 / 3 * es * math.sqrt(R) * pmax**1.5
    duration = 2.9432 * pmax / V
    t_end = 1.1 * duration
    p = Problem(material=mat, plate=Plate(bottom="halfspace"), geometry="axisymmetric", t_end=t_end,
                observe=1.3 * math.sqrt(2 * R * V * t_end), indenter=Indenter("paraboloid", radius=R),
                drive=Drive(velocity=V, mass=m), numerics=Numerics(cells_per_h=cells, device="cpu"))
    run, _ = run_contact(p, stop_at_separation=True)
    gone = np.nonzero(run.outcome == "separated")[0]
    assert gone.size == 1
    assert run.penetration.max() == pytest.approx(pmax, rel=0.04)
    assert -run.force.min() == pytest.approx(fmax, rel=0.04)
    assert run.time[gone[0]] == pytest.approx(duration, rel=0.04)
    loaded = run.penetration > 0.3 * pmax
    ratio = -run.force[loaded] / (4 / 3 * es * math.sqrt(R) * run.penetration[loaded] ** 1.5)
    assert np.median(ratio) == pytest.approx(1.0, abs=0.03)
    assert abs(run.contact_radius.max() - math.sqrt(R * pmax)) <= 0.04 * math.sqrt(R * pmax) + 0.5 / cells
    e = -run.rebound_velocity / V
    assert 0.9 < e < 1.0


def test_sneddon_limit_of_a_slow_cone():
    """A cone (tan theta = 0.1) pressed at a constant slow speed into a half-space tends to Sneddon's static
    solution F = (2/pi) E* p^2 / tan(theta) as V -> 0. Measured at 40 cells/H over the second half of the run:
    F / F_Sneddon = 1.235 at V/c2 = 0.02 and 1.112 at V/c2 = 0.01 (1.94 at the paper's 0.06): the dynamic
    excess is proportional to V, so the linear extrapolation to V = 0 must land on Sneddon within 2%
    (measured -1.1%), and halving V must halve the excess (ratio 0.4 ... 0.6). The contact edge speed likewise
    tends to Sneddon's 2 V / (pi tan theta): alpha / alpha_static = 1.111 (0.02) and 1.061 (0.01), extrapolated
    1.010 at V = 0; tolerance 2%."""
    mat = Material(poisson=0.25)
    es, tan_theta = _plane_modulus(mat), 0.1
    excess, edge = {}, {}
    for v_c2 in (0.02, 0.01):
        v = v_c2 * mat.c2
        t_end = 8.0
        p = Problem(material=mat, plate=Plate(bottom="halfspace"), geometry="axisymmetric", t_end=t_end,
                    observe=1.2 * v * t_end / tan_theta, indenter=Indenter("cone", tan_theta=tan_theta),
                    drive=Drive(velocity=v), numerics=Numerics(cells_per_h=40, device="cpu"))
        run, _ = run_contact(p)
        late = run.time > 0.5 * t_end
        sneddon = 2 / math.pi * es * run.penetration[late] ** 2 / tan_theta
        excess[v_c2] = float(np.median(-run.force[late] / sneddon)) - 1.0
        alpha = np.sum(run.contact_radius[late] * run.time[late]) / np.sum(run.time[late] ** 2)
        edge[v_c2] = alpha / (2 * v / (math.pi * tan_theta)) - 1.0
    assert 0.4 < excess[0.01] / excess[0.02] < 0.6, excess
    assert abs(2 * excess[0.01] - excess[0.02]) < 0.02, excess
    assert abs(2 * edge[0.01] - edge[0.02]) < 0.02, edge


@pytest.mark.parametrize("case", ["cone", "wedge"])
def test_halfspace_indentation_is_self_similar(case):
    """A cone or wedge pressed at constant speed into a half-space has no length scale (Robinson & Thompson
    1974 for the wedge, its cone analogue): the contact edge moves at a constant speed, S = alpha t, and the
    force grows like t^2 (cone) or t (wedge, per unit length). Measured at 20 cells/H for c1 t/H in [2, 5]:
    F / t^n constant to 1.5% (cone) / 1.0% (wedge) (peak to peak); |S - alpha t| <= 0.026 = h/2, the staircase
    of a node-wise contact set; alpha = 0.53 c2 (cone), 0.34 c2 (wedge). Tolerances: 2.5% on F / t^n;
    |S - alpha t| <= h (alpha fitted)."""
    cells = 20
    run, _ = run_contact(paper_case(case, "halfspace", cells_per_h=cells, t_end=5.0, device="cpu"))
    n = 2 if case == "cone" else 1
    sel = run.time >= 2.0
    scaled = run.force[sel] / run.time[sel] ** n
    assert np.ptp(scaled) <= 0.025 * np.abs(scaled).mean(), (scaled.min(), scaled.max())
    alpha = np.sum(run.contact_radius[sel] * run.time[sel]) / np.sum(run.time[sel] ** 2)
    assert np.abs(run.contact_radius[sel] - alpha * run.time[sel]).max() <= 1.0 / cells
    # the edge is subsonic for the paper's speeds (the Rayleigh speed is 0.92 c2 at these Poisson ratios)
    assert alpha < 0.92 * run.problem.material.c2


@pytest.mark.parametrize("case", ["cone", "wedge"])
def test_energy_equals_the_work_of_the_punch(case):
    """The energy in the body equals the work done by the prescribed punch, W = sum_n -F^n (p^{n+1} - p^{n-1})/2
    (the scheme's work identity; plane strain: the solver's energy covers x >= 0, the force the whole wedge).
    Measured (16 cells/H, to c1 t/H = 5): mismatch 1e-4 (cone) and 3e-5 (wedge) of the final work, from the
    nodes that join the contact between levels; tolerance 3e-4."""
    from warpplate.solver import Solver

    for bottom in ("halfspace", "free"):
        s = Solver(paper_case(case, bottom, cells_per_h=16, t_end=5.0, device="cpu"))
        c = s.contact
        p = [c.p_prev, c.p]
        forces = [0.0]
        work, energy = [], []
        for _ in range(s.n_steps):
            s.step()
            p.append(c.p)
            forces.append(c.force)
            work.append((work[-1] if work else 0.0) - forces[-2] * (p[-1] - p[-3]) / 2)
            energy.append(s.energy()["total"] * (2.0 if case == "wedge" else 1.0))
        work, energy = np.array(work), np.array(energy)
        assert work[-1] > 0
        assert np.abs(energy - work).max() <= 3e-4 * work[-1], (bottom, np.abs(energy - work).max() / work[-1])


def test_contact_force_converges_under_refinement():
    """The half-space cone force at c1 t/H = 2.5 converges as the grid is refined: measured -0.08245, -0.08229,
    -0.08223 at 20, 40, 80 cells/H (docs/paper_comparison.md); the change halves or better from one refinement
    to the next and is below 1e-3 of |F| at 80 cells/H."""
    f = []
    for cells in (20, 40, 80):
        run, _ = run_contact(paper_case("cone", "halfspace", cells_per_h=cells, t_end=2.5, device="cpu"))
        f.append(run.force[-1])
    d1, d2 = abs(f[1] - f[0]), abs(f[2] - f[1])
    assert d2 <= 0.5 * d1, f
    assert d2 <= 1e-3 * abs(f[2]), f


@pytest.mark.parametrize("case", ["cone", "wedge"])
def test_self_similar_force_follows_the_static_law_of_its_contact_radius(case):
    """An observed law of the self-similar half-space solutions (not derived here): the force at contact radius S
    is the static one, F = -(pi/2) E* tan(theta) S^2 (Sneddon's cone) and F = -E* tan(theta) S (the 2-D wedge,
    per unit length), although S itself grows faster than statically (alpha = 0.53 c2 against the static
    2 V / (pi tan theta) = 0.38 c2 for the cone). With S = alpha t this is the paper's half-space force law
    F = -2 pi^2 sigma0 alpha^2 t^2 for the cone, with sigma0 = E* tan(theta) / (4 pi). Measured median of
    F / F_static(S) over c1 t/H >= 2: cone 1.0112 (20 cells/H), 1.0056 (40); wedge 1.0058, 1.0013: the gap
    halves with h (S is the staircase midpoint). Tolerance: within 1% at 40 cells/H and shrinking."""
    gaps = []
    for cells in (20, 40):
        problem = paper_case(case, "halfspace", cells_per_h=cells, t_end=5.0, device="cpu")
        run, _ = run_contact(problem)
        es, tan_theta = _plane_modulus(problem.material), problem.indenter.tan_theta
        s = run.contact_radius
        static = (math.pi / 2) * es * tan_theta * s**2 if case == "cone" else es * tan_theta * s
        late = run.time >= 2.0
        gaps.append(abs(float(np.median(-run.force[late] / static[late])) - 1.0))
    assert gaps[1] < 0.01 and gaps[1] < gaps[0], gaps


@pytest.mark.parametrize("bottom", ["halfspace", "clamped"])
def test_impact_conserves_total_energy_through_separation(bottom):
    """A sphere impact (paraboloid R0 = 5 H, m = 2 rho H^3, V/c1 = 0.005) through maximum compression, unloading
    and separation: the plate's energy plus the indenter's (1/2) m v^2 stays (1/2) m V^2. Measured (20 cells/H,
    half-space) 1.6e-4 at worst, a loss from the steps where a node joins or leaves the contact (the contact
    constraint then does work the punch's p(t) does not see); tolerance 1e-3. After separation the sphere moves
    away (v < 0) and the energy left in the plate is what the waves carried off."""
    from warpplate.solver import Solver

    R, V, m = 5.0, 0.005, 2.0
    p = Problem(material=Material(poisson=0.25), plate=Plate(bottom=bottom), geometry="axisymmetric", t_end=10.0,
                observe=1.3 * math.sqrt(2 * R * V * 10.0), indenter=Indenter("paraboloid", radius=R),
                drive=Drive(velocity=V, mass=m), numerics=Numerics(cells_per_h=20, device="cpu"))
    s = Solver(p)
    c = s.contact
    e0 = 0.5 * m * V * V
    worst = 0.0
    while not c.separated:
        assert s.state.step < s.n_steps, "the sphere did not separate before t_end"
        s.step()
        v = (c.p - c.p_prev) / s.dt
        worst = max(worst, abs((s.energy()["total"] + 0.5 * m * v * v) / e0 - 1.0))
    assert worst < 1e-3, worst
    assert v < 0


def test_logged_energy_of_an_impact_through_separation():
    """The energies the solver logs every step (``log_energy``, the CSV's columns): for the paper's sphere on a
    clamped plate (10 cells/H) through separation the total (plate + (1/2) m v^2) stays within 1e-3 of (1/2) m V^2
    (measured 1.3e-4 in 233 steps: the residual is the O(h) error of nodes joining and leaving the contact between levels),
    and the logged work done on the plate equals the indenter's lost kinetic energy to rounding (the discrete
    identity of the leapfrog for p, independent of the plate)."""
    from warpplate.solver import Solver

    p = paper_case("sphere", "clamped", cells_per_h=10, t_end=40.0, device="cpu")
    s = Solver(p)
    s.log_energy = True
    run, _ = run_contact(p, solver=s, stop_at_separation=True)
    h = s.contact.history
    assert h[-1].outcome == "separated"
    e0 = 0.5 * p.drive.mass * p.drive.velocity**2
    total = np.array([c.total_energy for c in h])
    lost = e0 - np.array([c.indenter_kinetic for c in h])
    work = np.array([c.work for c in h])
    drift = np.abs(total / e0 - 1.0).max()
    print(f"steps {len(h)}: max |E / E0 - 1| = {drift:.2e}; max |W - lost| / E0 = {np.abs(work - lost).max() / e0:.1e}")
    assert drift < 1e-3
    assert np.abs(work - lost).max() < 1e-9 * e0
    assert np.all(np.isfinite([c.plate_strain for c in h]))
