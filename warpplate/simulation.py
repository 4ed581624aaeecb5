"""The simulation: owns the time loop, the output schedules and the writers."""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from typing import Callable, Protocol

import numpy as np

from .solver import Solver

__all__ = ["Simulation", "IterationInterval", "SurfaceHistory", "FaceMonitor", "RunSummary", "SolutionBlewUp"]


class SolutionBlewUp(RuntimeError):
    """The displacement became NaN or infinite, or an impact's energy grew beyond its initial value."""


def _likely_cause(s: Solver) -> str:
    p = s.problem
    return (f"likely causes: the time step (dt = {s.dt:.4g} is {s.dt / s.dt_limit:.3f} of the stability limit), "
            f"the resolution ({p.numerics.cells_per_h} cells/H), or a parameter outside what was tested "
            f"(nu = {p.material.poisson:.4g}" + (f", V/c1 = {p.drive.velocity:.4g}" if p.drive else "") + ")")


@dataclass(frozen=True)
class IterationInterval:
    """Fires every ``every`` steps (and at the last step)."""

    every: int = 1

    def __post_init__(self):
        if not (isinstance(self.every, int) and self.every >= 1):
            raise ValueError(f"every = {self.every!r} is out of range: allowed an integer >= 1")

    def __call__(self, step: int, last: bool) -> bool:
        return last or step % self.every == 0


class Writer(Protocol):
    schedule: Callable[[int, bool], bool]

    def write(self, solver: Solver) -> None: ...


@dataclass
class SurfaceHistory:
    """Records the top-surface displacement w(x_i, 0, t) at chosen nodes (all by default)."""

    nodes: np.ndarray | None = None
    schedule: Callable[[int, bool], bool] = field(default_factory=IterationInterval)
    times: list = field(default_factory=list)
    values: list = field(default_factory=list)

    def write(self, solver: Solver) -> None:
        row = solver.state.w[0].numpy()  # (the face row only: on CUDA one row copied, not the field)
        self.times.append(solver.state.time)
        self.values.append(np.array(row if self.nodes is None else row[self.nodes], dtype=np.float64))

    def sample(self, t: np.ndarray) -> np.ndarray:
        """w at times t (linear interpolation between recorded steps), shape (len(t), n_nodes)."""
        times = np.array([0.0] + self.times)
        vals = np.vstack([np.zeros_like(self.values[0])] + self.values)
        return np.stack([np.interp(t, times, vals[:, k]) for k in range(vals.shape[1])], axis=1)


class FaceMonitor:
    """Writer: the top-face profiles (``Solver.face_profiles``) of the steps in ``keep_steps`` or every
    ``keep_every`` steps, and of the last step (``profiles``, ``step``). (The largest tensile sigma_rr of every
    step is in the contact history: ``contact.peak_tension``.)"""

    def __init__(self, keep_steps=(), keep_every: int | None = None):
        self.keep_steps, self.keep_every = set(keep_steps), keep_every
        self.step, self.profiles = -1, None
        self.kept_steps, self.kept = [], {}

    def schedule(self, step: int, last: bool) -> bool:
        return last or step in self.keep_steps or bool(self.keep_every and step % self.keep_every == 0)

    def write(self, solver: Solver) -> None:
        prof = solver.face_profiles()
        n = solver.state.step
        self.step, self.profiles = n, prof
        if n in self.keep_steps or (self.keep_every and n % self.keep_every == 0):
            self.kept_steps.append(n)
            for name, a in prof.items():
                self.kept.setdefault(name, []).append(a)


def face_solve_line(face_solve: str, sweeps_mean: float, sweeps_max: int) -> str:
    """How the surface conditions were solved, for a run's summary."""
    if face_solve == "sweeps":
        return f"surface Gauss-Seidel sweeps per step: mean {sweeps_mean:.1f}, max {sweeps_max}"
    return "surface conditions solved directly (block cyclic reduction)"


@dataclass(frozen=True)
class RunSummary:
    steps: int
    time: float
    wall_seconds: float
    sweeps_mean: float  # the sweeps' (face_solve = "sweeps"; the direct solve has none)
    sweeps_max: int
    face_solve: str
    device: str
    grid: str
    dt: float
    dt_limit: float

    def lines(self) -> list[str]:
        rate = self.steps / self.wall_seconds if self.wall_seconds > 0 else math.inf
        return [
            f"steps {self.steps} to c1 t/H = {self.time:.4g} (dt = {self.dt:.4g}, stability limit {self.dt_limit:.4g})",
            face_solve_line(self.face_solve, self.sweeps_mean, self.sweeps_max),
            f"wall {self.wall_seconds:.2f} s, {rate:.0f} steps/s on {self.device}",
            f"domain: {self.grid}",
        ]


