"""The grid, sized by causality: the smallest domain whose edges cannot affect the observed surface in time.

Nodes ``x_i = x0 + i h`` (i = 0 .. nx-1) and ``y_j = j h`` (j = 0 .. ny-1), h = H / cells_per_h. With
``mirror`` the node i = 0 lies on the axis (axisymmetric) or the symmetry plane x = 0 (symmetric plane strain),
else x0 = -L and the full width is simulated.

Sizing (c1 = 1 is the fastest physical speed). A wave leaving a loaded point x_s <= X_s and reflected by the far
edge x = L reaches an observed point x_o <= X_o after travelling (L - x_s) + (L - x_o) >= 2 L - X_s - X_o, so the
observed region is exact until t_end when L >= (t_end + X_s + X_o) / 2. A half-space's artificial bottom at
depth D returns a reflection after at least 2 D, so D >= t_end / 2. Both get a margin of ``MARGIN_CELLS`` cells
for the stencil's reach (the scheme's numerical signal is exponentially small ahead of c1 t). A float32 mirror
grid gets one cell more where that makes nx even (the march then takes two columns a thread).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .problem import Problem

__all__ = ["Grid", "MARGIN_CELLS"]

MARGIN_CELLS = 6


@dataclass(frozen=True)
class Grid:
    nx: int
    ny: int
    h: float
    x0: float
    mirror: bool
    axisymmetric: bool
    reason: str = ""

    @classmethod
    def for_problem(cls, problem: Problem) -> "Grid":
        n = problem.numerics
        h = n.h
        margin = MARGIN_CELLS * h
        xs, xo, t = problem.source_extent, problem.observe, problem.t_end
        lateral = max(xo + margin, 0.5 * (t + xs + xo) + margin)
        lateral_why = f"max(observe + margin, (c1 t_end + load extent {xs:.3g} + observe {xo:.3g}) / 2 + margin)"
        layer = problem.absorbing
        if layer is not None:
            lateral = layer.extent + margin + layer.width
            lateral_why = f"exact region {layer.extent:.3g} + margin + absorbing layer {layer.width:.3g}"
        if problem.plate.bottom == "halfspace" and layer is not None:
            depth = layer.extent + margin + layer.width
            depth_why = f"half-space depth {depth:.4g} H = exact region + margin + absorbing layer"
        elif problem.plate.bottom == "halfspace":
            depth = max(0.5 * t + margin, 4 * h)
            depth_why = f"half-space depth {depth:.4g} H = c1 t_end / 2 + {MARGIN_CELLS} cells"
        else:
            depth = 1.0
            depth_why = f"plate thickness H ({problem.plate.bottom} bottom)"
        ny = int(round(depth / h)) + 1 if problem.plate.bottom != "halfspace" else int(math.ceil(depth / h)) + 1
        ncell = int(math.ceil(lateral / h))
        mirror = problem.symmetric
        if mirror and n.precision == "float32" and ncell % 2 == 0:  # one cell more: an even number of columns, on
            ncell += 1  # which float32's march takes two columns a thread (``Solver.interior_pairs``)
            lateral_why += ", one cell more for an even nx (float32)"
        if mirror:
            nx, x0 = ncell + 1, 0.0
        else:
            nx, x0 = 2 * ncell + 1, -ncell * h
        side = "0 <= x" if mirror else "|x|"
        reason = f"lateral {side} <= {ncell * h:.4g} H = {lateral_why}; {depth_why}; {nx} x {ny} nodes"
        return cls(nx=nx, ny=ny, h=h, x0=x0, mirror=mirror,
                   axisymmetric=problem.geometry == "axisymmetric", reason=reason)

    @property
    def shape(self) -> tuple[int, int]:
        return (self.ny, self.nx)

    @property
    def points(self) -> int:
        return self.nx * self.ny

    @property
    def x(self) -> np.ndarray:
        return self.x0 + self.h * np.arange(self.nx)

    @property
    def y(self) -> np.ndarray:
        return self.h * np.arange(self.ny)

    @property
    def lateral_extent(self) -> float:
        return self.x[-1]

    @property
    def depth(self) -> float:
        return self.y[-1]
