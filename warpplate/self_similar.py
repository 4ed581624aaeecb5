"""Exact self-similar solution: a rigid wedge (plane strain) or cone (axisymmetric) pressed at constant speed.

The indenter ``f(x, t) = V t - |x| tan(theta)`` is driven into an elastic half-space at a constant speed ``V``
(frictionless; Robinson & Thompson 1974 for the wedge, the paper's ref. [10] for the cone). There is no length
scale, so the contact half-width is ``a(t) = alpha t`` and the contact stress ``sigma(x, t) = s(x / (alpha t))``.
This module gives ``alpha``, the force coefficient and ``s`` by a method that has nothing to do with the finite
differences of the solver: numpy only.

Units and conventions (as :mod:`warpplate.analytic`): ``c1 = 1``, ``rho = 1``, ``lambda + 2 mu = 1``,
``mu = k2 = (c2/c1)^2``; depth and displacement into the body positive, tension positive.
``E* = E / (1 - nu^2) = 4 k2 (1 - k2)``; slownesses ``a = 1``, ``b = 1/c2``.

Result (derived below, for a subsonic edge ``alpha < c_R``)
------------------------------------------------------------
The contact stress is the *static* one for the current contact size, with the static amplitude::

    s(eta) = -A arccosh(1/|eta|)  (|eta| < 1),   A = E* tan(theta) / pi   (wedge, Flamant)
                                                  A = E* tan(theta) / 2    (cone, Sneddon)

so ``F = -E* tan(theta) alpha t`` (wedge, both flanks, per unit length) and
``F = -(pi/2) E* tan(theta) alpha^2 t^2`` (cone, ``2 pi int sigma r dr``). The stress vanishes at the edge like
``sqrt(1 - |eta|)``. Inertia enters only through the penetration, which fixes ``alpha``::

    wedge:  V / (alpha tan theta) = 4 (1 - k2) / (pi k2) * I2(alpha),
            I2 = int_0^inf sqrt(1 + u^2) / (Rt(u) sqrt(1 + alpha^2 u^2)) du
    cone :  V / (alpha tan theta) = 2 (1 - k2) / k2 * alpha * I3(alpha),
            I3 = int_0^inf u sqrt(1 + u^2) / (Rt(u) (1 + alpha^2 u^2)) du

with ``Rt(u) = (b^2 + 2u^2)^2 - 4 u^2 sqrt(1 + u^2) sqrt(b^2 + u^2) > 0``, the Rayleigh function on the
imaginary slowness axis ``q = -i u``: the integrands are smooth and positive (no Rayleigh pole, no branch
point on the path). ``V / (alpha tan theta)`` is the ratio of the geometric intersection ``S0 = V t / tan(theta)``
to the contact half-width: it decreases with ``alpha`` and is > 1 (the contact edge lags the intersection) up to
``alpha = 0.789 c2`` (k2 = 0.3) or ``0.796 c2`` (nu = 1/4), < 1 beyond (0.92-0.95 at ``c_R``).
Limits ``alpha -> 0``: cone
``-> pi/2`` (Sneddon, ``p = (pi/2) a tan theta``); wedge ``-> (2/pi) (ln(1/alpha) + const)`` (the static 2-D
penetration is undetermined; the wave speed sets the logarithm's scale).

Derivation (sketch; written out in docs/verification.md)
--------------------------------------------------------
Plane strain. With the Laplace transform in ``t`` and the two-sided transform ``e^{s q x}`` in ``x``, the
surface relation is ``w = (b^2 eta_a / (mu R(q))) p / s`` (``p`` the pressure). For a pressure homogeneous of
degree 0 and a displacement of degree 1, ``s`` drops out; integrating by parts twice in ``xi = x/t`` gives,
with the Cauchy transforms ``C[f](z) = int f(xi) / (z - xi) dxi`` and ``P = -s`` the pressure profile,

    C[w1''](z) = -K(z) C[P'](z),     K(z) = q b^2 eta_a / (mu R),  q = 1/z,

``w(x, t) = t w1(x/t)``. ``K`` is analytic off ``[-1, 1]``; on ``|xi| < c_R`` its boundary values are
``K(xi +- i0) = +- i kappa(xi)``, so on the contact ``w1'' = (kappa(xi) / pi) PV int P'(xi') / (xi - xi') dxi'``,
pointwise. The wedge has ``w1'' = -2 tan(theta) delta(xi)`` there: only ``kappa(0) = -2/E*`` (the static
compliance, ``q -> inf``) enters, so ``P`` solves the static problem; the solution bounded at the edge is
``A arccosh(alpha/|xi|)``. The penetration is ``w1(0) = int_0^inf xi w1'' dxi`` over the whole line,
``w1'' = Im[K C[P']](xi + i0) / pi``; turning the path to the imaginary ``z`` axis gives ``I2``.
Axisymmetric: the 2-D Radon transform of the surface fields commutes with the half-space response and the
filtered back-projection writes the 3-D surface fields as superpositions of plane-strain fields, each obeying the
relation above. ``P = A arccosh(alpha/r)`` has the projection ``A pi (alpha - |xi|)``, whose second derivative
is ``-2 A pi delta(xi)`` inside the contact, and the back-projection of ``|xi|`` is the cone: again only
``kappa(0)`` enters (so ``A`` is Sneddon's), and the penetration integral turned to the imaginary axis gives ``I3``.

Independent check (the numerical route): :func:`superposed_displacement` superposes the exact Heaviside
line-load (Lamb) and point-load (Pekeris) responses of :mod:`warpplate.analytic` (Cagniard-de Hoop, real
slowness axis, Rayleigh pole as a principal value) over the self-similar stress history and returns the surface
displacement at ``t = 1``: it reproduces ``V - |x| tan(theta)`` on the contact and leaves a gap ``w > f``
outside it (tests/test_self_similar.py).

Run ``python -m warpplate.self_similar`` for the paper's two presets.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from . import analytic

__all__ = ["GEOMETRIES", "SelfSimilarIndentation", "lag_ratio", "penetration_speed", "solve", "paper_preset",
           "superposed_displacement"]

GEOMETRIES = ("plane", "axisymmetric")
DEFAULT_NODES = 12  # Gauss nodes per unit panel of s = asinh(u); measured: converged to 1e-15 from 8


def _e_star(k2: float) -> float:
    """Plane-strain modulus ``E / (1 - nu^2) = 2 mu / (1 - nu) = 4 k2 (1 - k2)`` in ``lambda + 2 mu``."""
    return 4.0 * k2 * (1.0 - k2)


@lru_cache(maxsize=64)
def _panel_rule(nodes: int, n_pan: int):
    """Nodes ``u`` and weights for ``int_0^inf g(u) du`` by Gauss-Legendre in ``s = asinh(u)`` on unit panels.

    In ``s`` the integrands are analytic in the strip ``|Im s| < pi/2`` (their singularities are at
    ``u = +-i, +-i b, +-i/alpha, +-i c``) and decay like ``e^-s``, so unit panels converge geometrically;
    ``n_pan = 38 + ln(1/alpha)`` panels (``s`` up to ``n_pan``) leave a tail below 1e-16 relative."""
    x, w = np.polynomial.legendre.leggauss(int(nodes))
    s = (np.arange(n_pan)[:, None] + 0.5 * (x + 1.0)).ravel()
    ws = np.tile(0.5 * w, n_pan)
    u = np.sinh(s)
    return u, ws * np.cosh(s)


def _inv_rt(u, b2: float):
    """``1 / Rt(u)`` without cancellation: ``Rt = N(u^2) / D(u)`` with
    ``N(U) = 16 (b^2-1) U^3 + 8 b^2 (3 b^2 - 2) U^2 + 8 b^6 U + b^8`` (all coefficients > 0 for b > 1) and
    ``D = (b^2 + 2u^2)^2 + 4 u^2 sqrt(1+u^2) sqrt(b^2+u^2)``."""
    U = u * u
    N = ((16.0 * (b2 - 1.0) * U + 8.0 * b2 * (3.0 * b2 - 2.0)) * U + 8.0 * b2 ** 3) * U + b2 ** 4
    D = (b2 + 2.0 * U) ** 2 + 4.0 * U * np.sqrt(1.0 + U) * np.sqrt(b2 + U)
    return D / N


def _check(geometry: str, k2: float):
    if geometry not in GEOMETRIES:
        raise ValueError(f"geometry = {geometry!r} is out of range: allowed {' | '.join(GEOMETRIES)}")
    if not (0.0 < k2 < 0.75):
        raise ValueError(f"k2 = (c2/c1)^2 = {k2!r} is out of range: allowed (0, 3/4)")


def lag_ratio(alpha: float, geometry: str, *, k2: float, nodes: int = DEFAULT_NODES) -> float:
    """``S0 / S = V / (alpha tan theta)``: the geometric intersection over the contact half-width. Decreasing in
    ``alpha``; > 1 (the edge lags the intersection) below about 0.79 c2, < 1 from there to ``c_R``."""
    _check(geometry, k2)
    alpha = float(alpha)
    if not (0.0 < alpha):
        raise ValueError(f"alpha = {alpha!r} is out of range: allowed > 0")
    b2 = 1.0 / k2
    u, w = _panel_rule(int(nodes), int(math.ceil(38.0 + max(0.0, math.log(1.0 / alpha)))))
    g = np.sqrt(1.0 + u * u) * _inv_rt(u, b2)
    if geometry == "plane":
        i2 = float(np.sum(w * g / np.sqrt(1.0 + (alpha * u) ** 2)))
        return 4.0 * (1.0 - k2) / (math.pi * k2) * i2
    i3 = float(np.sum(w * u * g / (1.0 + (alpha * u) ** 2)))
    return 2.0 * (1.0 - k2) / k2 * alpha * i3


def penetration_speed(alpha: float, geometry: str, *, k2: float, tan_theta: float,
                      nodes: int = DEFAULT_NODES) -> float:
    """The indentation speed ``V`` for which the contact edge moves at ``alpha`` (inverse of :func:`solve`)."""
    return float(alpha) * float(tan_theta) * lag_ratio(alpha, geometry, k2=k2, nodes=nodes)


@dataclass(frozen=True)
class SelfSimilarIndentation:
    """The exact solution for one material, speed and angle (nondimensional units of the module)."""

    geometry: str
    k2: float
    speed: float  # V / c1
    tan_theta: float
    alpha: float  # contact edge speed a(t)/t, in c1
    amplitude: float  # A: s(eta) = -A arccosh(1/|eta|)
    force_coefficient: float  # C_F: F = C_F t (plane, per unit length, both flanks) or C_F t^2 (cone)

    @property
    def e_star(self) -> float:
        return _e_star(self.k2)

    @property
    def c2(self) -> float:
        return math.sqrt(self.k2)

    @property
    def rayleigh_speed(self) -> float:
        return analytic.rayleigh_speed(self.k2)

    @property
    def geometric_edge_speed(self) -> float:
        """``V / tan(theta)``: the speed of the indenter's intersection with the undeformed face."""
        return self.speed / self.tan_theta

    @property
    def force_power(self) -> int:
        return 1 if self.geometry == "plane" else 2

    def contact_stress(self, eta):
        """``s(eta) = sigma_yy / (lambda + 2 mu)`` at ``eta = x / (alpha t)`` (``-inf`` at ``eta = 0``)."""
        e = np.abs(np.asarray(eta, dtype=float))
        with np.errstate(divide="ignore"):
            inside = np.where(e < 1.0, np.arccosh(1.0 / np.where(e < 1.0, e, 1.0)), 0.0)
        return -self.amplitude * inside

    def stress(self, x, t):
        """Contact stress ``sigma_yy(x, 0, t)`` (``sigma_zz(r, 0, t)``)."""
        return self.contact_stress(np.asarray(x, dtype=float) / (self.alpha * float(t)))

    def force(self, t):
        return self.force_coefficient * np.asarray(t, dtype=float) ** self.force_power

    def contact_radius(self, t):
        return self.alpha * np.asarray(t, dtype=float)


