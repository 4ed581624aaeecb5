"""Frozen problem descriptions: material, plate, surface load, numerics.

Everything here is plain Python (no warp, no rerun) and validated at construction: a bad value raises
``ValueError`` naming the parameter and its allowed range.

Units. Internally warpplate is nondimensional: lengths in H (plate thickness), time in H/c1, density in rho,
stress in (lambda + 2 mu). A :class:`Material` may be given in SI (``Material.from_young`` and friends); its
``scales(H)`` (a :class:`Scales`) then convert SI quantities once, at the edge, and nothing below this module
sees SI.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Callable

__all__ = [
    "Indenter",
    "Drive",
    "SHAPES",
    "Material",
    "Scales",
    "Plate",
    "BOTTOMS",
    "GEOMETRIES",
    "PRECISIONS",
    "PressureLoad",
    "Numerics",
    "Problem",
]

BOTTOMS = ("clamped", "free", "halfspace")
SHAPES = ("wedge", "cone", "sphere", "paraboloid", "flat", "profile")
_FAR = 1.0e30  # height of an indenter where it has no surface (beyond a flat punch or a sphere's equator)
GEOMETRIES = ("plane", "axisymmetric")
PRECISIONS = ("float32", "float64")


def _require(ok: bool, name: str, allowed: str, value) -> None:
    if not ok:
        raise ValueError(f"{name} = {value!r} is out of range: allowed {allowed}")


def _finite(x) -> bool:
    try:
        return math.isfinite(float(x))
    except (TypeError, ValueError):
        return False


@dataclass(frozen=True)
class Scales:
    """SI reference scales: length H [m], speed c1 [m/s], density rho [kg/m^3], stress lambda+2mu [Pa]."""

    length: float
    speed: float
    density: float

    @property
    def time(self) -> float:
        return self.length / self.speed

    @property
    def stress(self) -> float:
        return self.density * self.speed**2


@dataclass(frozen=True)
class Material:
    """Isotropic linear elastic material, described nondimensionally by Poisson's ratio.

    In the nondimensional units c1 = 1, rho = 1, lambda + 2 mu = 1, so mu = (c2/c1)^2 and lambda = 1 - 2 mu.
    ``c1`` and ``density`` (SI) are kept only to convert SI input and output; they do not enter the solver.
    """

    poisson: float
    c1: float = 1.0
    density: float = 1.0

    def __post_init__(self):
        _require(_finite(self.poisson) and -1.0 < self.poisson < 0.5, "poisson", "-1 < nu < 0.5", self.poisson)
        _require(_finite(self.c1) and self.c1 > 0, "c1", "c1 > 0", self.c1)
        _require(_finite(self.density) and self.density > 0, "density", "density > 0", self.density)

    # -- constructors from the usual pairs of constants ------------------------------------------------------
    def scales(self, thickness: float) -> "Scales":
        """The SI reference scales of this material on a plate of ``thickness`` H [m]."""
        _require(_finite(thickness) and thickness > 0, "thickness", "H > 0", thickness)
        return Scales(length=float(thickness), speed=self.c1, density=self.density)

    @classmethod
    def from_young(cls, young: float, poisson: float, density: float) -> "Material":
        _require(_finite(young) and young > 0, "young", "E > 0", young)
        _require(_finite(poisson) and -1.0 < poisson < 0.5, "poisson", "-1 < nu < 0.5", poisson)
        _require(_finite(density) and density > 0, "density", "rho > 0", density)
        lam = young * poisson / ((1 + poisson) * (1 - 2 * poisson))
        mu = young / (2 * (1 + poisson))
        return cls(poisson=poisson, c1=math.sqrt((lam + 2 * mu) / density), density=density)

    @classmethod
    def from_lame(cls, lam: float, mu: float, density: float = 1.0) -> "Material":
        _require(_finite(mu) and mu > 0, "mu", "mu > 0", mu)
        _require(_finite(lam) and 3 * lam + 2 * mu > 0, "lam", "3 lambda + 2 mu > 0 (i.e. -1 < nu < 0.5)", lam)
        _require(_finite(density) and density > 0, "density", "rho > 0", density)
        return cls(poisson=lam / (2 * (lam + mu)), c1=math.sqrt((lam + 2 * mu) / density), density=density)

    @classmethod
    def from_speeds(cls, c1: float, c2: float, density: float = 1.0) -> "Material":
        _require(_finite(c1) and c1 > 0, "c1", "c1 > 0", c1)
        _require(_finite(c2) and 0 < c2 < c1 * math.sqrt(0.75), "c2", "0 < c2 < c1*sqrt(3/4) (-1 < nu < 0.5)", c2)
        k2 = (c2 / c1) ** 2
        return cls(poisson=(1 - 2 * k2) / (2 * (1 - k2)), c1=c1, density=density)

    @classmethod
    def from_speed_ratio(cls, k2: float) -> "Material":
        """From (c2/c1)^2, the paper's way of giving a material."""
        _require(_finite(k2) and 0 < k2 < 0.75, "k2", "0 < (c2/c1)^2 < 3/4", k2)
        return cls(poisson=(1 - 2 * k2) / (2 * (1 - k2)))

    # -- nondimensional constants used by the scheme ----------------------------------------------------------
    @property
    def k2(self) -> float:
        """(c2/c1)^2 = mu / (lambda + 2 mu)."""
        nu = self.poisson
        return (1 - 2 * nu) / (2 * (1 - nu))

    @property
    def mu(self) -> float:
        return self.k2

    @property
    def lam(self) -> float:
        return 1.0 - 2.0 * self.k2

    @property
    def c2(self) -> float:
        """Shear speed in units of c1."""
        return math.sqrt(self.k2)


