"""``warpplate``: run a scene and report. The CLI parses, builds the problem, calls the library and prints; the
physics lives in :mod:`warpplate`, the outputs in :mod:`warpplate.output`.

Exit codes: 0 done; 1 the run failed (the solver gave up); 2 bad input (one line naming the parameter and what
is allowed; no file left behind); 130 interrupted by Ctrl-C (the recording and CSV of the steps done are kept).
"""

from __future__ import annotations

import math
import os
import sys
from enum import Enum
from pathlib import Path
from typing import Optional

import typer

app = typer.Typer(
    name="warpplate",
    no_args_is_help=True,
    rich_markup_mode="rich",
    pretty_exceptions_show_locals=False,
    context_settings={"help_option_names": ["-h", "--help"]},
    help="Dynamic indentation and impact of elastic plates by rigid bodies (explicit finite differences in "
         "NVIDIA Warp). Units are nondimensional: lengths in H (plate thickness), time in H/c1, stress in "
         "lambda+2mu, force as the paper's Table I (negative in compression).",
)


class Case(str, Enum):
    sphere = "sphere"
    cone = "cone"
    wedge = "wedge"


class Bottom(str, Enum):
    clamped = "clamped"
    free = "free"
    halfspace = "halfspace"


class Geometry(str, Enum):
    plane = "plane"
    axisymmetric = "axisymmetric"


class Precision(str, Enum):
    float32 = "float32"
    float64 = "float64"


class FaceSolve(str, Enum):
    auto = "auto"
    direct = "direct"
    sweeps = "sweeps"


class DeviceName(str, Enum):
    auto = "auto"
    cpu = "cpu"
    cuda = "cuda"


BAD_INPUT = 2
INTERRUPTED = 130
MIN_CONTACT_CELLS = 4  # cells across the expected contact radius S0 = intersection(V t_end)

# library parameter name -> CLI option (so a library ValueError names the option the user typed)
OPTION_OF = {
    "case": "--case", "bottom": "--bottom", "t_end": "--t-end", "cells_per_h": "--cells-per-h",
    "velocity": "--velocity", "poisson": "--poisson", "radius": "--radius", "tan_theta": "--tan-theta",
    "mass": "--mass", "thickness": "--thickness", "observe": "--observe", "cfl": "--cfl", "dt": "--dt",
    "boundary_tol": "--boundary-tol", "boundary_max_sweeps": "--boundary-max-sweeps", "device": "--device",
    "face_solve": "--face-solve",
    "precision": "--precision", "record": "--record", "csv": "--csv", "profile_every": "--profile-every",
    "field_every": "--field-every", "exact_sphere": "--exact-sphere", "stop_at_separation": "--stop-at-separation",
    "accuracy": "--accuracy", "absorbing": "--absorbing", "absorbing.extent": "--absorbing",
}
# scene-file keys and their types (the same names as the options, with underscores or dashes)
SCENE_TYPES = {
    "case": str, "bottom": str, "t_end": float, "cells_per_h": int, "velocity": float, "poisson": float,
    "radius": float, "tan_theta": float, "mass": float, "thickness": float, "observe": float, "cfl": float,
    "dt": float, "boundary_tol": float, "boundary_max_sweeps": int, "face_solve": str, "device": str,
    "precision": str,
    "record": str, "csv": str, "profile_every": int, "field_every": int, "exact_sphere": bool,
    "stop_at_separation": bool, "accuracy": float, "absorbing": float,
}
CHOICES = {"case": Case, "bottom": Bottom, "device": DeviceName, "precision": Precision, "face_solve": FaceSolve}


class BadInput(Exception):
    """Bad user input: one line naming the parameter and what is allowed; exit code 2."""


def _fail(message: str, code: int = BAD_INPUT):
    typer.secho(f"error: {message}", fg=typer.colors.RED, err=True)
    raise typer.Exit(code)


def _from_library(err: ValueError) -> str:
    """A library ValueError ("name = value is out of range: allowed ...") prefixed with the CLI option."""
    msg = str(err)
    name = msg.split(" ", 1)[0]
    return f"{OPTION_OF[name]}: {msg}" if name in OPTION_OF else msg


def _version(value: bool):
    if value:
        from warpplate import __version__

        typer.echo(f"warpplate {__version__}")
        raise typer.Exit()


