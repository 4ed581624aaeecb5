"""The paper's contact-edge iteration and the rigid indenter's motion, orchestrated from Python.

At each new time level: the indenter's penetration p^{n+1} (prescribed, or from m p'' = F by the same central
difference as the plate, p^{n+1} = 2 p^n - p^{n-1} + dt^2 F^n / m), then a trial contact set is imposed (w = f,
zero shear inside; zero traction outside), the faces are solved by the red-black Gauss-Seidel sweeps, and the
paper's conditions are tested at every face node: (a) compressive contact stress, (b) no interpenetration
outside. The set changes until both hold:
- nodes outside that penetrate join the contact (all of them at once: for a disc this moves the edge straight to
  the outermost penetrating node);
- else nodes in tension leave it (for a disc: the edge node; under a thin plate that bends away, nodes near the
  axis, so that the contact becomes a ring, as it physically does);
- a set met twice means the iteration cycles between sets that each violate one condition at this resolution:
  the union of the last two (no interpenetration) is taken and the event counted ("chatter"); the solve of
  that union counts as a trial.
It starts from the previous step's set (at first touch, from the paper's S0, the intersection with the undeformed
face), so a step usually needs one or two trials. The trials, the outcome, the sweeps and the number of separate
contact zones of every step are recorded. The iteration runs on the device (``kernels.contact``), launched from
here and captured with the rest of the step.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field, fields

import numpy as np

from . import face_tail as _face_tail

__all__ = ["Contact", "ContactHistory", "ContactStep", "ContactNotResolved", "peak_tension"]

MAX_TRIALS = 200


class ContactNotResolved(RuntimeError):
    """The contact-edge iteration exhausted its trials (it should never: every set is tried at most once)."""


@dataclass(frozen=True)
class ContactStep:
    """One time level of a contact run, in the README's units (force as the paper's Table I: total over the
    whole contact, negative in compression; plane strain per unit length)."""

    step: int
    time: float
    penetration: float
    velocity: float  # dp/dt at the half step before this level
    force: float
    contact_radius: float  # S: midway between the outermost contact node and the next, free one
    contact_nodes: int  # the index of the outermost contact node + 1
    trials: int
    sweeps: int
    outcome: str  # "converged", "chatter", "separated"
    tension: float  # largest sigma_yy over the accepted contact (<= 0: condition (a) holds)
    zones: int  # separate runs of contact nodes along the face (1: one disc, strip or ring; 2 or more: several)
    inner_radius: float  # x of the innermost contact node: 0 for a disc (strip), > 0 for a ring
    overlap: float  # largest f - w outside the accepted contact (<= 0: condition (b) holds)
    max_sigma_xx: float = 0.0  # largest sigma_xx (sigma_rr) on the face at this level (tension positive)
    max_sigma_xx_at: float = 0.0  # where (x or r)
    released: int = 0  # contact nodes released in tension during this step's search (waves pulling the face)
    # energies at the half level after this one (whole body; NaN unless the solver logs energy): the plate's
    # kinetic and strain energy, the indenter's (1/2) m v^2 (0 for a prescribed punch), the work done on the
    # plate by the indenter so far, and plate + indenter (conserved in an impact; equal to the work for a punch)
    plate_kinetic: float = float("nan")
    plate_strain: float = float("nan")
    indenter_kinetic: float = 0.0
    work: float = 0.0
    total_energy: float = float("nan")


def search_kernel(solver, tail=None, timed: bool = False):
    """The build of ``kernels.contact.search_contact`` for ``solver``'s face solve and its box's top face: held
    or not (``Solver.held``), with the condensed ``tail`` or without, phase stamps where ``timed``."""
    from .kernels import contact

    return contact.search_contact_kernel(solver.direct, timed, solver.held(tail), condensed=tail is not None)


class _DeviceTail:
    """A ``face_tail.FaceTail``'s arrays on the solver's device, the work arrays of its solve (y, z) and of its
    test's reduction (``partial``, a vec12d a block of ``contact.tail_test``)."""

    def __init__(self, solver, tail):
        from .kernels import contact as kernels

        wp = solver._wp
        self.head, self.chunks, self.nodes = tail.head, tail.chunks, tail.nodes
        self.bottom = None  # (the top's: a free bottom condensed whole, ``Contact.tail``)
        # the top's tail_test: blocks over the nodes head - 1 .. nx - 1 (a node a thread), of the one-block
        # kernels' threads (FACE_BLOCK on CUDA, 1 on the CPU); a free bottom (head 0) is not tested
        self.test_block = solver._face_threads
        tested = solver.grid.nx - tail.head + 1 if tail.head > 0 else 0
        with wp.ScopedDevice(solver.device):
            self.partial = wp.zeros(-(-tested // self.test_block), dtype=kernels.vec12d)
            self.coef = wp.array(tail.coef, dtype=wp.float64)
            self.starts = wp.array(tail.starts.astype(np.int32), dtype=wp.int32)
            self.rinv = wp.array(tail.rinv, dtype=wp.float64)
            self.y = wp.zeros((tail.nodes, 2), dtype=wp.float64)
            self.g = wp.zeros(4 * tail.chunks, dtype=wp.float64)  # y at the chunks' ends (first, last)
            self.z = wp.zeros(4 * tail.chunks, dtype=wp.float64)


class ContactHistory(Sequence):
    """The steps of a contact run: ``history[k]`` is step k + 1 as a :class:`ContactStep`, ``column(name)`` one
    of its fields over every step (a read-only numpy array). It keeps the device log's rows as they come
    (``append``: one copy a block, cheap enough for the CPU's read every step) and turns them into the fields
    with numpy when they are first asked for (``steps``: log rows -> {field: column}); no Python object per step
    until one is."""

    FIELDS = tuple(f.name for f in fields(ContactStep))

    def __init__(self, steps, columns: int):
        self._steps = steps
        self._rows = np.empty((256, columns))
        self._n = 0  # rows held
        self._data: dict[str, np.ndarray] = {}
        self._done = 0  # rows turned into the fields' columns

    def append(self, rows: np.ndarray) -> None:
        """Append the device log's ``rows`` (one a step, in order)."""
        self._rows = _grown(self._rows, self._n, rows)
        self._n += len(rows)

    def _derive(self) -> None:
        if self._done == self._n:
            return
        block = self._steps(self._rows[self._done:self._n])
        for name in self.FIELDS:
            a = self._data.get(name)
            if a is None:
                a = np.empty(len(self._rows), dtype=np.asarray(block[name]).dtype)
            self._data[name] = _grown(a, self._done, block[name])
        self._done = self._n

    def column(self, name: str) -> np.ndarray:
        """Field ``name`` of ContactStep over every step."""
        if name not in self.FIELDS:
            raise KeyError(f"no column {name!r}: allowed {', '.join(self.FIELDS)}")
        if not self._n:
            return np.empty(0)
        self._derive()
        view = self._data[name][:self._n]
        view.flags.writeable = False
        return view

    def __len__(self) -> int:
        return self._n

    def __getitem__(self, k):
        if isinstance(k, slice):
            return [self[i] for i in range(*k.indices(self._n))]
        i = k + self._n if k < 0 else k
        if not 0 <= i < self._n:
            raise IndexError(f"step index {k} out of range for a history of {self._n} steps")
        self._derive()
        return ContactStep(*(self._data[name][i].item() for name in self.FIELDS))

    def __iter__(self):
        self._derive()
        columns = [self._data[name][:self._n].tolist() for name in self.FIELDS] if self._n else []
        return (ContactStep(*values) for values in zip(*columns))


def _grown(a: np.ndarray, n: int, new: np.ndarray) -> np.ndarray:
    """``new`` written after the first n entries (rows) of ``a``, its capacity doubled as needed (appending is
    amortised O(len(new))); returns the array (``a`` or its larger copy)."""
    m = len(new)
    if n + m > len(a):
        grown = np.empty((max(2 * len(a), n + m),) + a.shape[1:], dtype=a.dtype)
        grown[:n] = a[:n]
        a = grown
    a[n:n + m] = new
    return a


def peak_tension(history) -> tuple:
    """The largest tensile sigma_xx (sigma_rr) on the face over the steps of ``history`` (a ContactHistory, or a
    list of ContactStep): (value, x, t), the first step of the largest."""
    if not len(history):
        return (-np.inf, 0.0, 0.0)
    if isinstance(history, ContactHistory):
        k = int(np.argmax(history.column("max_sigma_xx")))
        best = history[k]
    else:
        best = max(history, key=lambda h: h.max_sigma_xx)
    return (best.max_sigma_xx, best.max_sigma_xx_at, best.time)


@dataclass
class Contact:
    """The contact between the problem's indenter and the top face of ``solver``'s plate.

    ``search(u, w)`` is the contact part of the solver's step: launches only (device loops), so that it is
    captured with the step. ``record(rows)`` turns the solver's device log into ``history``; the indenter's
    ``p``, ``p_prev`` and ``force`` and ``separated`` are those of the last step read."""

    solver: object
    history: ContactHistory = field(init=False)

    def __post_init__(self):
        s = self.solver
        wp = s._wp
        from .kernels import contact as kernels
        from .kernels import control

        self._k = k = kernels
        self._k_ctl = control
        self.history = ContactHistory(self._steps, control.LOG_COLUMNS)
        p = s.problem
        self.indenter, self.drive = p.indenter, p.drive
        x = self._x_host = s.grid.x  # (the nodes' abscissae, for ``record``)
        self.mirror_factor = 2.0 if (s.grid.mirror and not s.grid.axisymmetric) else 1.0
        # level n-1: the impact's central velocity at t = 0 is V; a prescribed p(t) is continued to t = -dt
        self.p, self.force, self.separated = 0.0, 0.0, False
        self.timed = False  # search with the phase stamps (benchmarks/search_phases.py)
        self.p_prev = -self.drive.velocity * s.dt if self.drive.impact else -self.drive.penetration(s.dt)
        ind = np.zeros(k.IND_SIZE)
        ind[k.P_PREV] = self.p_prev
        with wp.ScopedDevice(s.device):
            self._shape = wp.array(np.minimum(self.indenter.height(x), 1e30).astype(s.np_dtype), dtype=s.dtype)
            self._x = wp.array(x.astype(np.float64), dtype=wp.float64)
            self._stress = wp.zeros(s.grid.nx, dtype=s.dtype)
            self._gap = wp.zeros(s.grid.nx, dtype=s.dtype)
            self._in_contact = wp.zeros(s.grid.nx, dtype=wp.int32)
            self._verdict = wp.zeros(s.grid.nx, dtype=wp.int32)
            self._ind = wp.array(ind, dtype=wp.float64)
            self._cnt = wp.zeros(k.CNT_SIZE, dtype=wp.int32)
            self._seen = wp.zeros((MAX_TRIALS, 2), dtype=wp.float64)
            self._clock = wp.zeros(k.STAMPS, dtype=wp.int64)  # a timed search's phase stamps (``timed``)
            self._table = (wp.zeros(1, dtype=wp.float64) if self.drive.impact
                           else s.time_table(self.drive.penetration))
        self._head = _face_tail.tail_start(x, p.observe)  # the condensed tail's first node (``tail``)
        self._tails = {}  # {(face nodes the solve moves, chunk nodes): its _DeviceTail}

    def stop_at_separation(self, stop: bool = True) -> None:
        """Make the device stop stepping at the step where the indenter leaves the plate."""
        cnt = self._cnt.numpy()
        cnt[self._k.STOP_AT_SEPARATION] = int(stop)
        self._cnt.assign(cnt)

    # -- one time level (launches only) ---------------------------------------------------------------------
    def search(self, u, w, close: int, before=None) -> None:
        """Find the contact at the new level (u, w hold the interior at level n+1) and advance the indenter: the
        body's part of the face forces and the condensed tails (``face_body``), then one launch of one block
        (``kernels.contact.search_contact``): the rigid body's prediction, the first trial set, the whole
        contact-edge iteration with its surface solves, the summary and the log row (``close`` = 1: and the
        step's close; ``before``: called just before that launch)."""
        s = self.solver
        wp = s._wp
        dt2_m = s.dt * s.dt / self.drive.mass if self.drive.impact else 0.0
        tail = self.face_body(u, w)
        if before is not None:  # (after the tails' solves: forked before them, so that they ran beside the
            before()  # interior, they made the step 93-120 us slower at 1.6e7 points on an H200, docs/performance.md)
        kernel = search_kernel(s, tail, self.timed)
        wp.launch(kernel, dim=s._face_threads, block_dim=s._face_threads,
                  inputs=s.face_solve_args(u, w, 0 if tail is not None else close, tail) + [
                      s._k2, self._in_contact, self._shape, self._ind, self._table, wp.float64(dt2_m),
                      int(self.drive.impact), self._stress, self._gap, self._verdict, self._cnt, self._seen, self._x,
                      wp.float64(s.problem.observe), wp.float64(self.mirror_factor), self._clock,
                      0 if tail is None else tail.head])
        if tail is not None:
            self.tail_finish(u, w, tail, close)

    def tail_finish(self, u, w, tail, close: int) -> None:
        """The launches after the search where the top face's tail is condensed: the tail written from the head's
        last node and its nodes tested (``contact.tail_test``, a node a thread, each block's part into
        ``partial``), then their part joined to the step's log row (``contact.tail_close``, one block; ``close`` =
        1: it closes the step)."""
        s = self.solver
        wp = s._wp
        wp.launch_tiled(self._k.tail_test, dim=[tail.partial.shape[0]], block_dim=tail.test_block,
                        inputs=[u, w, self._shape, self._stress, self._gap, self._ind, s._k2, s._h, *s._flags,
                                tail.head, tail.partial, s._ctl, s._slot, tail.coef, tail.y, tail.z])
        wp.launch_tiled(self._k.tail_close, dim=[1], block_dim=s._face_threads,
                        inputs=[tail.partial, s._ctl, s._running, s._log, s._energy, close, s._slot])

    def face_body(self, u, w):
        """The launches before the one-block search: the body's part of the face forces
        (``Solver.face_body_force``) and, where the top face's tail is condensed, the tails' partitioned solves
        (``warpplate.face_tail``, over many threads; a free bottom, whole, is then written: the search solves the
        top face's head only). Returns the tail (``tail``)."""
        s = self.solver
        wp = s._wp
        tail = self.tail()
        s.face_body_force(u, w, every=tail is not None)
        if tail is not None:
            ks = s._k_surf
            for side, t in enumerate((tail, tail.bottom)):
                if t is None:
                    continue
                self.tail_chunks(u, w, side, t)
                self.tail_interfaces(t)
            if tail.bottom is not None:
                b = tail.bottom
                wp.launch(ks.tail_write, dim=b.nodes, inputs=[u, w, b.coef, b.y, b.z, 1, 0, s._ctl, s._slot])
        return tail

    def tail_chunks(self, u, w, side: int, t, block_dim: int | None = None) -> None:
        """The chunk solves of the condensed tail ``t`` of face ``side`` (``surfaces.tail_chunks``), in blocks of
        TAIL_CHUNK_BLOCK threads on CUDA (or ``block_dim``)."""
        s = self.solver
        ks = s._k_surf
        if block_dim is None:
            block_dim = ks.TAIL_CHUNK_BLOCK if s.device.is_cuda else 256
        s._wp.launch(ks.tail_chunks, dim=t.chunks, inputs=[u, w, s._band, s._body, t.coef, t.starts, t.head, side,
                                                           t.y, t.g, s._ctl, s._slot], block_dim=block_dim)

    def tail_interfaces(self, t) -> None:
        """The interface solve of the condensed tail ``t`` (``surfaces.tail_interfaces``: z = R^-1 g)."""
        s = self.solver
        ks = s._k_surf
        s._wp.launch_tiled(ks.tail_interfaces, dim=[t.z.shape[0]], inputs=[t.g, t.rinv, t.z, s._ctl, s._slot],
                           block_dim=ks.TAIL_BLOCK if s.device.is_cuda else 1)

    def tail(self):
        """The condensed tail of the top face for the step's box (``warpplate.face_tail``: its device arrays), or
        None where the search solves the whole face: fewer than ``Solver.condense_tail_from`` nodes beyond
        observe and its margin (None: never). Its ``bottom``:
        a free bottom face condensed whole (or None), which the search then leaves out."""
        s = self.solver
        m = min(s._box[1], s.grid.nx - 1)
        start = s.condense_tail_from
        chunk = s.tail_chunk_nodes
        if not (start is not None and m - self._head >= max(start, 2 * chunk)):
            return None
        if (m, chunk) not in self._tails:
            band = s._band.numpy().astype(np.float64)
            top = _DeviceTail(s, _face_tail.FaceTail(band[0], self._head, m, chunk_nodes=chunk))
            if s.free_faces == 2:  # u prescribed at node 0 (the axis / mirror), w too on a full-width grid
                top.bottom = _DeviceTail(s, _face_tail.FaceTail(band[1], 0, m, fixed=(True, not s.grid.mirror),
                                                                chunk_nodes=chunk))
            self._tails[m, chunk] = top
        return self._tails[m, chunk]

    # -- results --------------------------------------------------------------------------------------------
    def record(self, rows: np.ndarray) -> None:
        """Append the steps of the solver's log ``rows`` (kernels.control columns) to ``history``."""
        c = self._k_ctl
        r = np.asarray(rows, dtype=np.float64).reshape(-1, c.LOG_COLUMNS)
        if not len(r):
            return
        self.history.append(r)
        self.separated = self.separated or bool(np.any(r[:, c.LOG_OUTCOME] == self._k.SEPARATION))
        last = r[-1]
        self.p, self.p_prev, self.force = (float(last[c.LOG_PENETRATION]), float(last[c.LOG_PREVIOUS]),
                                           float(last[c.LOG_FORCE]))

    def _steps(self, r: np.ndarray) -> dict:
        """The ContactStep fields (columns) of the log rows ``r``."""
        c = self._k_ctl
        s = self.solver
        x, h, dt, mf = self._x_host, s.grid.h, s.dt, self.mirror_factor
        mass = self.drive.mass if self.drive.impact else 0.0
        col = lambda k: r[:, k]  # noqa: E731
        count = lambda k: r[:, k].astype(np.int64)  # noqa: E731
        n, k = count(c.LOG_STEP), count(c.LOG_NODES)
        touching = k > 0
        v = (col(c.LOG_PENETRATION) - col(c.LOG_PREVIOUS)) / dt
        kin, strain = mf * col(c.LOG_KINETIC), mf * col(c.LOG_STRAIN)
        inner = np.where(touching, count(c.LOG_INNER), 0)
        sxx_node = np.minimum(count(c.LOG_SXX_NODE), s.grid.nx - 2)
        indenter_kinetic = 0.5 * mass * v * v
        return dict(
            step=n, time=n * dt, penetration=col(c.LOG_PENETRATION), velocity=v, force=col(c.LOG_FORCE),
            contact_radius=np.maximum(k - 0.5, 0.0) * h, contact_nodes=k, trials=count(c.LOG_TRIALS),
            sweeps=count(c.LOG_SWEEPS), outcome=np.asarray(self._k.OUTCOMES)[count(c.LOG_OUTCOME)],
            tension=np.where(touching, col(c.LOG_TENSION), 0.0), zones=count(c.LOG_ZONES),
            inner_radius=np.where(touching, x[inner], 0.0), overlap=col(c.LOG_OVERLAP), max_sigma_xx=col(c.LOG_SXX),
            max_sigma_xx_at=x[sxx_node], released=count(c.LOG_RELEASED), plate_kinetic=kin, plate_strain=strain,
            indenter_kinetic=indenter_kinetic, work=col(c.LOG_WORK), total_energy=kin + strain + indenter_kinetic)

    def error_message(self, error: int, step: int) -> str:
        from .kernels import control as c

        if error == c.CONTACT_BEYOND_OBSERVE:
            return (f"the contact reached beyond observe = {self.solver.problem.observe:.3g} H at step {step}, "
                    f"the region the domain keeps exact: allowed a larger observe")
        return f"contact iteration did not end at step {step} within {MAX_TRIALS} trials"