@dataclass(frozen=True)
class Plate:
    """The body ``0 <= y <= H`` (H is the unit of length). ``bottom`` is the condition at y = H:
    ``clamped`` (u = 0), ``free`` (traction-free) or ``halfspace`` (no bottom: H is then only a reference
    length and the depth is sized by causality)."""

    bottom: str = "clamped"
    thickness: float = 1.0  # SI metres when the material is SI; only sets the scales

    def __post_init__(self):
        _require(self.bottom in BOTTOMS, "bottom", " | ".join(BOTTOMS), self.bottom)
        _require(_finite(self.thickness) and self.thickness > 0, "thickness", "H > 0", self.thickness)


@dataclass(frozen=True)
class AbsorbingLayer:
    """A damping layer that ends the domain instead of causality sizing: the exact region is
    ``x <= extent`` (and, for a half-space, depth ``<= extent``), beyond it a layer of ``width`` where the
    equations carry a damping ``gamma(d) u_t`` growing as ``gamma_max (d / width)^2`` (d: distance into the
    layer; corners add). ``gamma_max = 3 ln(1 / reflection) / (2 width)`` (c1 = 1): a normally incident P wave
    crossing the layer and back is damped by ``reflection``, shear waves more. The layer ends on the far-field
    condition of the quasi-static field on an axisymmetric half-space (u, w decaying like 1/R, as Boussinesq's
    field: ``far_field_edge``), on a fixed edge otherwise (plane strain, where a line load's static field
    grows like log r, and plates). The defaults (width 4 H, reflection 0.3: weak damping, whose own gradient
    reflects less of the long waves of a slow impact) were the best measured by ``benchmarks/absorbing_layer.py``
    (docs/performance.md). For long runs, where a causality-sized domain would grow like (c1 t_end)^2.
    Lengths in H."""

    extent: float = 3.0
    width: float = 4.0
    reflection: float = 0.3

    def __post_init__(self):
        _require(_finite(self.extent) and 0 < self.extent <= 1e4, "absorbing.extent", "0 < x/H <= 1e4", self.extent)
        _require(_finite(self.width) and 0 < self.width <= 1e4, "absorbing.width", "0 < width/H <= 1e4", self.width)
        _require(_finite(self.reflection) and 0 < self.reflection < 1, "absorbing.reflection", "0 < R < 1",
                 self.reflection)

    @property
    def gamma_max(self) -> float:
        return 1.5 * math.log(1.0 / self.reflection) / self.width


