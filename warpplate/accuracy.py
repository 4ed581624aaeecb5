"""Choosing the resolution for a requested error instead of a grid: two coarse pilot runs and the observed
convergence of the scheme.

The error measured is that of the force history, max_t |F_N(t) - F(t)| / max |F| (F the converged answer). It
converges at first order in h (the contact edge moves by whole nodes; ``benchmarks/speed_vs_error.py`` measures
orders 1.1-1.4 for the sphere impact), so the model is e(N) = C / N with N the cells per H. Two pilots at N1 and
N2 = 2 N1 give max |F_N1 - F_N2| = C (1/N1 - 1/N2) if both errors have one sign (the usual case, and the
conservative one: errors of opposite signs make the difference larger than C (1/N1 - 1/N2), so C is
over-estimated). The resolution is the smallest N with C / N <= tolerance; after the run, the same model between
the run and the finer pilot gives an a-posteriori estimate.
"""

from __future__ import annotations

import dataclasses
import math
import time
from dataclasses import dataclass

import numpy as np

__all__ = ["ResolutionChoice", "resolution_for", "force_difference"]

ORDER = 1.0


@dataclass(frozen=True)
class ResolutionChoice:
    cells_per_h: int
    predicted_error: float  # C / N at the chosen N
    constant: float  # C of e(N) = C / N
    pilots: tuple[int, int]
    pilot_history: object  # the finer pilot's ContactRun (for the a-posteriori estimate)
    pilot_seconds: float

    def a_posteriori(self, run) -> float:
        """The error estimate of a run at ``cells_per_h`` (a ContactRun, or a ContactHistory) from its
        difference with the finer pilot."""
        n1, n2 = self.pilots[1], self.cells_per_h
        if n2 == n1:
            return self.predicted_error
        if not hasattr(run, "force"):
            run = _History(run.column("time"), run.column("force"))
        d = force_difference(self.pilot_history, run)
        return d / abs(1.0 / n1 - 1.0 / n2) / n2


@dataclass(frozen=True)
class _History:
    time: np.ndarray
    force: np.ndarray


def force_difference(a, b) -> float:
    """max_t |F_a(t) - F_b(t)| / max |F_b|, b interpolated to a's times over their common span."""
    t_end = min(a.time[-1], b.time[-1])
    keep = a.time <= t_end
    fb = np.interp(a.time[keep], b.time, b.force)
    return float(np.abs(a.force[keep] - fb).max() / max(np.abs(b.force).max(), 1e-300))


def resolution_for(problem, tolerance: float, *, pilot: int = 10, max_cells: int = 1000,
                   stop_at_separation: bool = False) -> ResolutionChoice:
    """The cells per H that bring the force history's error to ``tolerance`` (relative to max |F|), from pilots
    at ``pilot`` and 2 ``pilot`` cells per H."""
    from .scenes import run_contact

    if not (math.isfinite(tolerance) and 0 < tolerance < 1):
        raise ValueError(f"accuracy = {tolerance!r} is out of range: allowed 0 < accuracy < 1 (relative error "
                         f"of the force history)")
    t0 = time.perf_counter()
    runs = []
    cells = (pilot, 2 * pilot)
    for n in cells:
        p = dataclasses.replace(problem, numerics=dataclasses.replace(problem.numerics, cells_per_h=n, dt=None))
        runs.append(run_contact(p, stop_at_separation=stop_at_separation)[0])
    d = force_difference(runs[0], runs[1])
    c = d / (1.0 / cells[0] - 1.0 / cells[1])
    need = max(cells[1], int(math.ceil(c / tolerance - 1e-9)))
    if need > max_cells:
        raise ValueError(f"accuracy = {tolerance!r} is out of range for this scene: it needs about {need} cells/H "
                         f"(pilots at {cells[0]} and {cells[1]} differ by {d:.2e} of max |F|, so the error is about "
                         f"{c:.3g} / cells_per_h); allowed accuracy >= {c / max_cells:.2e} (<= {max_cells} cells/H)")
    return ResolutionChoice(cells_per_h=need, predicted_error=c / need, constant=c, pilots=cells,
                            pilot_history=runs[1], pilot_seconds=time.perf_counter() - t0)