def solve(geometry: str, *, speed: float, tan_theta: float, k2: float | None = None, poisson: float | None = None,
          nodes: int = DEFAULT_NODES, rtol: float = 1e-14) -> SelfSimilarIndentation:
    """The self-similar solution for indentation speed ``speed = V/c1`` and ``tan_theta``; material by ``k2`` or
    ``poisson``. ``alpha`` is found by bisection on ``(0, c_R)``, where
    ``V(alpha)`` increases monotonically; a speed that would need a contact edge at or beyond the Rayleigh
    speed (outside this solution) raises ``ValueError``."""
    if (k2 is None) == (poisson is None):
        raise ValueError("give exactly one of k2 and poisson")
    k2 = float(k2) if k2 is not None else analytic.k2_from_poisson(float(poisson))
    _check(geometry, k2)
    V, tt = float(speed), float(tan_theta)
    if not (V > 0.0 and tt > 0.0):
        raise ValueError(f"speed = {speed!r}, tan_theta = {tan_theta!r}: both must be > 0")
    cr = analytic.rayleigh_speed(k2)
    g = lambda al: penetration_speed(al, geometry, k2=k2, tan_theta=tt, nodes=nodes) - V  # noqa: E731
    hi = cr * (1.0 - 1e-12)
    if g(hi) <= 0.0:
        raise ValueError(f"speed = {V!r} needs a contact edge at or beyond the Rayleigh speed "
                         f"(V(c_R) = {g(hi) + V:.6g}): not covered by the subsonic solution")
    lo = 0.0
    while hi - lo > rtol * hi:  # bisection: ~50 evaluations of a few hundred nodes
        mid = 0.5 * (lo + hi)
        if g(mid) < 0.0:
            lo = mid
        else:
            hi = mid
    alpha = 0.5 * (lo + hi)
    es = _e_star(k2)
    if geometry == "plane":
        amp = es * tt / math.pi
        cf = -es * tt * alpha
    else:
        amp = 0.5 * es * tt
        cf = -0.5 * math.pi * es * tt * alpha ** 2
    return SelfSimilarIndentation(geometry=geometry, k2=k2, speed=V, tan_theta=tt, alpha=alpha, amplitude=amp,
                                  force_coefficient=cf)


