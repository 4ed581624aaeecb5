"""Named scenes: functions that build a configured problem, run it and compare it with theory."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from . import analytic
from .problem import Drive, Indenter, Material, Numerics, Plate, PressureLoad, Problem

__all__ = ["lamb_problem", "LambComparison", "run_lamb", "CASES", "paper_case", "ContactRun", "run_contact"]

# The paper's three applications (Figs. 2-4, Table I): material, geometry, indenter and drive.
CASES = {
    "wedge": dict(geometry="plane", k2=0.3, shape="wedge", tan_theta=0.1, speed_over_c2=0.05),
    "cone": dict(geometry="axisymmetric", poisson=0.25, shape="cone", tan_theta=0.1, speed_over_c2=0.06),
    "sphere": dict(geometry="axisymmetric", k2=1.0 / 3.0, shape="paraboloid", radius=5.0, velocity=0.05,
                   density_ratio=3.0 / (4.0 * np.pi)),
}


def paper_case(case: str, bottom: str = "clamped", *, cells_per_h: int = 40, t_end: float = 5.0,
               exact_sphere: bool = False, precision: str = "float64", device: str = "auto",
               observe: float | None = None) -> Problem:
    """One of the paper's cases: ``wedge`` ((c2/c1)^2 = 0.3, V/c2 = 0.05, tan theta = 0.1, plane strain),
    ``cone`` (nu = 1/4, V/c2 = 0.06, tan theta = 0.1) or ``sphere`` (R0/H = 5, V/c1 = 0.05, (c1/c2)^2 = 3, sphere
    density 3 rho / (4 pi) so m = rho R0^3; paraboloid profile unless ``exact_sphere``), on a ``clamped``,
    ``free`` or ``halfspace`` bottom. ``observe`` (the surface region that must be exact, which must hold the
    contact) defaults to 1.25 times the indenter's intersection with the undeformed face at p = V t_end."""
    if case not in CASES:
        raise ValueError(f"case = {case!r} is out of range: allowed {' | '.join(CASES)}")
    c = CASES[case]
    material = Material.from_speed_ratio(c["k2"]) if "k2" in c else Material(poisson=c["poisson"])
    if case == "sphere":
        shape = "sphere" if exact_sphere else "paraboloid"
        indenter = Indenter(shape, radius=c["radius"])
        mass = c["density_ratio"] * 4.0 / 3.0 * np.pi * c["radius"] ** 3  # = R0^3 in rho H^3
        drive = Drive(velocity=c["velocity"], mass=mass)
    else:
        indenter = Indenter(c["shape"], tan_theta=c["tan_theta"])
        drive = Drive(velocity=c["speed_over_c2"] * material.c2)
    if observe is None:
        observe = max(0.5, 1.25 * indenter.intersection(drive.velocity * t_end))
    return Problem(material=material, plate=Plate(bottom=bottom), geometry=c["geometry"], t_end=t_end,
                   observe=observe, indenter=indenter, drive=drive,
                   numerics=Numerics(cells_per_h=cells_per_h, precision=precision, device=device))


@dataclass(frozen=True)
class ContactRun:
    """A contact run's results: time series (one entry per step) and face profiles at the recorded steps."""

    problem: Problem
    x: np.ndarray  # face node positions (x/H or r/H)
    time: np.ndarray
    penetration: np.ndarray
    velocity: np.ndarray
    force: np.ndarray
    contact_radius: np.ndarray
    trials: np.ndarray
    sweeps: np.ndarray
    outcome: np.ndarray
    tension: np.ndarray
    overlap: np.ndarray
    zones: np.ndarray  # separate contact zones per step (1: one disc, strip or ring; more: several)
    inner_radius: np.ndarray  # innermost contact node per step (0: a disc or strip; > 0: a ring)
    released: np.ndarray  # contact nodes released in tension during each step's search
    profile_steps: np.ndarray
    profiles: dict  # name -> array (len(profile_steps), nx): sigma_yy, sigma_xx, sigma_tt, sigma_xy, w
    max_tension: tuple  # (largest tensile sigma_xx on the face, x, t) over every step

    @property
    def rebound_velocity(self) -> float | None:
        """dp/dt after the indenter left the face (negative: moving away), or None if it has not left."""
        gone = np.nonzero(self.outcome == "separated")[0]
        return float(self.velocity[-1]) if gone.size else None

    @property
    def edge_speed(self) -> np.ndarray:
        """dS/dt by central differences of the contact radius (a staircase at the grid scale)."""
        return np.gradient(self.contact_radius, self.time)

    def profile_at(self, t: float) -> dict:
        """The recorded face profiles nearest to time t."""
        k = int(np.argmin(np.abs(self.time[self.profile_steps - 1] - t)))
        return {name: a[k] for name, a in self.profiles.items()}