class Simulation:
    """Runs ``solver`` to ``problem.t_end``, calling each writer whose schedule fires after a step.

    ``check_every``: steps between checks for blow-up (one host read each): the displacement must stay finite and
    the energy bounded, by more than ``energy_growth``: in an impact the total (plate + indenter) by the initial
    (1/2) m V^2 (energy can only leave the indenter, never be created); under a prescribed punch the plate's energy
    by the work done on it (plus one step's work, the resolution of the scheme's work identity). A failed check raises
    :class:`SolutionBlewUp` naming the step, the time and the likely cause.
    """

    energy_growth = 0.05

    def __init__(self, solver: Solver, writers: list | tuple = (), check_every: int = 50,
                 on_step: Callable[[int, int], None] | None = None, stop_at_separation: bool = False):
        self.solver = solver
        self.writers = list(writers)
        self.check_every = check_every
        self.on_step = on_step
        if stop_at_separation:
            solver.contact.stop_at_separation()

    def _check(self, n: int) -> None:
        s = self.solver
        where = f"at step {n} (c1 t/H = {s.state.time:.4g})"
        if not s.finite():  # (on the device: the host reads one flag, not the fields)
            raise SolutionBlewUp(f"the displacement is not finite {where}; {_likely_cause(s)}")
        c = s.contact
        if c is None or not c.history:
            return
        last = c.history[-1]
        plate = last.plate_kinetic + last.plate_strain  # the whole body, logged by the step ...
        if not np.isfinite(plate):  # ... or, where the solver does not log energy, computed now
            plate = s.energy()["total"] * c.mirror_factor
        if c.drive.impact:  # energy can only leave the indenter, never be created
            total, bound = plate + last.indenter_kinetic, 0.5 * c.drive.mass * c.drive.velocity**2
            what = "the impact energy"
        else:  # the plate holds the work done on it, to within about one step's work
            total = plate
            bound = last.work + abs(last.force * (c.p - c.p_prev))
            what = "the work done by the punch"
        if not total <= (1.0 + self.energy_growth) * bound:
            raise SolutionBlewUp(f"the energy grew to {total / bound:.3g} times {what} {where}; "
                                 f"{_likely_cause(s)}")

    def _steps_to_event(self, n: int, n_steps: int) -> int:
        """Steps from level n to the next at which something happens: a check, a writer's schedule, the last
        step (at most LOG_ROWS: the device log's length)."""
        from .solver import LOG_ROWS

        for j in range(1, min(LOG_ROWS, n_steps - n) + 1):
            m = n + j
            if m == n_steps or m % self.check_every == 0 or any(w.schedule(m, False) for w in self.writers):
                return j
        return min(LOG_ROWS, n_steps - n)

    def run(self) -> RunSummary:
        """Steps to t_end, or until the device stops (a requested stop at separation). The host reads the device
        log only at checks and where a writer fires."""
        s = self.solver
        n_steps = s.n_steps
        t0 = time.perf_counter()
        first = n = s.state.step
        while n < n_steps:
            steps = self._steps_to_event(n, n_steps)
            s.advance(steps)  # (in graphs of several steps where the device captures the step)
            n += steps
            last = n == n_steps or s.stopped  # (known at once on the CPU, at the next read on CUDA)
            fire = [w for w in self.writers if w.schedule(n, last)]
            if n % self.check_every == 0 or last or fire:
                s.sync()
                n = s.state.step
                last = last or s.stopped
                self._check(n)
                for w in self.writers:
                    if w in fire or (last and w.schedule(n, True)):
                        w.write(s)
            if self.on_step is not None:
                self.on_step(n, n_steps)
            if last:
                break
        s.sync()
        sweeps = s.sweeps[first:]
        wall = time.perf_counter() - t0
        return RunSummary(
            steps=s.state.step, time=s.state.time, wall_seconds=wall,
            sweeps_mean=float(np.mean(sweeps)) if sweeps else 0.0, sweeps_max=int(max(sweeps, default=0)),
            face_solve=s.face_solve, device=str(s.device), grid=s.grid.reason, dt=s.dt,
            dt_limit=s.dt_limit,
        )