@app.callback()
def main(version: bool = typer.Option(False, "--version", "-V", callback=_version, is_eager=True,
                                      help="Show the version and exit.")):
    """warpplate: [bold]simulate[/bold] a paper case, list the [bold]cases[/bold], [bold]replay[/bold] a
    recording, or run the [bold]lamb[/bold] verification scene. `warpplate COMMAND --help` for each."""


# -- scene assembly (parsing only: the physics is in warpplate.scenes / warpplate.problem) ------------------------
def read_scene_file(path: Path) -> dict:
    """The parameters of a TOML scene file, checked for known keys and types (BadInput otherwise)."""
    import tomllib

    where = f"--scene {path}"
    try:
        with open(path, "rb") as fh:
            raw = tomllib.load(fh)
    except FileNotFoundError:
        raise BadInput(f"{where}: no such file: allowed a readable TOML file") from None
    except OSError as err:
        raise BadInput(f"{where}: cannot be read ({err.strerror}): allowed a readable TOML file") from None
    except tomllib.TOMLDecodeError as err:
        raise BadInput(f"{where}: malformed TOML ({err}): allowed key = value lines, e.g. poisson = 0.25") from None
    if isinstance(raw.get("scene"), dict) and len(raw) == 1:
        raw = raw["scene"]  # a [scene] table is accepted too
    out = {}
    for key, value in raw.items():
        name = key.replace("-", "_")
        if name not in SCENE_TYPES:
            raise BadInput(f"{where}: unknown key {key!r}: allowed {', '.join(SCENE_TYPES)}")
        want = SCENE_TYPES[name]
        ok = (isinstance(value, bool) if want is bool else
              isinstance(value, int) and not isinstance(value, bool) if want is int else
              isinstance(value, (int, float)) and not isinstance(value, bool) if want is float else
              isinstance(value, str))
        if not ok:
            kind = {bool: "true or false", int: "an integer", float: "a number", str: "a string"}[want]
            raise BadInput(f"{where}: {name} = {value!r}: allowed {kind}")
        if name in CHOICES:
            allowed = [c.value for c in CHOICES[name]]
            if value not in allowed:
                raise BadInput(f"{where}: {name} = {value!r}: allowed {' | '.join(allowed)}")
        out[name] = float(value) if want is float else value
    return out


def default_observe(indenter, drive, t_end: float) -> float:
    """The observed (exact) surface region: as ``warpplate.scenes.paper_case`` sizes it, 1.25 times the
    indenter's intersection with the undeformed face at p = V t_end (at least 0.5 H)."""
    return max(0.5, 1.25 * indenter.intersection(drive.velocity * t_end))


def build_problem(params: dict):
    """The Problem of ``params`` (the merged options): the paper's case, with the given values replaced."""
    import dataclasses

    from warpplate.problem import Drive, Material, Numerics, Plate
    from warpplate.scenes import paper_case

    case = params["case"]
    t_end = params.get("t_end", 5.0)
    cells = params.get("cells_per_h", 40)
    base = paper_case(case, params.get("bottom", "clamped"), cells_per_h=cells, t_end=t_end,
                      exact_sphere=params.get("exact_sphere", False), precision=params.get("precision", "float64"),
                      device=params.get("device", "auto"))
    for name, only in (("radius", "sphere"), ("tan_theta", "cone | wedge")):
        if params.get(name) is not None and case not in only:
            raise BadInput(f"{OPTION_OF[name]} = {params[name]!r} does not apply to the {case} case: allowed "
                           f"only with --case {only}")
    ind = base.indenter
    if params.get("radius") is not None:
        ind = dataclasses.replace(ind, radius=params["radius"])
    if params.get("tan_theta") is not None:
        ind = dataclasses.replace(ind, tan_theta=params["tan_theta"])
    material = base.material
    if params.get("poisson") is not None:
        material = Material(poisson=params["poisson"])
    mass = base.drive.mass
    if params.get("mass") is not None:
        mass = params["mass"]
    elif case == "sphere" and params.get("radius") is not None:
        mass = params["radius"] ** 3  # the paper's sphere: density 3 rho / (4 pi), so m = rho R0^3
    drive = Drive(velocity=params.get("velocity", base.drive.velocity), mass=mass)
    plate = Plate(bottom=base.plate.bottom, thickness=params.get("thickness", base.plate.thickness))
    numerics = Numerics(cells_per_h=cells, cfl=params.get("cfl", base.numerics.cfl), dt=params.get("dt"),
                        precision=base.numerics.precision, device=base.numerics.device,
                        face_solve=params.get("face_solve", base.numerics.face_solve),
                        boundary_tol=params.get("boundary_tol"), boundary_max_sweeps=params.get("boundary_max_sweeps"))
    observe = params.get("observe")
    if observe is None:
        observe = default_observe(ind, drive, base.t_end)
    absorbing = None
    if params.get("absorbing") is not None:
        from warpplate.problem import AbsorbingLayer

        absorbing = AbsorbingLayer(extent=params["absorbing"])
    return dataclasses.replace(base, material=material, plate=plate, indenter=ind, drive=drive,
                               numerics=numerics, observe=observe, absorbing=absorbing)