def run_contact(problem: Problem, profile_times=(), profile_every: int | None = None, solver=None,
                stop_at_separation: bool = False):
    """Run a contact problem; record face profiles at the steps nearest ``profile_times`` and every
    ``profile_every`` steps; with ``stop_at_separation`` an impact ends when the indenter leaves the face.
    Returns (ContactRun, RunSummary)."""
    from .contact import peak_tension
    from .simulation import FaceMonitor, Simulation
    from .solver import Solver

    solver = solver or Solver(problem)
    wanted = {max(1, min(solver.n_steps, int(round(t / solver.dt)))) for t in profile_times}
    faces = FaceMonitor(keep_steps=wanted, keep_every=profile_every)
    summary = Simulation(solver, [faces], stop_at_separation=stop_at_separation).run()
    h = solver.contact.history
    series = ("time", "penetration", "velocity", "force", "contact_radius", "trials", "sweeps", "outcome", "tension",
              "overlap", "zones", "inner_radius", "released")
    run = ContactRun(
        problem=problem, x=solver.grid.x.copy(), **{name: h.column(name).copy() for name in series},
        profile_steps=np.array(faces.kept_steps, dtype=int), profiles={k: np.array(v) for k, v in faces.kept.items()},
        max_tension=peak_tension(h),
    )
    return run, summary


def lamb_problem(geometry: str = "axisymmetric", *, poisson: float = 0.25, cells_per_h: int = 40,
                 t_end: float = 2.0, observe: float = 2.0, half_width: float = 0.5, rise_time: float = 0.5,
                 amplitude: float = 1.0e-3, precision: str = "float64", device: str = "auto") -> Problem:
    """Lamb's problem: a smoothly ramped, smoothly distributed normal pressure on a half-space (a strip of
    half-width ``half_width`` in plane strain, a disc of that radius axisymmetric), observed on the surface up to
    ``observe`` H until ``t_end``."""
    return Problem(
        material=Material(poisson=poisson),
        plate=Plate(bottom="halfspace"),
        geometry=geometry,
        t_end=t_end,
        observe=observe,
        load=PressureLoad(half_width=half_width, rise_time=rise_time, amplitude=amplitude),
        numerics=Numerics(cells_per_h=cells_per_h, precision=precision, device=device),
    )


@dataclass(frozen=True)
class LambComparison:
    """Surface displacement w(x, 0, t) of the solver against the exact solution at receivers x and times t."""

    receivers: np.ndarray
    times: np.ndarray
    computed: np.ndarray  # (len(times), len(receivers))
    exact: np.ndarray
    rayleigh_speed: float

    def error(self, exclude_rayleigh: float = 0.0) -> float:
        """max |computed - exact| / max |exact|, optionally leaving out |t - x / c_R| < exclude_rayleigh."""
        keep = np.abs(self.times[:, None] - self.receivers[None, :] / self.rayleigh_speed) >= exclude_rayleigh
        diff = np.where(keep, np.abs(self.computed - self.exact), 0.0)
        return float(diff.max() / np.abs(self.exact).max())


def run_lamb(problem: Problem, receivers=(0.0, 0.25, 0.5, 1.0, 1.5, 2.0), n_times: int = 24, t_first: float = 0.1):
    """Run a Lamb scene and compare with Lamb's (plane strain) or the point-load (axisymmetric, Pekeris)
    Cagniard-de Hoop solution integrated over the load. Returns (LambComparison, RunSummary)."""
    from .simulation import Simulation, SurfaceHistory
    from .solver import Solver

    load = problem.load
    receivers = np.asarray(receivers, dtype=np.float64)
    if load is None or problem.plate.bottom != "halfspace" or not problem.symmetric:
        raise ValueError("run_lamb needs a symmetric half-space problem with a PressureLoad (see lamb_problem)")
    if receivers.max() > problem.observe:
        raise ValueError(f"receivers up to {receivers.max()} H: allowed <= observe = {problem.observe}")
    solver = Solver(problem)
    nodes = np.rint(receivers / solver.grid.h).astype(int)
    history = SurfaceHistory(nodes=nodes)
    summary = Simulation(solver, [history]).run()
    times = np.linspace(t_first, problem.t_end, n_times)
    computed = history.sample(times)
    k2 = problem.material.k2
    oracle = analytic.lamb_line_load_w if problem.geometry == "plane" else analytic.lamb_disc_load_w
    x = nodes * solver.grid.h
    exact = np.stack([oracle(x, t, k2=k2, half_width=load.half_width, rise_time=load.rise_time,
                             p0=load.amplitude) for t in times])
    cmp = LambComparison(receivers=x, times=times, computed=computed, exact=exact,
                         rayleigh_speed=analytic.rayleigh_speed(k2))
    return cmp, summary
