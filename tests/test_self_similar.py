"""The exact self-similar half-space solution for a wedge / cone pressed at constant speed (warpplate.self_similar):
its own consistency (quadrature convergence, static limits, an independent superposition of the exact Lamb and
Pekeris Heaviside responses) and the FD solver's half-space presets against it at two resolutions.

Units: c1 = 1, rho = 1, lambda + 2 mu = 1 (stress), lengths H, time H/c1; force F/((lambda+2mu) H^2) negative.
"""

import dataclasses
import math

import numpy as np
import pytest

from warpplate import self_similar as ss


@pytest.mark.parametrize("case", ["wedge", "cone"])
def test_quadrature_converges(case):
    """alpha from 6, 8, 12, 16 Gauss nodes per panel agrees with 32 nodes (measured 5e-11 at 6, 6e-15 at 8 and
    beyond), and V(alpha) inverts solve() to rounding."""
    ref = ss.paper_preset(case, nodes=32)
    for n, tol in ((6, 1e-9), (8, 1e-13), (12, 1e-13), (16, 1e-13)):
        assert abs(ss.paper_preset(case, nodes=n).alpha - ref.alpha) <= tol * ref.alpha
    v = ss.penetration_speed(ref.alpha, ref.geometry, k2=ref.k2, tan_theta=ref.tan_theta)
    assert abs(v / ref.speed - 1.0) < 1e-12


def test_paper_presets():
    """The numbers quoted in docs/verification.md (alpha / c2, C_F), and the static form of the stress."""
    w, c = ss.paper_preset("wedge"), ss.paper_preset("cone")
    assert abs(w.alpha / w.c2 - 0.343954) < 1e-6 and abs(w.force_coefficient + 0.01582489) < 1e-8
    assert abs(c.alpha / c.c2 - 0.531588) < 1e-6 and abs(c.force_coefficient + 0.01315213) < 1e-8
    # E* = 4 k2 (1 - k2): Flamant A = E* tan/pi, Sneddon A = E* tan/2; F = -E* tan alpha t, -(pi/2) E* tan alpha^2 t^2
    assert math.isclose(w.amplitude, 4 * 0.3 * 0.7 * 0.1 / math.pi, rel_tol=1e-14)
    assert math.isclose(c.amplitude, 0.5 * 8.0 / 9.0 * 0.1, rel_tol=1e-14)
    # the force is the integral of the profile: eta = sech(u) makes arccosh(1/eta) = u and the integrand smooth
    u = np.linspace(0.0, 40.0, 40001)
    dens = {1: u / np.cosh(u) * np.tanh(u), 2: u / np.cosh(u) ** 2 * np.tanh(u)}  # eta^(n-1) d eta
    for s in (w, c):
        n = s.force_power
        f = dens[n]
        integral = np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(u))  # int_0^1 eta^(n-1) arccosh(1/eta) d eta
        total = (2.0 if n == 1 else 2.0 * math.pi) * s.alpha ** n * (-s.amplitude) * integral
        assert math.isclose(total, s.force_coefficient, rel_tol=1e-6)
        # bounded at the edge, vanishing like sqrt(1 - eta)
        eps = 1e-6
        assert math.isclose(-s.contact_stress(1 - eps), s.amplitude * math.sqrt(2 * eps), rel_tol=1e-5)
        assert s.contact_stress(1.0) == 0.0 and s.contact_stress(1.5) == 0.0


def test_static_limits():
    """V -> 0. Cone: S0/S = V/(alpha tan theta) -> pi/2 (Sneddon: p = (pi/2) a tan theta), with a correction
    linear in alpha (measured slope -2.15 at k2 = 1/3, the same at alpha = 1e-3 and 2e-3 to 0.2%). Wedge: the
    static 2-D penetration is undetermined (logarithmic); S0/S grows like
    (2/pi) ln(1/alpha) with a material-independent coefficient: its increment over a decade of alpha tends to
    (2/pi) ln 10."""
    for k2 in (0.2, 1.0 / 3.0, 0.5):
        lag = [ss.lag_ratio(a, "axisymmetric", k2=k2) for a in (1e-3, 2e-3, 1e-5)]
        assert abs(lag[2] - math.pi / 2) < 1e-4
        slope1, slope2 = (lag[0] - math.pi / 2) / 1e-3, (lag[1] - math.pi / 2) / 2e-3
        assert abs(slope1 / slope2 - 1.0) < 5e-3
        d = [ss.lag_ratio(a / 10, "plane", k2=k2) - ss.lag_ratio(a, "plane", k2=k2) for a in (1e-3, 1e-4)]
        c = 2 / math.pi * math.log(10)  # measured deviations 4e-6 and 6e-8 (k2 = 1/3): O(alpha^2)
        assert abs(d[1] - c) < 1e-6 and abs(d[1] - c) < 0.1 * abs(d[0] - c), d
    # the FD's slow-cone measurements (tests/test_contact.py::test_sneddon_limit_of_a_slow_cone: alpha/alpha_static
    # = 1.111 and 1.061 at V/c2 = 0.02, 0.01) for orientation: exact 1.1092 and 1.0524
    for v_c2, ref in ((0.02, 1.1092), (0.01, 1.0524)):
        s = ss.solve("axisymmetric", poisson=0.25, speed=v_c2 * math.sqrt(1 / 3), tan_theta=0.1)
        assert abs(s.alpha / (2 * s.speed / (math.pi * s.tan_theta)) - ref) < 1e-4