def paper_preset(case: str, **kw) -> SelfSimilarIndentation:
    """The paper's half-space presets: ``wedge`` (k2 = 0.3, V/c2 = 0.05, tan theta = 0.1, plane strain) and
    ``cone`` (nu = 1/4, V/c2 = 0.06, tan theta = 0.1). Parameters as in :data:`warpplate.scenes.CASES`."""
    presets = {"wedge": dict(geometry="plane", k2=0.3, speed_over_c2=0.05, tan_theta=0.1),
               "cone": dict(geometry="axisymmetric", poisson=0.25, speed_over_c2=0.06, tan_theta=0.1)}
    if case not in presets:
        raise ValueError(f"case = {case!r} is out of range: allowed {' | '.join(presets)}")
    c = dict(presets[case])
    k2 = c.pop("k2", None)
    if k2 is None:
        k2 = analytic.k2_from_poisson(c.pop("poisson"))
    v = c.pop("speed_over_c2") * math.sqrt(k2)
    return solve(c["geometry"], speed=v, tan_theta=c["tan_theta"], k2=k2, **kw)


# --------------------------------------------------------------------------------------------------------------
# Independent check: superposition of the exact Heaviside responses (Cagniard-de Hoop on the real slowness axis)
# --------------------------------------------------------------------------------------------------------------
def _arc_nodes(breaks_xi, alpha, n):
    """Gauss nodes in phi on [0, pi] (xi' = alpha cos phi), cut where xi' crosses a break: (rows, nodes)."""
    br = np.arccos(np.clip(np.asarray(breaks_xi, dtype=float) / alpha, -1.0, 1.0))  # (M, K)
    e = np.sort(np.concatenate([np.zeros((br.shape[0], 1)), br, np.full((br.shape[0], 1), np.pi)], axis=1), 1)
    x, w = analytic._gl(n)
    lo = e[:, :-1, None]
    L = (e[:, 1:] - e[:, :-1])[..., None]
    phi = (lo + L * x).reshape(br.shape[0], -1)
    wt = (L * w).reshape(br.shape[0], -1)
    return phi, wt