@dataclass(frozen=True)
class PressureLoad:
    """A prescribed normal surface pressure ``sigma_yy(x, 0, t) = -amplitude * q(x) * f(t)``, with the
    smooth profile q(s) = (1 - (s/half_width)^2)^4 on |s| < half_width and the C3 ramp f(t) rising from 0 to 1
    over ``rise_time`` (``analytic.load_profile``, ``analytic.smooth_ramp``): Lamb's problem, smoothed.

    ``amplitude`` > 0 presses into the plate (compressive normal stress). Nondimensional units.
    """

    half_width: float = 0.5
    rise_time: float = 0.5
    amplitude: float = 1.0e-3

    def __post_init__(self):
        _require(_finite(self.half_width) and self.half_width > 0, "half_width", "> 0", self.half_width)
        _require(_finite(self.rise_time) and self.rise_time > 0, "rise_time", "> 0", self.rise_time)
        _require(_finite(self.amplitude) and self.amplitude != 0, "amplitude", "nonzero", self.amplitude)

    def profile(self, s):
        from .analytic import load_profile

        return load_profile(s, self.half_width)

    def ramp(self, t: float) -> float:
        from .analytic import smooth_ramp

        return float(smooth_ramp(t, self.rise_time))


@dataclass(frozen=True)
class Indenter:
    """A rigid indenter, symmetric about x = 0 (or the axis): its lower surface is at height ``height(x)`` above
    its tip, so the prescribed face displacement in contact is f(x, t) = p(t) - height(x).

    ``wedge`` (plane strain) and ``cone`` (axisymmetric): height = |x| tan_theta (eqs. 11, 12);
    ``sphere``: R0 - sqrt(R0^2 - x^2) (eq. 13); ``paraboloid``: x^2 / (2 R0) (eq. 14), with R0 = ``radius``;
    ``flat``: a flat-ended cylindrical punch of radius ``radius``; ``profile``: a table of points (x, height) with
    height(0) = 0 and increasing x, interpolated linearly (a user-given symmetric profile). Lengths in H.
    """

    shape: str = "paraboloid"
    tan_theta: float = 0.1
    radius: float = 5.0
    profile: tuple | None = None

    def __post_init__(self):
        _require(self.shape in SHAPES, "shape", " | ".join(SHAPES), self.shape)
        if self.shape in ("wedge", "cone"):
            _require(_finite(self.tan_theta) and 0 < self.tan_theta <= 10, "tan_theta", "0 < tan(theta) <= 10",
                     self.tan_theta)
        if self.shape in ("sphere", "paraboloid", "flat"):
            _require(_finite(self.radius) and 0 < self.radius <= 1e6, "radius", "0 < R/H <= 1e6", self.radius)
        if self.shape == "profile":
            import numpy as np

            pts = np.asarray(self.profile if self.profile is not None else [], dtype=np.float64)
            ok = pts.ndim == 2 and pts.shape[0] >= 2 and pts.shape[1] == 2 and np.all(np.isfinite(pts))
            _require(bool(ok), "profile", "a table of at least two (x, height) points", self.profile)
            _require(bool(pts[0, 0] == 0 and pts[0, 1] == 0 and np.all(np.diff(pts[:, 0]) > 0)
                          and np.all(pts[:, 1] >= 0)), "profile",
                     "points starting at (0, 0) with increasing x and height >= 0", self.profile)

    def height(self, x):
        """Height of the indenter surface above its tip at lateral position(s) x."""
        import numpy as np

        x = np.abs(np.asarray(x, dtype=np.float64))
        if self.shape in ("wedge", "cone"):
            return x * self.tan_theta
        if self.shape == "paraboloid":
            return x * x / (2.0 * self.radius)
        if self.shape == "sphere":
            r = self.radius
            return np.where(x <= r, r - np.sqrt(np.maximum(r * r - x * x, 0.0)), _FAR)
        if self.shape == "flat":
            return np.where(x <= self.radius, 0.0, _FAR)
        pts = np.asarray(self.profile, dtype=np.float64)
        return np.where(x <= pts[-1, 0], np.interp(x, pts[:, 0], pts[:, 1]), _FAR)

    def intersection(self, penetration: float) -> float:
        """S0: the half-width where the undeformed face meets the indenter at penetration p (the paper's first
        guess of the contact edge)."""
        import numpy as np

        if penetration <= 0:
            return 0.0
        if self.shape in ("wedge", "cone"):
            return penetration / self.tan_theta
        if self.shape == "paraboloid":
            return math.sqrt(2.0 * self.radius * penetration)
        if self.shape == "sphere":
            r = self.radius
            return math.sqrt(max(r * r - (r - penetration) ** 2, 0.0)) if penetration < r else r
        if self.shape == "flat":
            return self.radius
        pts = np.asarray(self.profile, dtype=np.float64)
        return float(np.interp(penetration, pts[:, 1], pts[:, 0])) if penetration < pts[-1, 1] else float(pts[-1, 0])


