"""A :class:`~warpplate.simulation.Simulation` writer that records a contact run to a Rerun ``.rrd`` file.

One ``rerun.RecordingStream`` per run (never the global one), written to a hidden temporary sibling of the target
and renamed onto it by :meth:`RecordingWriter.close`; :meth:`RecordingWriter.abort` removes it. Timelines: ``step``
(sequence) and ``time`` (a duration timeline whose "seconds" are c1 t / H).

What is logged (entity paths):

- ``/contact/force``, ``/contact/radius``, ``/indenter/penetration``, ``/indenter/velocity``: every step, from the
  contact history, buffered and sent with ``send_columns`` every ``flush_every`` steps;
- ``/energy/{plate_kinetic, plate_strain, indenter_kinetic, total, work}``: every step, from the contact history
  when the solver logs energy (indenter_kinetic in an impact, work under a prescribed punch; plane strain values
  are for the full width, per unit length);
- ``/profiles/{sigma_zz, sigma_rr, sigma_rz, u_z}``: top-face profiles as line strips of points (r, value) (rerun
  stores the points as float32; the float64 values are in ``RecordingWriter.logged``), every ``profile_every`` steps (all buffered and sent in bulk with the scalars);
- ``/geometry/surface`` and ``/geometry/indenter``: the deformed face (r, u_z) and the indenter outline
  (r, p - height(r)), mirrored to r < 0, with z pointing down (into the plate), same cadence as the profiles;
- ``/fields/{sigma_zz, sigma_rr, sigma_rz, sigma_tt}``: stress fields as RGB images (a diverging colormap, blue
  compression, red tension, symmetric about 0, mirrored to r < 0) every ``field_every`` steps, with the colour scale
  max |sigma| on ``/field_scale/<name>``;
- static: ``/scene/parameters`` (every scene parameter, the grid and why, the time step, versions),
  ``/scene/description`` (markdown) and ``/geometry/plate`` (the simulated domain's outline).

Import of rerun happens here, so a run without a recording never loads it.
"""

from __future__ import annotations

import uuid
from pathlib import Path

import numpy as np

from .atomic import AtomicFile
from .blueprint import FIELDS, PROFILES, default_blueprint

__all__ = ["RecordingWriter", "diverging_rgb", "default_cadence"]