def _strip_measure(q, xi, x):
    """Length of ``{tau in (0, 1): 1 - tau > q |x - tau xi|}`` (arrays broadcast)."""
    lo = np.zeros(np.broadcast(q, xi, x).shape)
    hi = np.ones_like(lo)
    for c, r in ((1.0 - xi * q, 1.0 - x * q), (1.0 + xi * q, 1.0 + x * q)):
        c = c + 0.0 * lo
        r = r + 0.0 * lo
        with np.errstate(divide="ignore", invalid="ignore"):
            bound = r / c
        pos, neg = c > 0.0, c < 0.0
        hi = np.where(pos, np.minimum(hi, bound), hi)
        lo = np.where(neg, np.maximum(lo, bound), lo)
        hi = np.where((c == 0.0) & (r <= 0.0), lo, hi)
    return np.maximum(hi - lo, 0.0)


def _t_point(beta):
    """``int_0^{1/(1+beta)} tau dtau / sqrt((1-tau)^2 - beta^2 tau^2) = (atanh(y)/y - 1)/y^2``, ``y^2 = 1-beta^2``
    (the time integral of the Heaviside point response at distance ``tau beta`` from the centre)."""
    beta = np.asarray(beta, dtype=float)
    g = 1.0 - beta * beta
    out = np.empty_like(beta)
    small = np.abs(g) < 0.05
    k = np.arange(30)
    out[small] = np.sum(g[small, None] ** k / (2 * k + 3), axis=1)
    p = ~small & (g > 0.0)
    y = np.sqrt(g[p])
    out[p] = (np.log((1.0 + y) / beta[p]) / y - 1.0) / (y * y)  # atanh(y) = ln((1 + y)/beta), no cancellation
    m = ~small & (g < 0.0)
    y = np.sqrt(-g[m])
    out[m] = (1.0 - np.arctan(y) / y) / (y * y)
    return out