@dataclass(frozen=True)
class Drive:
    """How the indenter moves: at the constant speed ``velocity`` (V/c1; p = V t); along a given penetration
    history ``law`` (a function p(t) of c1 t/H with p(0) = 0); or, with ``mass`` (m / (rho H^3)), as a rigid body
    that hits the plate at ``velocity`` and obeys m p'' = F (eq. 8)."""

    velocity: float = 0.05
    mass: float | None = None
    law: Callable[[float], float] | None = None

    def __post_init__(self):
        _require(_finite(self.velocity) and 0 < self.velocity < 1.0, "velocity", "0 < V/c1 < 1", self.velocity)
        if self.mass is not None:
            _require(_finite(self.mass) and self.mass > 0, "mass", "m/(rho H^3) > 0", self.mass)
        if self.law is not None:
            _require(callable(self.law), "law", "a function p(t)", self.law)
            _require(self.mass is None, "mass", "None with a prescribed penetration law", self.mass)
            p0 = self.law(0.0)
            _require(_finite(p0) and abs(p0) < 1e-12, "law", "a function with p(0) = 0", p0)

    @property
    def impact(self) -> bool:
        return self.mass is not None

    def penetration(self, t: float) -> float:
        """Prescribed p(t) (not for an impact, whose p comes from the equation of motion)."""
        return float(self.law(t)) if self.law is not None else self.velocity * t


FACE_SOLVES = ("auto", "direct", "sweeps")


@dataclass(frozen=True)
class Numerics:
    """Resolution and solver controls.

    ``cells_per_h``: grid cells per H (>= 4). ``cfl``: time step as a fraction of the stability limit
    (0 < cfl <= 1); or give ``dt`` explicitly (refused above the limit). ``face_solve``: how the surface
    conditions are solved at each time level: ``direct`` (block-tridiagonal cyclic reduction, exact to rounding),
    ``sweeps`` (the paper's red-black Gauss-Seidel to a tolerance), or ``auto`` (the default: the faster of the
    two where measured, ``solver.face_solve_for``: the sweeps for float32 on a CUDA device where the faces have
    more nodes than the one block of the direct solve holds, below ``solver.DIRECT_FROM_FLOAT32`` grid points,
    else direct).
    ``boundary_tol``: relative tolerance of the sweeps; ``boundary_max_sweeps``: a solve that needs more is an
    error (both only with ``face_solve = 'sweeps'``).
    """

    cells_per_h: int = 40
    cfl: float = 0.9
    dt: float | None = None
    precision: str = "float64"
    device: str = "auto"
    boundary_tol: float | None = None  # default: 1e-12 (float64) or 1e-6 (float32)
    boundary_max_sweeps: int | None = None  # default 500
    face_solve: str = "auto"

    def __post_init__(self):
        _require(
            isinstance(self.cells_per_h, int) and 4 <= self.cells_per_h <= 100000,
            "cells_per_h",
            "an integer 4 ... 100000",
            self.cells_per_h,
        )
        _require(_finite(self.cfl) and 0 < self.cfl <= 1.0, "cfl", "0 < cfl <= 1", self.cfl)
        if self.dt is not None:
            _require(_finite(self.dt) and self.dt > 0, "dt", "dt > 0", self.dt)
        _require(self.precision in PRECISIONS, "precision", " | ".join(PRECISIONS), self.precision)
        _require(self.device in ("auto", "cpu", "cuda") or self.device.startswith("cuda:"), "device",
                 "auto | cpu | cuda | cuda:N", self.device)
        if self.boundary_tol is not None:
            _require(_finite(self.boundary_tol) and 0 < self.boundary_tol < 1e-2, "boundary_tol",
                     "0 < tol < 1e-2", self.boundary_tol)
        if self.boundary_max_sweeps is not None:
            _require(isinstance(self.boundary_max_sweeps, int) and self.boundary_max_sweeps >= 1,
                     "boundary_max_sweeps", "an integer >= 1", self.boundary_max_sweeps)
        _require(self.face_solve in FACE_SOLVES, "face_solve", " | ".join(FACE_SOLVES), self.face_solve)
        if self.face_solve != "sweeps":
            for name in ("boundary_tol", "boundary_max_sweeps"):  # the direct solve has no tolerance or sweeps
                _require(getattr(self, name) is None, name, "only with face_solve = 'sweeps' (the direct solve "
                         "is exact; 'auto' picks per device)", getattr(self, name))

    @property
    def h(self) -> float:
        return 1.0 / self.cells_per_h

    @property
    def tolerance(self) -> float:
        if self.boundary_tol is not None:
            return self.boundary_tol
        return 1e-12 if self.precision == "float64" else 1e-6

    @property
    def max_sweeps(self) -> int:
        return self.boundary_max_sweeps if self.boundary_max_sweeps is not None else 500


