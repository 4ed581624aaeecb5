"""Run a contact problem with its outputs: the surface-tension tracker (always), the Rerun recording and the CSV
table (each optional), with files written atomically and a readable partial result after Ctrl-C."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path

from .table import write_history_csv

__all__ = ["RunResult", "run_with_outputs"]


@dataclass
class RunResult:
    """What a run produced. ``status``: ``completed``, ``interrupted`` or ``blew up``; ``history``: the contact steps
    done; ``failure``: the blow-up message."""

    status: str
    solver: object
    history: object  # warpplate.contact.ContactHistory (a sequence of ContactStep)
    summary: object | None  # warpplate.simulation.RunSummary (None when interrupted)
    wall_seconds: float
    max_tension: tuple
    record: Path | None = None
    csv: Path | None = None
    logged: dict = field(default_factory=dict)
    failure: str = ""

    @property
    def steps(self) -> int:
        return len(self.history)


def run_with_outputs(problem, *, record: str | Path | None = None, csv: str | Path | None = None,
                     scene: dict | None = None, on_step=None, stop_at_separation: bool = False,
                     profile_every: int | None = None, field_every: int | None = None, solver=None) -> RunResult:
    """Run ``problem`` (a contact problem) with a :class:`~warpplate.simulation.FaceMonitor`, a :class:`RecordingWriter` to ``record``
    and the per-step table to ``csv``. Any exception removes the partial files and propagates, except
    ``KeyboardInterrupt``: then the recording and the CSV of the steps done are completed and renamed into place,
    and the result has ``status == "interrupted"``; likewise a blow-up (:class:`SolutionBlewUp`), with
    ``status == "blew up"`` and the message in ``failure``."""
    from warpplate.contact import peak_tension
    from warpplate.simulation import FaceMonitor, Simulation, SolutionBlewUp
    from warpplate.solver import Solver

    writer = None
    solver = solver or Solver(problem)
    solver.log_energy = True  # energies and work in the CSV, every step
    try:
        tracker = FaceMonitor()
        writers = [tracker]
        if record is not None:
            from .recording import RecordingWriter

            writer = RecordingWriter(record, solver, scene=scene, profile_every=profile_every,
                                     field_every=field_every, faces=tracker)
            writers.append(writer)
        t0 = time.perf_counter()
        status, summary, failure = "completed", None, ""
        try:
            summary = Simulation(solver, writers, on_step=on_step, stop_at_separation=stop_at_separation).run()
        except KeyboardInterrupt:
            status = "interrupted"
        except SolutionBlewUp as err:  # keep what was computed, readable, and say why
            status, failure = "blew up", str(err)
        wall = time.perf_counter() - t0
        if status == "interrupted":
            solver.sync()  # the steps the device finished before the interrupt
        history = solver.contact.history
        rec_path = csv_path = None
        if writer is not None:
            rec_path = writer.close("completed" if status == "completed"
                                    else f"{status} after step {len(history)}")
        if csv is not None:
            csv_path = write_history_csv(csv, history)
        return RunResult(status=status, solver=solver, history=history, summary=summary, wall_seconds=wall,
                         max_tension=peak_tension(history), record=rec_path, csv=csv_path,
                         logged=writer.logged if writer is not None else {}, failure=failure)
    except BaseException:
        if writer is not None:
            writer.abort()
        raise