def superposed_displacement(sol: SelfSimilarIndentation, x=(0.0,), *, nodes: int = 24, arc_nodes: int = 24):
    """Surface displacement ``w(x, t = 1)`` (into the body) of the stress history ``sigma = s(x / (alpha t))``,
    computed by superposing the exact Heaviside responses of :mod:`warpplate.analytic` (plane strain: Lamb's line
    load, at any ``x``; axisymmetric: Pekeris' point load, at the centre ``x = 0`` only). With the stress written
    as steps in time, ``x' = tau xi'``, and ``-xi' P'(xi') = A alpha / sqrt(alpha^2 - xi'^2)``::

        plane: w(x,1) = A alpha b^2/(pi mu) int_1^inf G(q) int_0^pi |{tau: 1 - tau > q |x - tau alpha cos phi|}| dphi dq
        cone : w(0,1) = A alpha b^2/(pi^2 mu) int_1^inf G(q) q J(q) dq,
               J(q) = 2 pi alpha int_0^{pi/2} sin psi T(q alpha sin psi) dpsi

    (``G`` the Cagniard-de Hoop kernel, principal value at the Rayleigh pole; ``T`` the closed-form time
    integral of :func:`_t_point`). On the contact this must equal ``V - |x| tan(theta)``."""
    m = analytic._medium(sol.k2)
    al = sol.alpha
    x = np.abs(np.atleast_1d(np.asarray(x, dtype=float)))
    # cuts at q = 1/alpha (beyond it the kinks of the inner integrand enter) and geometrically beyond: the
    # integrands decay like ln(q)/q^2, a log singularity at v = 1/q = 0 for the tail map, resolved by grading
    tail = (1.0 / al) * 4.0 ** np.arange(0, 16)
    if sol.geometry == "plane":
        def phi_fn(q, rows):
            xr = x[rows]
            # kinks at xi' = x, +-1/q; the inner integrand varies on the scale 1/q around xi' = x: graded cuts
            grade = (1.0 / q)[:, None] * 4.0 ** np.arange(-1, 9)
            br = np.concatenate([xr[:, None], (1.0 / q)[:, None], (-1.0 / q)[:, None],
                                 xr[:, None] + grade, xr[:, None] - grade], axis=1)
            ph, wt = _arc_nodes(br, al, arc_nodes)
            L = _strip_measure(q[:, None], al * np.cos(ph), xr[:, None])
            return np.sum(wt * L, axis=1)

        with np.errstate(divide="ignore"):
            breaks = np.stack([1.0 / np.where(x > 0, x, np.inf)] + [np.full(x.shape, q) for q in tail], axis=1)
        I = analytic._integrate_G(m, phi_fn, breaks, np.full(x.shape, np.inf), nodes)
        return sol.amplitude * al * m.b2 / (math.pi * m.mu) * I
    if np.any(x > 0.0):
        raise ValueError("the axisymmetric superposition is implemented at the centre x = 0 only")
    u, wu = analytic._cos_rule(arc_nodes)

    def phi_fn(q, rows):
        # psi in [0, pi/2] on a graded split (log singularity of T at beta -> 0, i.e. psi -> 0)
        out = np.zeros(q.shape)
        cuts = np.concatenate([[0.0], 0.5 * np.pi * 4.0 ** -np.arange(8, -1, -1)])
        qa = q[:, None] * al
        for lo_, hi_ in zip(cuts[:-1], cuts[1:]):
            psi = lo_ + (hi_ - lo_) * u
            bet = qa * np.sin(psi)[None, :]
            out += np.sum((hi_ - lo_) * wu * np.sin(psi) * _t_point(bet.ravel()).reshape(bet.shape), axis=1)
        # T is analytic where q alpha sin psi = 1; the q integration is cut at q = 1/alpha, where that point
        # enters the psi range
        return q * 2.0 * math.pi * al * out

    I = analytic._integrate_G(m, phi_fn, tail[None, :], np.full(1, np.inf), nodes)
    return sol.amplitude * al * m.b2 / (math.pi ** 2 * m.mu) * I


# --------------------------------------------------------------------------------------------------------------
def _table(nodes: int = DEFAULT_NODES) -> str:
    rows = []
    for case in ("wedge", "cone"):
        s = paper_preset(case, nodes=nodes)
        unit = "t" if s.force_power == 1 else "t^2"
        rows.append(f"{case:5s} {s.geometry:12s} k2 = {s.k2:.6f}  V/c1 = {s.speed:.6f}  tan theta = {s.tan_theta}\n"
                    f"      alpha = {s.alpha:.8f} c1 = {s.alpha / s.c2:.8f} c2 "
                    f"(c_R = {s.rayleigh_speed / s.c2:.6f} c2),"
                    f" V/(alpha tan theta) = S0/S = {s.geometric_edge_speed / s.alpha:.6f}\n"
                    f"      F = C_F {unit}, C_F = {s.force_coefficient:.8f};  "
                    f"s(eta) = -{s.amplitude:.8f} arccosh(1/|eta|)")
    return "\n".join(rows)


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description="exact self-similar wedge / cone indentation of a half-space")
    ap.add_argument("--nodes", type=int, default=DEFAULT_NODES)
    print(_table(ap.parse_args().nodes))