def test_superposition_of_exact_heaviside_responses_reproduces_the_indenter():
    """Independent of the slowness-plane derivation: the self-similar stress history superposed from the exact
    Heaviside line-load (Lamb) responses of warpplate.analytic gives, at t = 1, w = V - |x| tan theta on the
    contact (measured 1e-8 of V at 16 nodes, 1e-9 at 24) and w > f outside it (a gap, no interpenetration);
    for the cone the point-load (Pekeris) superposition gives w(0) = V (measured 1e-15). An edge speed off by
    1% misses the indenter by 0.6% of V (wedge) and 0.7% (cone), far beyond these tolerances."""
    w = ss.paper_preset("wedge")
    xs = np.array([0.0, 0.5, 0.9, 1.1, 2.0]) * w.alpha
    d = (ss.superposed_displacement(w, xs, nodes=16, arc_nodes=16) - (w.speed - xs * w.tan_theta)) / w.speed
    assert np.all(np.abs(d[:3]) < 2e-7), d
    assert np.all(d[3:] > 1e-3), d
    off = dataclasses.replace(w, alpha=1.01 * w.alpha)
    assert abs(ss.superposed_displacement(off, [0.0], nodes=16, arc_nodes=16)[0] / w.speed - 1) > 2e-3
    c = ss.paper_preset("cone")
    assert abs(ss.superposed_displacement(c)[0] / c.speed - 1) < 1e-10
    off = dataclasses.replace(c, alpha=1.01 * c.alpha)
    assert abs(ss.superposed_displacement(off)[0] / c.speed - 1) > 3e-3


def test_rejects_a_supersonic_edge():
    """The solution is for a contact edge slower than the Rayleigh wave: V(c_R) = 0.467 tan theta (wedge,
    k2 = 0.3), 0.505 tan theta (cone, nu = 1/4); beyond, solve() refuses."""
    with pytest.raises(ValueError):
        ss.solve("plane", k2=0.3, speed=0.05, tan_theta=0.1)
    with pytest.raises(ValueError):
        ss.solve("axisymmetric", poisson=0.25, speed=0.051, tan_theta=0.1)
    assert ss.solve("axisymmetric", poisson=0.25, speed=0.050, tan_theta=0.1).alpha < math.sqrt(1 / 3) * 0.9194


@pytest.mark.parametrize("case", ["wedge", "cone"])
def test_fd_halfspace_preset_against_the_exact_solution(case):
    """The FD solver's half-space preset (c1 t/H to 5) at 20 and 40 cells/H against the exact solution.

    Measured (docs/verification.md; wedge / cone):
      F/t^n averaged over t >= 2.5: +0.005% / +0.031% (20), +0.0002% / +0.005% (40)  -> tolerance 0.1%;
      F/t^n at every step t >= 2.5 (the edge staircase): 0.35% / 0.57% (20), 0.16% / 0.25% (40)
        -> tolerance 0.25 h/H (1.25%, 0.63%), and it must shrink with h;
      fitted alpha (t >= 1): -0.37% / -0.41% (20), -0.12% / -0.21% (40), i.e. at most 0.026 h below
        (S = (k - 1/2) h counts nodes) -> tolerance 0.05 h, and it must shrink with h;
      |S - alpha t| over t >= 1: 0.55 h / 0.59 h -> tolerance 0.75 h;
      the stress profile at t = 5 over 0.25 <= eta <= 0.9: max |sigma - s| = 0.017 A / 0.010 A (20),
        0.0055 A / 0.0037 A (40) -> tolerance 0.6 h/H (0.03 A, 0.015 A)."""
    from warpplate.scenes import paper_case, run_contact

    ex = ss.paper_preset(case)
    n = ex.force_power
    errs = {}
    for cells in (20, 40):
        h = 1.0 / cells
        run, _ = run_contact(paper_case(case, "halfspace", cells_per_h=cells, t_end=5.0, device="cpu"),
                             profile_times=(5.0,))
        t, F, S = run.time, run.force, run.contact_radius
        late = t >= 2.5
        rel = F[late] / t[late] ** n / ex.force_coefficient - 1.0
        assert abs(np.mean(rel)) < 1e-3, np.mean(rel)
        assert np.abs(rel).max() < 0.25 * h, np.abs(rel).max()
        sel = t >= 1.0
        a_fit = np.sum(S[sel] * t[sel]) / np.sum(t[sel] ** 2)
        assert abs(a_fit - ex.alpha) < 0.05 * h, (a_fit, ex.alpha)
        assert np.abs(S[sel] - ex.alpha * t[sel]).max() < 0.75 * h
        eta = run.x / (ex.alpha * 5.0)
        m = (eta >= 0.25) & (eta <= 0.9)
        prof = np.abs(run.profile_at(5.0)["sigma_yy"][m] - ex.contact_stress(eta[m])).max() / ex.amplitude
        assert prof < 0.6 * h, prof
        errs[cells] = (np.abs(rel).max(), abs(a_fit - ex.alpha))
    assert errs[40][0] < errs[20][0] and errs[40][1] < errs[20][1], errs