def default_cadence(n_steps: int) -> tuple[int, int, int]:
    """(profile_every, field_every, flush_every) for a run of ``n_steps``: about 32 profile samples, 20 field
    snapshots, and a columnar send every 64 steps (measured to keep the recording under 10% of the run at the
    default resolution)."""
    return max(1, n_steps // 32), max(1, n_steps // 20), 64


def _diverging_lut() -> np.ndarray:
    s = np.linspace(-1.0, 1.0, 256)[:, None]
    neg = np.array([33.0, 102.0, 172.0])
    pos = np.array([178.0, 24.0, 43.0])
    white = np.array([247.0, 247.0, 247.0])
    rgb = np.where(s < 0, white + np.abs(s) * (neg - white), white + s * (pos - white))
    return np.rint(rgb).astype(np.uint8)


_LUT = _diverging_lut()


def diverging_rgb(field: np.ndarray, scale: float, mirror: str | None = None) -> np.ndarray:
    """uint8 RGB image of ``field``: blue (-scale) through white (0) to red (+scale), 256 levels. ``mirror``:
    ``"even"`` or ``"odd"`` extends a field given on x >= 0 (last axis) to -x (odd: f(-x) = -f(x))."""
    if not scale > 0:
        idx = np.full(field.shape, 128, dtype=np.uint8)
    else:
        idx = np.rint(field * (127.5 / scale) + 127.5).clip(0, 255).astype(np.uint8)
    if mirror is not None:
        left = idx[..., :0:-1]
        idx = np.concatenate([255 - left if mirror == "odd" else left, idx], axis=-1)
    return _LUT[idx]


def _mirror(a: np.ndarray, odd: bool = False) -> np.ndarray:
    """Values on x >= 0 (last axis) extended to -x (odd: a(-x) = -a(x))."""
    left = a[..., :0:-1]
    return np.concatenate([-left if odd else left, a], axis=-1)


class RecordingWriter:
    """Record a contact run of ``solver`` to ``path`` (see the module docstring for what and when).

    ``scene``: the run's parameters (logged as static values); ``profile_every``, ``field_every``,
    ``flush_every``: cadences in steps (defaults from :func:`default_cadence`); ``faces``: a
    :class:`~warpplate.simulation.FaceMonitor` listed before this writer, whose face profiles are reused. After :meth:`close`,
    ``logged`` holds exactly what was sent (arrays by entity), for checks.
    """

    def __init__(self, path, solver, *, scene: dict | None = None, profile_every: int | None = None,
                 field_every: int | None = None, flush_every: int | None = None, recording_id: str | None = None,
                 faces=None):
        import rerun as rr

        if solver.contact is None:
            raise ValueError("RecordingWriter records contact runs: the problem has no indenter")
        self._rr = rr
        self.solver = solver
        self.faces = faces  # a FaceMonitor run before this writer: its profiles of this step are reused
        self.file = AtomicFile(path)
        pe, fe, ke = default_cadence(solver.n_steps)
        self.profile_every = int(profile_every or pe)
        self.field_every = int(field_every or fe)
        self.flush_every = int(flush_every or ke)
        for name in ("profile_every", "field_every", "flush_every"):
            v = getattr(self, name)
            if v < 1:
                raise ValueError(f"{name} = {v!r} is out of range: allowed an integer >= 1")
        problem = solver.problem
        grid = solver.grid
        contact = solver.contact
        self.impact = problem.drive.impact
        self.mass = problem.drive.mass
        self.energy_factor = contact.mirror_factor  # plane strain with a mirror: energy of the full width
        self.x = grid.x.copy()
        self._xm = _mirror(self.x, odd=True)
        self._sent = 0  # contact history entries already sent
        self._last = False
        self._closed = False
        self._buf = self._empty_buffers()
        self.logged = {k: [] for k in ("step", "time", "force", "radius", "penetration", "velocity")}
        self.logged.update({"profile_step": [], "profile_time": [], "plate_kinetic": [], "plate_strain": [],
                            "indenter_kinetic": [], "total": [], "work": [], "field_step": []})
        self.logged.update({f"profile_{k}": [] for k in PROFILES})
        self.rec = rr.RecordingStream("warpplate", recording_id=recording_id or str(uuid.uuid4()))
        self.rec.set_log_time_enabled(False)
        self.rec.save(str(self.file.tmp), default_blueprint=default_blueprint(self.impact))
        self._indenter_x = self._indenter_abscissa()
        self._log_static(scene or {})

    # -- Simulation writer protocol ---------------------------------------------------------------------------
    def schedule(self, step: int, last: bool) -> bool:
        self._last = last
        return (last or step % self.profile_every == 0 or step % self.field_every == 0
                or step % self.flush_every == 0)

    def write(self, solver) -> None:
        n = solver.state.step
        if self._last or n % self.profile_every == 0:
            self._sample_profiles(solver)
        if self._last or n % self.field_every == 0:
            self._log_fields(solver)
        if self._last or n % self.flush_every == 0:
            self.flush()

    # -- buffering and sending ---------------------------------------------------------------------------------
    def _empty_buffers(self):
        b = {k: [] for k in ("step", "time", "surface", "indenter")}
        b.update({k: [] for k in PROFILES})
        b.update({"field_step": [], "field_time": []})
        b.update({f"field_{k}": [] for k in FIELDS})
        b.update({f"scale_{k}": [] for k in FIELDS})
        return b

    def _sample_profiles(self, solver) -> None:
        c = solver.contact
        f = self.faces
        prof = f.profiles if f is not None and f.step == solver.state.step else solver.face_profiles()
        b = self._buf
        b["step"].append(solver.state.step)
        b["time"].append(solver.state.time)
        for name, (key, _) in PROFILES.items():
            b[name].append(prof[key])
        b["surface"].append(np.column_stack([self._xm, _mirror(prof["w"])]))
        xi = self._indenter_x
        b["indenter"].append(np.column_stack([xi, c.p - solver.problem.indenter.height(xi)]))

    def flush(self) -> None:
        """Send everything buffered (the contact history since the last flush, the sampled profiles)."""
        rr = self._rr
        rec = self.rec
        history = self.solver.contact.history
        if len(history) > self._sent:
            hist = lambda name: history.column(name)[self._sent:]  # noqa: E731
            steps = hist("step").astype(np.int64)
            times = hist("time").astype(np.float64)
            idx = [rr.TimeColumn("step", sequence=steps), rr.TimeColumn("time", duration=times)]
            cols = {"force": ("contact/force", "force"), "radius": ("contact/radius", "contact_radius"),
                    "penetration": ("indenter/penetration", "penetration"),
                    "velocity": ("indenter/velocity", "velocity")}
            if np.isfinite(history[-1].total_energy):  # the solver logs energy: every step
                cols["plate_kinetic"] = ("energy/plate_kinetic", "plate_kinetic")
                cols["plate_strain"] = ("energy/plate_strain", "plate_strain")
                cols["total"] = ("energy/total", "total_energy")
                if self.impact:
                    cols["indenter_kinetic"] = ("energy/indenter_kinetic", "indenter_kinetic")
                else:
                    cols["work"] = ("energy/work", "work")
            for key, (entity, name) in cols.items():
                a = hist(name).astype(np.float64)
                rec.send_columns(entity, indexes=idx, columns=rr.Scalars.columns(scalars=a))
                self.logged[key].extend(a.tolist())
            self.logged["step"].extend(steps.tolist())
            self.logged["time"].extend(times.tolist())
            self._sent = len(history)
        b = self._buf
        m = len(b["step"])
        if m:
            steps = np.array(b["step"], dtype=np.int64)
            times = np.array(b["time"], dtype=np.float64)
            idx = [rr.TimeColumn("step", sequence=steps), rr.TimeColumn("time", duration=times)]
            ones = np.ones(m, dtype=np.int32)
            for name in PROFILES:
                strips = [np.column_stack([self.x, v]) for v in b[name]]
                rec.send_columns(f"profiles/{name}", indexes=idx,
                                 columns=rr.LineStrips2D.columns(strips=strips).partition(ones))
                self.logged[f"profile_{name}"].extend(b[name])
            for name in ("surface", "indenter"):
                rec.send_columns(f"geometry/{name}", indexes=idx,
                                 columns=rr.LineStrips2D.columns(strips=b[name]).partition(ones))
            self.logged["profile_step"].extend(steps.tolist())
            self.logged["profile_time"].extend(times.tolist())
        self._send_fields()
        self._buf = self._empty_buffers()

    def _log_fields(self, solver) -> None:
        stress = solver.stress()
        b = self._buf
        b["field_step"].append(solver.state.step)
        b["field_time"].append(solver.state.time)
        for name, key in FIELDS.items():
            f = stress[key]
            scale = float(np.max(np.abs(f)))
            b[f"field_{name}"].append(diverging_rgb(f, scale, mirror="odd" if name == "sigma_rz" else "even"))
            b[f"scale_{name}"].append(scale)

    def _send_fields(self) -> None:
        rr = self._rr
        b = self._buf
        m = len(b["field_step"])
        if not m:
            return
        steps = np.array(b["field_step"], dtype=np.int64)
        idx = [rr.TimeColumn("step", sequence=steps),
               rr.TimeColumn("time", duration=np.array(b["field_time"], dtype=np.float64))]
        for name in FIELDS:
            imgs = np.stack(b[f"field_{name}"])
            fmt = rr.components.ImageFormat(width=imgs.shape[2], height=imgs.shape[1], color_model="RGB",
                                            channel_datatype="U8")
            self.rec.send_columns(f"fields/{name}", indexes=idx,
                                  columns=rr.Image.columns(buffer=imgs.reshape(m, -1), format=[fmt] * m))
            self.rec.send_columns(f"field_scale/{name}", indexes=idx,
                                  columns=rr.Scalars.columns(scalars=np.array(b[f"scale_{name}"])))
        self.logged["field_step"].extend(steps.tolist())

    # -- static content ---------------------------------------------------------------------------------------
    def _indenter_abscissa(self) -> np.ndarray:
        """r in [-X, X] where the indenter is drawn: up to where it rises 0.6 H above its tip, within the domain."""
        ind = self.solver.problem.indenter
        xs = np.linspace(0.0, self.x[-1], 2001)
        hs = ind.height(xs)
        keep = xs[hs <= 0.6]
        reach = keep[-1] if keep.size > 1 else xs[1]
        r = np.linspace(0.0, reach, 121)
        return np.concatenate([-r[:0:-1], r])

    def _log_static(self, scene: dict) -> None:
        rr = self._rr
        rec = self.rec
        s = self.solver
        g = s.grid
        import warpplate

        params = dict(scene)
        params.update(nx=g.nx, ny=g.ny, h=g.h, dt=s.dt, dt_limit=s.dt_limit, n_steps=s.n_steps,
                      domain=g.reason, profile_every=self.profile_every, field_every=self.field_every,
                      device=str(s.device), warpplate_version=warpplate.__version__, rerun_version=rr.__version__)
        clean = {k: v for k, v in params.items() if v is not None}
        rec.log("scene/parameters", rr.AnyValues(**clean), static=True)
        lines = ["# warpplate run", "", "| parameter | value |", "| --- | --- |"]
        lines += [f"| {k} | {v} |" for k, v in clean.items()]
        lines += ["", "Units: lengths H, time c1 t/H (the `time` timeline shows it as seconds), stress lambda+2mu, "
                  "force as the paper's Table I (negative in compression). Profiles and geometry: z points down "
                  "(into the plate)."]
        rec.log("scene/description", rr.TextDocument("\n".join(lines), media_type=rr.MediaType.MARKDOWN),
                static=True)
        L, D = g.lateral_extent, g.depth
        outline = np.array([[-L, 0.0], [L, 0.0], [L, D], [-L, D], [-L, 0.0]])
        rec.log("geometry/plate", rr.LineStrips2D([outline], colors=[[150, 150, 150]]), static=True)
        rec.log("geometry/surface", rr.LineStrips2D.from_fields(colors=[[40, 110, 200]]), static=True)
        rec.log("geometry/indenter", rr.LineStrips2D.from_fields(colors=[[200, 60, 40]]), static=True)
        colors = {"contact/force": [220, 60, 60], "contact/radius": [60, 120, 220],
                  "indenter/penetration": [90, 160, 90], "indenter/velocity": [160, 90, 160]}
        names = {"contact/force": "P", "contact/radius": "a", "indenter/penetration": "p",
                 "indenter/velocity": "dp/dt"}
        for entity, col in colors.items():
            rec.log(entity, rr.SeriesLines(colors=[col], names=[names[entity]]), static=True)
        for key, col in (("plate_kinetic", [230, 150, 40]), ("plate_strain", [60, 160, 200]),
                         ("indenter_kinetic", [200, 70, 70]), ("total", [30, 30, 30]), ("work", [120, 120, 120])):
            if key == ("work" if self.impact else "indenter_kinetic"):
                continue
            rec.log(f"energy/{key}", rr.SeriesLines(colors=[col], names=[key]), static=True)

    # -- the end ----------------------------------------------------------------------------------------------
    def close(self, status: str = "completed") -> Path:
        """Send what is buffered, note ``status`` (completed / interrupted at step n), close the file and rename it
        onto the target. Returns the target path."""
        if self._closed:
            return self.file.target
        self.flush()
        rr = self._rr
        self.rec.log("scene/status", rr.AnyValues(status=status, steps_done=int(self.solver.state.step)),
                     static=True)
        self._finish()
        self.logged = {k: (np.array(v) if k.startswith("profile_") and k not in ("profile_step", "profile_time")
                           else np.asarray(v)) for k, v in self.logged.items()}
        return self.file.commit()

    def abort(self) -> None:
        """Close the stream and remove the temporary file (nothing is left behind)."""
        if self._closed:
            self.file.discard()
            return
        self._finish()
        self.file.discard()

    def _finish(self) -> None:
        self.rec.flush()
        self.rec.disconnect()
        self._closed = True

    def __del__(self):  # a writer dropped without close/abort leaves no temporary file
        try:
            if not self._closed:
                self.abort()
        except Exception:
            pass