def check_resolution(problem) -> None:
    """Refuse a grid with fewer than MIN_CONTACT_CELLS cells across the expected contact radius."""
    s0 = problem.indenter.intersection(problem.drive.velocity * problem.t_end)
    cells = s0 * problem.numerics.cells_per_h
    if cells < MIN_CONTACT_CELLS:
        need = math.ceil(MIN_CONTACT_CELLS / s0 - 1e-9) if s0 > 0 else None
        allowed = f"--cells-per-h >= {need}" if need else "a longer --t-end or a faster --velocity"
        raise BadInput(
            f"--cells-per-h = {problem.numerics.cells_per_h} is too coarse to resolve the contact: the expected "
            f"contact radius S0 = {s0:.3g} H (the indenter meeting the undeformed face at p = V t_end) spans "
            f"{cells:.2g} cells; allowed {allowed} ({MIN_CONTACT_CELLS} cells across the contact)")


def scene_summary(problem, params: dict) -> dict:
    """Every parameter of the scene, flat (logged as the recording's static values)."""
    ind, dr, num = problem.indenter, problem.drive, problem.numerics
    return {
        "case": params["case"], "bottom": problem.plate.bottom, "geometry": problem.geometry,
        "shape": ind.shape, "radius": ind.radius if ind.shape in ("sphere", "paraboloid") else None,
        "tan_theta": ind.tan_theta if ind.shape in ("cone", "wedge") else None,
        "velocity": dr.velocity, "mass": dr.mass, "poisson": problem.material.poisson, "k2": problem.material.k2,
        "thickness": problem.plate.thickness, "t_end": problem.t_end, "observe": problem.observe,
        "cells_per_h": num.cells_per_h, "cfl": num.cfl, "precision": num.precision,
        "face_solve": num.face_solve,
        "boundary_tol": num.tolerance if num.face_solve == "sweeps" else None,
        "boundary_max_sweeps": num.max_sweeps if num.face_solve == "sweeps" else None,
        "absorbing": problem.absorbing.extent if problem.absorbing is not None else None,
    }


