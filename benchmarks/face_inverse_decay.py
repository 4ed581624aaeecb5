#!/usr/bin/env python
"""How fast the traction-free face system's inverse decays away from its diagonal: the premise of condensing a
wide face's traction-free tail out of the contact search (docs/performance.md, "Next, for wide faces").

The face solve's equations (one face, ``Solver.face_matrix`` from ``Solver._band``: F_s = body_s +
sum_{|d|<=1} dF_s/du_{s+d} u_{s+d} + dF_s/dw_{s+d} w_{s+d}, a block-tridiagonal system with 2 x 2 blocks, node by
node along the face) are assembled as a dense matrix K with every face node traction-free (u = 0 on the axis or
mirror; the last node fixed) and inverted. For a node i in the face's middle the script prints max over the 2 x 2
block of |(K^-1)_{i, i+m}| relative to the largest entry of the block at m = 0, for growing m, and the distance at
which it falls below 1e-16 and 1e-8 (float64 and float32 round-off): the half-band a banded product with the
inverse (or the margin of a window solved alone) needs to agree with the direct solve to rounding. Runs on the
CPU in seconds.

    python benchmarks/face_inverse_decay.py
"""

from __future__ import annotations

import dataclasses
import os
import sys

import numpy as np


def moving(solver) -> np.ndarray:
    """The unknowns of face 0 the solve moves, in ``face_matrix``'s order: those whose relaxation factor in the
    band is set (``Solver._edge_stencil`` leaves it zero on the fixed nodes and on u at the axis or mirror)."""
    from warpplate.kernels import surfaces as k

    band = solver._band.numpy()[0]
    return np.stack([band[:, k.RELAX_U] != 0, band[:, k.RELAX_W] != 0], axis=1).ravel()


def decay(solver) -> tuple[np.ndarray, int, int]:
    m, idx = solver.face_matrix(), np.flatnonzero(moving(solver))
    inv = np.zeros_like(m)
    inv[np.ix_(idx, idx)] = np.linalg.inv(m[np.ix_(idx, idx)])
    nx = m.shape[0] // 2
    i = nx // 2
    block = lambda a, b: np.abs(inv[2 * a:2 * a + 2, 2 * b:2 * b + 2]).max()  # noqa: E731
    ref = block(i, i)
    ratios = np.array([max(block(i, i + s), block(i, i - s)) / ref for s in range(min(i, nx - 1 - i))])
    below = lambda tol: int(np.argmax(ratios < tol)) if np.any(ratios < tol) else -1  # noqa: E731
    return ratios, below(1e-16), below(1e-8)


def main() -> int:
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), os.pardir))
    import warp as wp

    wp.config.quiet = True
    from warpplate.problem import Material
    from warpplate.scenes import lamb_problem, paper_case
    from warpplate.solver import Solver

    cases = [("sphere (nu = 1/4)", paper_case("sphere", "clamped", cells_per_h=40, device="cpu")),
             ("wedge, plane (c2^2/c1^2 = 0.3)", paper_case("wedge", "clamped", cells_per_h=40, device="cpu"))]
    for nu in (0.0, 0.25, 0.45, 0.49):
        p = lamb_problem("axisymmetric", cells_per_h=40, observe=4.0, device="cpu")
        cases.append((f"axisymmetric, nu = {nu}", dataclasses.replace(p, material=Material(poisson=nu))))
    print("face system K^-1, |block (i, i+m)| / |block (i, i)| at the face's middle node i")
    print(f"{'case':<32} {'nx':>5} {'m=1':>9} {'m=4':>9} {'m=16':>9} {'m=32':>9} | {'<1e-8 at m':>10} {'<1e-16 at m':>11}")
    for name, p in cases:
        s = Solver(p)
        r, f64, f32 = decay(s)
        cells = [f"{r[m]:9.2e}" if m < r.size else f"{'-':>9}" for m in (1, 4, 16, 32)]
        print(f"{name:<32} {s.grid.nx:>5} {' '.join(cells)} | {f32:>10} {f64:>11}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