@dataclass(frozen=True)
class Problem:
    """A complete scene for the elastodynamic plate solver.

    ``observe``: the surface region ``0 <= x <= observe`` (x/H; r/H when axisymmetric) whose answer must be
    exact up to ``t_end``; the lateral extent (and a half-space's depth) are sized from it by causality.
    ``symmetric``: plane strain only: simulate ``x >= 0`` with mirror symmetry at x = 0 (the load must be
    symmetric) instead of the full width. ``absorbing``: end the domain with a damping layer
    (:class:`AbsorbingLayer`) instead of sizing it by causality.
    """

    material: Material = field(default_factory=lambda: Material(poisson=0.25))
    plate: Plate = field(default_factory=Plate)
    geometry: str = "axisymmetric"
    t_end: float = 2.0
    observe: float = 1.0
    load: PressureLoad | None = None
    numerics: Numerics = field(default_factory=Numerics)
    symmetric: bool = True
    indenter: Indenter | None = None
    drive: Drive | None = None
    absorbing: AbsorbingLayer | None = None

    def __post_init__(self):
        _require(self.geometry in GEOMETRIES, "geometry", " | ".join(GEOMETRIES), self.geometry)
        if self.absorbing is not None:
            _require(self.absorbing.extent >= self.observe, "absorbing.extent", f">= observe ({self.observe})",
                     self.absorbing.extent)
            _require(self.symmetric, "symmetric", "True with an absorbing layer", self.symmetric)
        _require(_finite(self.t_end) and 0 < self.t_end <= 1e4, "t_end", "0 < c1 t/H <= 1e4", self.t_end)
        _require(_finite(self.observe) and 0 < self.observe <= 1e4, "observe", "0 < x/H <= 1e4", self.observe)
        if self.geometry == "axisymmetric":
            _require(self.symmetric, "symmetric", "True for axisymmetric geometry", self.symmetric)
        if self.load is not None:
            _require(self.load.half_width <= self.observe, "load.half_width",
                     f"<= observe ({self.observe})", self.load.half_width)
        if self.indenter is not None:
            _require(self.drive is not None, "drive", "a Drive when an indenter is given", self.drive)
            _require(self.load is None, "load", "None when an indenter is given (the contact sets the face)",
                     self.load)
            _require(self.symmetric, "symmetric", "True with an indenter (contact grows from x = 0)",
                     self.symmetric)
            if self.indenter.shape == "wedge":
                _require(self.geometry == "plane", "geometry", "plane for a wedge", self.geometry)
            if self.indenter.shape == "cone":
                _require(self.geometry == "axisymmetric", "geometry", "axisymmetric for a cone", self.geometry)

    @property
    def source_extent(self) -> float:
        """Largest |x| at which the surface is loaded (for an indenter: the observed region, which must hold the
        contact)."""
        if self.indenter is not None:
            return self.observe
        return self.load.half_width if self.load is not None else 0.0