# -- simulate -----------------------------------------------------------------------------------------------------
@app.command()
def simulate(
    case: Optional[Case] = typer.Option(None, "--case", case_sensitive=False, show_default=False,
                                        help="The paper's case (default sphere): sphere (impact of a rigid sphere, "
                                        "axisymmetric), cone (axisymmetric, constant speed), wedge (plane strain, "
                                        "constant speed)."),
    bottom: Optional[Bottom] = typer.Option(None, "--bottom", case_sensitive=False, show_default=False,
                                            help="Condition at the plate's bottom (default clamped): clamped "
                                            "(u = 0), free (traction-free) or halfspace (no bottom)."),
    t_end: Optional[float] = typer.Option(None, "--t-end", show_default=False,
                                          help="End time c1 t/H, > 0 (default 5)."),
    cells_per_h: Optional[int] = typer.Option(None, "--cells-per-h", show_default=False,
                                              help="Grid cells per plate thickness H, 4 ... 100000 (default 40); "
                                              f"at least {MIN_CONTACT_CELLS} cells must span the expected contact "
                                              "radius."),
    velocity: Optional[float] = typer.Option(None, "--velocity", show_default=False,
                                             help="Indenter speed V/c1, 0 < V < 1: the impact speed (sphere) or the "
                                             "constant speed (default: sphere 0.05; cone 0.06 c2 = 0.0346; wedge "
                                             "0.05 c2 = 0.0274)."),
    poisson: Optional[float] = typer.Option(None, "--poisson", show_default=False,
                                            help="Poisson's ratio nu, -1 < nu < 0.5 (default: sphere 0.25, i.e. "
                                            "(c1/c2)^2 = 3; cone 0.25; wedge 0.2857, i.e. (c2/c1)^2 = 0.3). "
                                            "--velocity stays V/c1 when nu changes."),
    radius: Optional[float] = typer.Option(None, "--radius", show_default=False,
                                           help="Sphere radius R0/H, > 0 (sphere only; default 5)."),
    tan_theta: Optional[float] = typer.Option(None, "--tan-theta", show_default=False,
                                              help="Slope tan(theta) of the cone or wedge flank, 0 < tan <= 10 "
                                              "(cone and wedge only; default 0.1)."),
    mass: Optional[float] = typer.Option(None, "--mass", show_default=False,
                                         help="Indenter mass m/(rho H^3), > 0: makes the run an impact (default: "
                                         "sphere R0^3, a sphere of density 3 rho/(4 pi) as in the paper; cone and "
                                         "wedge: none, constant speed). Plane strain: per unit length."),
    exact_sphere: Optional[bool] = typer.Option(None, "--exact-sphere/--paraboloid", show_default=False,
                                                help="Sphere profile: the exact sphere or its paraboloid "
                                                "approximation x^2/(2 R0) (default, as the paper)."),
    thickness: Optional[float] = typer.Option(None, "--thickness", show_default=False,
                                              help="Plate thickness H in metres, > 0 (default 1). Sets only the SI "
                                              "length scale: results are in units of H."),
    observe: Optional[float] = typer.Option(None, "--observe", show_default=False,
                                            help="Surface region r/H that is kept exact (the domain is sized from it "
                                            "by causality) and must hold the contact (default 1.25 x the "
                                            "intersection at p = V t_end, at least 0.5)."),
    cfl: Optional[float] = typer.Option(None, "--cfl", show_default=False,
                                        help="Time step as a fraction of the stability limit, 0 < cfl <= 1 "
                                        "(default 0.9)."),
    dt: Optional[float] = typer.Option(None, "--dt", show_default=False,
                                       help="Explicit time step c1 dt/H, > 0 and at most the stability limit "
                                       "(default: from --cfl)."),
    face_solve: Optional[FaceSolve] = typer.Option(None, "--face-solve", case_sensitive=False, show_default=False,
                                                   help="How the surface conditions are solved each step: direct "
                                                   "(block-tridiagonal cyclic reduction, exact), sweeps (the "
                                                   "paper's red-black Gauss-Seidel to a tolerance) or auto (the "
                                                   "default: sweeps for float32 on a GPU where the faces outgrow "
                                                   "the direct solve's one block, below 39e6 grid points; else "
                                                   "direct)."),
    boundary_tol: Optional[float] = typer.Option(None, "--boundary-tol", show_default=False,
                                                 help="With --face-solve sweeps: relative tolerance of the "
                                                 "sweeps, 0 < tol < 1e-2 (default 1e-12 float64, 1e-6 float32)."),
    boundary_max_sweeps: Optional[int] = typer.Option(None, "--boundary-max-sweeps", show_default=False,
                                                      help="With --face-solve sweeps: most sweeps per solve, >= 1 "
                                                      "(default 500)."),
    stop_at_separation: Optional[bool] = typer.Option(None, "--stop-at-separation/--run-to-end",
                                                      show_default=False,
                                                      help="End an impact when the indenter leaves the face "
                                                      "(default: run to --t-end)."),
    device: Optional[DeviceName] = typer.Option(None, "--device", case_sensitive=False, show_default=False,
                                                help="auto (a GPU if there is one; default), cpu or cuda."),
    precision: Optional[Precision] = typer.Option(None, "--precision", case_sensitive=False, show_default=False,
                                                  help="Floating-point precision (default float64)."),
    record: Optional[Path] = typer.Option(None, "--record", show_default=False,
                                          help="Rerun recording to write, a .rrd path (default "
                                          "recordings/<case>-<bottom>.rrd). Replay: warpplate replay PATH."),
    no_record: bool = typer.Option(False, "--no-record", help="Write no recording."),
    csv: Optional[Path] = typer.Option(None, "--csv", show_default=False,
                                       help="Also write a per-step table, a .csv path: columns step, t, "
                                       "penetration, velocity, force, contact_radius, contact_nodes, trials, "
                                       "sweeps, outcome."),
    scene: Optional[Path] = typer.Option(None, "--scene", show_default=False,
                                         help="TOML file of parameters, keys named like the options (t_end = 2.0, "
                                         "cells_per_h = 20, case = \"cone\", ...). Options given on the command "
                                         "line win."),
    profile_every: Optional[int] = typer.Option(None, "--profile-every", show_default=False,
                                                help="Steps between recorded surface profiles, energies and "
                                                "outlines, >= 1 (default: about 40 per run)."),
    field_every: Optional[int] = typer.Option(None, "--field-every", show_default=False,
                                              help="Steps between recorded stress-field images, >= 1 (default: "
                                              "about 20 per run)."),
    accuracy: Optional[float] = typer.Option(None, "--accuracy", show_default=False,
                                             help="Ask for an error level instead of a grid: the relative error "
                                             "of the force history, 0 < accuracy < 1 (e.g. 1e-2). Two coarse "
                                             "pilot runs (10 and 20 cells/H) measure the first-order convergence "
                                             "and the run uses the cells/H that reach it; not with "
                                             "--cells-per-h."),
    absorbing: Optional[float] = typer.Option(None, "--absorbing", show_default=False,
                                              help="End the domain with an absorbing layer (width 4 H) from "
                                              "x = EXTENT (and depth EXTENT on a half-space), >= --observe, "
                                              "instead of sizing it by causality: for long runs (an impact "
                                              "through separation); on an axisymmetric half-space it ends on "
                                              "the far-field condition (docs/performance.md)."),
    quiet: bool = typer.Option(False, "--quiet", "-q", help="No progress bar."),
):
    """Run one of the paper's cases (default: the sphere impact on a clamped plate, 40 cells/H, to c1 t/H = 5),
    record it for the Rerun viewer and print a summary.

    Every parameter defaults to the paper's case; a --scene file overrides the defaults and the command line overrides the file. Units: lengths H, time c1 t/H, stress lambda+2mu, force as the paper's Table I (negative in compression).

    Exit codes: 0 done, 1 the solver failed (after a blow-up the recording and CSV of the steps done are kept), 2 bad input (nothing written), 130 interrupted by Ctrl-C (the recording and CSV of the steps done are kept).
    """  # noqa: E501
    given = {k: v for k, v in dict(
        case=case, bottom=bottom, t_end=t_end, cells_per_h=cells_per_h, velocity=velocity, poisson=poisson,
        radius=radius, tan_theta=tan_theta, mass=mass, exact_sphere=exact_sphere, thickness=thickness,
        observe=observe, cfl=cfl, dt=dt, face_solve=face_solve, boundary_tol=boundary_tol,
        boundary_max_sweeps=boundary_max_sweeps,
        stop_at_separation=stop_at_separation, device=device, precision=precision, record=record, csv=csv,
        profile_every=profile_every, field_every=field_every, accuracy=accuracy,
        absorbing=absorbing).items() if v is not None}
    given = {k: (v.value if isinstance(v, Enum) else v) for k, v in given.items()}
    try:
        params = read_scene_file(scene) if scene is not None else {}
        params.update(given)
        params.setdefault("case", "sphere")
        params.setdefault("bottom", "clamped")
        for name in ("profile_every", "field_every"):
            if params.get(name) is not None and params[name] < 1:
                raise BadInput(f"{OPTION_OF[name]} = {params[name]!r} is out of range: allowed an integer >= 1")
        acc = params.get("accuracy")
        if acc is not None and not (math.isfinite(acc) and 0 < acc < 1):
            raise BadInput(f"--accuracy = {acc!r} is out of range: allowed 0 < accuracy < 1 (the relative error of "
                           f"the force history)")
        if acc is not None and params.get("cells_per_h") is not None:
            raise BadInput(f"--accuracy = {params['accuracy']!r} together with --cells-per-h = "
                           f"{params['cells_per_h']!r}: allowed one of them")
        try:
            problem = build_problem(params)
            choice = None
            if params.get("accuracy") is not None:
                choice = choose_resolution(problem, params)
                problem = build_problem({**params, "cells_per_h": choice.cells_per_h})
        except ValueError as err:
            raise BadInput(_from_library(err)) from None
        check_resolution(problem)
        rec_path = None
        if not no_record:
            rec_path = Path(params.get("record") or Path("recordings") / f"{params['case']}-{params['bottom']}.rrd")
        csv_path = Path(params["csv"]) if params.get("csv") else None
        if rec_path is not None and csv_path is not None and rec_path.resolve() == csv_path.resolve():
            raise BadInput("--csv: the same path as --record: allowed a different file")
    except BadInput as err:
        _fail(str(err))
    _run_and_report(problem, params, rec_path, csv_path, quiet, choice)


def choose_resolution(problem, params):
    """The cells/H for --accuracy (warpplate.accuracy), pilots at 10 (or the coarsest allowed) and twice that."""
    from warpplate.accuracy import resolution_for

    s0 = problem.indenter.intersection(problem.drive.velocity * problem.t_end)
    pilot = max(10, math.ceil(MIN_CONTACT_CELLS / s0 - 1e-9) if s0 > 0 else 10)
    typer.echo(f"--accuracy {params['accuracy']:g}: pilot runs at {pilot} and {2 * pilot} cells/H ...")
    choice = resolution_for(problem, params["accuracy"], pilot=pilot,
                            stop_at_separation=bool(params.get("stop_at_separation")))
    typer.echo(f"  force-history error ~ {choice.constant:.3g} / (cells/H) (first order, from the pilots, "
               f"{choice.pilot_seconds:.1f} s): {choice.cells_per_h} cells/H, predicted "
               f"{choice.predicted_error:.2e}")
    return choice


def _run_and_report(problem, params, rec_path, csv_path, quiet, choice=None):
    from warpplate.output.atomic import check_writable, remove_created

    created = []
    try:
        for path, suffix, opt in ((rec_path, ".rrd", "--record"), (csv_path, ".csv", "--csv")):
            if path is not None:
                created += check_writable(path, suffix, opt)
        from warpplate.solver import Solver

        solver = Solver(problem)
    except ValueError as err:
        remove_created(created)
        _fail(_from_library(err))
    except KeyboardInterrupt:
        remove_created(created)
        typer.secho("interrupted before the run started: nothing written", fg=typer.colors.YELLOW, err=True)
        raise typer.Exit(INTERRUPTED)

    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

    from warpplate.output.runner import run_with_outputs

    n_steps = solver.n_steps
    every = max(1, n_steps // 200)
    progress = Progress(TextColumn("[bold]{task.description}"), BarColumn(), MofNCompleteColumn(),
                        TextColumn("c1 t/H {task.fields[t]:.3f}"), TimeRemainingColumn(),
                        console=Console(stderr=True), disable=quiet, transient=True)
    task = progress.add_task(f"{params['case']}-{problem.plate.bottom}", total=n_steps, t=0.0)

    def on_step(n, total):
        if n % every == 0 or n == total:
            progress.update(task, completed=n, t=n * solver.dt)

    typer.echo(f"{params['case']} on a {problem.plate.bottom} plate: {solver.grid.nx} x {solver.grid.ny} nodes, "
               f"{n_steps} steps, {problem.numerics.precision} on {solver.device}")
    try:
        with progress:
            result = run_with_outputs(problem, record=rec_path, csv=csv_path, scene=scene_summary(problem, params),
                                      on_step=on_step, stop_at_separation=bool(params.get("stop_at_separation")),
                                      profile_every=params.get("profile_every"),
                                      field_every=params.get("field_every"), solver=solver)
    except ValueError as err:
        remove_created(created)
        _fail(_from_library(err))
    except Exception as err:  # the solver gave up (not converged, contact outside the observed region, NaN)
        remove_created(created)
        _fail(f"the run failed: {type(err).__name__}: {err}", code=1)
    for line in summary_lines(result):
        typer.echo(line)
    if choice is not None and result.status == "completed":
        typer.echo(f"estimated force-history error: {choice.a_posteriori(result.history):.2e} of max |F| "
                   f"(a posteriori, against the {choice.pilots[1]} cells/H pilot; asked {params['accuracy']:g})")
    outputs = [str(p) for p in (result.record, result.csv) if p is not None]
    if result.status == "blew up":
        typer.secho(f"error: the solution blew up: {result.failure}; "
                    + (f"{' and '.join(outputs)} hold the {result.steps} steps done" if outputs else "nothing written"),
                    fg=typer.colors.RED, err=True)
        raise typer.Exit(1)
    if result.status == "interrupted":
        done = result.steps
        t = result.history[-1].time if result.history else 0.0
        typer.secho(f"interrupted after step {done} of {n_steps} (c1 t/H = {t:.4g}); "
                    + (f"{' and '.join(outputs)} hold the {done} steps done" if outputs else "nothing written"),
                    fg=typer.colors.YELLOW, err=True)
        raise typer.Exit(INTERRUPTED)
    if result.record is not None:
        typer.echo(f"recording: {result.record}  (view: warpplate replay {result.record})")
    if result.csv is not None:
        typer.echo(f"table: {result.csv}")


def summary_lines(result) -> list[str]:
    """The end-of-run summary: peak force, contact radius, tension, rebound, work done, face solve, domain."""
    import numpy as np

    from warpplate.simulation import face_solve_line

    h = result.history
    lines = []
    if h:
        force, radius, t = h.column("force"), h.column("contact_radius"), h.column("time")
        k = int(np.argmin(force))  # compression is negative: the peak is the most negative force
        lines.append(f"peak force P = {force[k]:.5g} at c1 t/H = {t[k]:.4g}")
        j = int(np.argmax(radius))
        lines.append(f"largest contact radius a/H = {radius[j]:.4g} at c1 t/H = {t[j]:.4g}")
    val, r, tt = result.max_tension
    if np.isfinite(val) and val > 0:
        lines.append(f"largest tensile radial surface stress sigma_rr = {val:.4g} (lambda+2mu) at r/H = {r:.4g}, "
                     f"c1 t/H = {tt:.4g}")
    else:
        lines.append("no tensile radial surface stress")
    gone = []
    if h:
        trials, released, outcome = h.column("trials"), h.column("released"), h.column("outcome")
        chatter = int(np.sum(outcome == "chatter"))
        rings = int(np.sum((h.column("zones") > 1) | (h.column("inner_radius") > 0)))
        lines.append(f"contact-edge iteration: trials per step mean {trials.mean():.2f}, max {trials.max()}; "
                     f"{int((released > 0).sum())} steps released {int(released.sum())} contact nodes in tension; "
                     f"{rings} steps with a ring or several zones; {chatter} chatter steps")
        gone = np.nonzero(outcome == "separated")[0]
    if len(gone):
        v0 = result.solver.problem.drive.velocity
        lines.append(f"indenter separated at c1 t/H = {h[int(gone[0])].time:.4g}; rebound velocity dp/dt = "
                     f"{h[-1].velocity:.4g} c1 (restitution {-h[-1].velocity / v0:.3f})")
    elif result.solver.problem.drive.impact:
        lines.append("the indenter did not separate before the end of the run")
    s = result.solver
    rate = result.steps / result.wall_seconds if result.wall_seconds > 0 else float("inf")
    lines.append(f"steps {result.steps} of {s.n_steps} (dt = {s.dt:.4g}, stability limit {s.dt_limit:.4g}); "
                 f"wall {result.wall_seconds:.2f} s, {rate:.0f} steps/s on {s.device}")
    sweeps = s.sweeps or [0]
    lines.append(face_solve_line(s.face_solve, float(np.mean(sweeps)), int(max(sweeps))))
    lines.append(f"domain: {s.grid.reason}")
    return lines


# -- cases --------------------------------------------------------------------------------------------------------
@app.command()
def cases():
    """List the paper's cases with their parameters (the defaults of `warpplate simulate`)."""
    from warpplate.scenes import CASES, paper_case

    for name in CASES:
        p = paper_case(name)
        ind, dr, m = p.indenter, p.drive, p.material
        shape = (f"{ind.shape} R0/H = {ind.radius:g}" if ind.shape in ("sphere", "paraboloid")
                 else f"{ind.shape} tan(theta) = {ind.tan_theta:g}")
        drive = (f"impact at V/c1 = {dr.velocity:.4g}, m/(rho H^3) = {dr.mass:.4g}" if dr.impact
                 else f"constant speed V/c1 = {dr.velocity:.4g} (V/c2 = {dr.velocity / m.c2:.3g})")
        typer.echo(f"{name:7s} {p.geometry:12s} {shape}; {drive}; nu = {m.poisson:.4g} ((c2/c1)^2 = {m.k2:.4g}); "
                   f"t_end = {p.t_end:g}, {p.numerics.cells_per_h} cells/H; bottoms: clamped | free | halfspace")


# -- replay -------------------------------------------------------------------------------------------------------
WEB_HINT = "rerun --web-viewer --bind 127.0.0.1 {path}  (then open http://127.0.0.1:9090, e.g. through an SSH tunnel)"


def _has_display() -> bool:
    if sys.platform != "linux":
        return True
    return any(os.environ.get(k) for k in ("DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"))


@app.command()
def replay(
    path: Path = typer.Argument(..., show_default=False, help="A recording written by `warpplate simulate` (.rrd)."),
    web: bool = typer.Option(False, "--web", help="Serve the web viewer on 127.0.0.1 instead of opening a "
                             "window (for machines without a display)."),
    port: int = typer.Option(9090, "--port", min=1, max=65535, help="Port of the web viewer (with --web)."),
):
    """Open a recording in the Rerun viewer (the layout is stored in the file).

    Without a display, use --web, or run: rerun --web-viewer --bind 127.0.0.1 PATH and open http://127.0.0.1:9090 (through an SSH tunnel from a remote machine).
    """  # noqa: E501
    import subprocess

    if path.suffix.lower() != ".rrd" or not path.is_file():
        _fail(f"PATH = {str(path)!r} is not a recording: allowed an existing .rrd file")
    if not web and not _has_display():
        typer.echo("no display here (DISPLAY / WAYLAND_DISPLAY unset): serve the web viewer instead with")
        typer.echo("  warpplate replay --web " + str(path))
        typer.echo("or")
        typer.echo("  " + WEB_HINT.format(path=path))
        raise typer.Exit(1)
    cmd = [sys.executable, "-m", "rerun"]
    if web:
        cmd += ["--web-viewer", "--bind", "127.0.0.1", "--web-viewer-port", str(port)]
        typer.echo(f"serving the web viewer at http://127.0.0.1:{port} (Ctrl-C to stop)")
    cmd.append(str(path))
    try:
        rc = subprocess.call(cmd)
    except KeyboardInterrupt:
        rc = 0
    if rc != 0 and not web:
        typer.echo("the viewer did not start; where there is no display use: " + WEB_HINT.format(path=path),
                   err=True)
    raise typer.Exit(rc)


# -- lamb (verification) ------------------------------------------------------------------------------------------
@app.command()
def lamb(
    geometry: Geometry = typer.Option(Geometry.axisymmetric, "--geometry", help="plane (line load, plane strain) "
                                      "or axisymmetric (disc load)."),
    t_end: float = typer.Option(2.0, "--t-end", help="End time c1 t/H (> 0)."),
    cells_per_h: int = typer.Option(40, "--cells-per-h", help="Grid cells per H (4 or more)."),
    poisson: float = typer.Option(0.25, "--poisson", help="Poisson's ratio nu, -1 < nu < 0.5."),
    device: DeviceName = typer.Option(DeviceName.auto, "--device", help="auto (a GPU if present), cpu or cuda."),
    precision: Precision = typer.Option(Precision.float64, "--precision", help="Floating-point precision."),
):
    """Verification: Lamb's problem (a smooth pressure on a half-space) against the exact Cagniard-de Hoop
    solution; prints the surface-displacement error at receivers, the work done and the domain simulated."""
    from warpplate.scenes import lamb_problem, run_lamb

    try:
        problem = lamb_problem(geometry.value, poisson=poisson, cells_per_h=cells_per_h, t_end=t_end,
                               precision=precision.value, device=device.value)
        cmp, summary = run_lamb(problem, t_first=min(0.1, 0.5 * t_end))
    except ValueError as err:
        _fail(_from_library(err))
    typer.echo(f"Lamb's problem, {geometry.value}, nu = {poisson}, {cells_per_h} cells/H, {precision.value}")
    typer.echo("surface displacement w(x, 0, t) against the exact solution, relative to max |w|:")
    typer.echo("   x/H   " + "  ".join(f"{x:8.3f}" for x in cmp.receivers))
    err = abs(cmp.computed - cmp.exact).max(axis=0) / abs(cmp.exact).max()
    typer.echo("   error " + "  ".join(f"{e:8.2e}" for e in err))
    typer.echo(f"max relative error {cmp.error():.3e}; leaving out |t - x/c_R| < 0.3: {cmp.error(0.3):.3e}")
    for line in summary.lines():
        typer.echo(line)


def run() -> None:
    """Console entry point: a usage error (unknown option, a value outside its choices) becomes one line naming
    the parameter and what is allowed, with exit code 2, like every other bad input."""
    import sys

    usage_error = typer.BadParameter.__mro__[1]  # click's UsageError (Typer vendors click)
    try:
        code = app(standalone_mode=False)
    except usage_error as err:
        typer.secho(f"error: {err.format_message()}", fg=typer.colors.RED, err=True)
        sys.exit(2)
    sys.exit(code if isinstance(code, int) else 0)


if __name__ == "__main__":
    run()
