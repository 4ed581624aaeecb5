"""The contact history: the device log's rows turned into steps (``Contact.record``), kept as columns
(``ContactHistory``), each step as a ContactStep on demand."""

import dataclasses

import numpy as np
import pytest

from warpplate.contact import ContactHistory, ContactStep, peak_tension
from warpplate.kernels import control as c
from warpplate.scenes import paper_case
from warpplate.solver import Solver


def _row(step, nodes, inner, outcome, sxx_node, pen=0.01, prev=0.009):
    r = np.zeros(c.LOG_COLUMNS)
    r[c.LOG_STEP], r[c.LOG_SWEEPS], r[c.LOG_PENETRATION], r[c.LOG_PREVIOUS] = step, 3 + step, pen, prev
    r[c.LOG_FORCE], r[c.LOG_NODES], r[c.LOG_TRIALS], r[c.LOG_OUTCOME] = -0.5 * step, nodes, 2, outcome
    r[c.LOG_TENSION], r[c.LOG_OVERLAP], r[c.LOG_ZONES], r[c.LOG_INNER] = -0.25, -1e-3, 1 if nodes else 0, inner
    r[c.LOG_SXX], r[c.LOG_SXX_NODE], r[c.LOG_KINETIC], r[c.LOG_STRAIN] = 0.1 * step, sxx_node, 1.5, 2.5
    r[c.LOG_WORK], r[c.LOG_RELEASED] = 4.0, step % 2
    return r


def _expected(s, r) -> ContactStep:
    """Log row ``r`` of solver ``s`` as a ContactStep, by the definitions of its fields, one row at a time."""
    g, mass = s.grid, (s.contact.drive.mass if s.contact.drive.impact else 0.0)
    n, nodes = int(r[c.LOG_STEP]), int(r[c.LOG_NODES])
    v = (r[c.LOG_PENETRATION] - r[c.LOG_PREVIOUS]) / s.dt
    kin, strain = r[c.LOG_KINETIC], r[c.LOG_STRAIN]  # (axisymmetric: no mirror factor)
    return ContactStep(
        step=n, time=n * s.dt, penetration=r[c.LOG_PENETRATION], velocity=v, force=r[c.LOG_FORCE],
        contact_radius=max(nodes - 0.5, 0.0) * g.h, contact_nodes=nodes, trials=int(r[c.LOG_TRIALS]),
        sweeps=int(r[c.LOG_SWEEPS]), outcome=("converged", "chatter", "separated")[int(r[c.LOG_OUTCOME])],
        tension=r[c.LOG_TENSION] if nodes else 0.0, zones=int(r[c.LOG_ZONES]),
        inner_radius=float(g.x[int(r[c.LOG_INNER])]) if nodes else 0.0, overlap=r[c.LOG_OVERLAP],
        max_sigma_xx=r[c.LOG_SXX], max_sigma_xx_at=float(g.x[min(int(r[c.LOG_SXX_NODE]), g.nx - 2)]),
        released=int(r[c.LOG_RELEASED]), plate_kinetic=kin, plate_strain=strain, indenter_kinetic=0.5 * mass * v * v,
        work=r[c.LOG_WORK], total_energy=kin + strain + 0.5 * mass * v * v)


def _sphere():
    return Solver(paper_case("sphere", "clamped", cells_per_h=6, t_end=0.5, device="cpu"))


def test_record_turns_log_rows_into_steps():
    """Each field from its row by the formulas of ContactStep's definitions (``_expected``): the contact radius
    midway past the outermost node, no tension and inner radius without contact, the outcome's name, the node
    of the largest sigma_xx kept on the face, the energies of a rigid-body impact; Python types."""
    s = _sphere()
    contact, g = s.contact, s.grid
    rows = np.array([_row(1, 0, 1 << 30, 0, 1 << 30), _row(2, 3, 0, 1, 4), _row(3, 5, 2, 2, g.nx - 1)])
    contact.record(rows)
    h = contact.history
    assert len(h) == 3 and contact.separated
    assert list(h) == [_expected(s, r) for r in rows]
    assert h[0].inner_radius == 0.0 and h[0].tension == 0.0 and h[2].max_sigma_xx_at == g.x[g.nx - 2]
    assert h[1].contact_radius == 2.5 * g.h and h[1].inner_radius == g.x[0]
    for step in h:
        assert type(step.step) is int and type(step.force) is float and type(step.outcome) is str
    assert (contact.p, contact.p_prev, contact.force) == (0.01, 0.009, -1.5)


def test_history_columns_items_and_growth():
    """Columns, items, iteration and slices agree with the rows one at a time, over blocks that outgrow the
    first capacity, read between blocks (the fields derived as they are asked for); columns are read-only; a bad
    index or column name is an error that names it."""
    s = _sphere()
    contact, nx = s.contact, s.grid.nx
    h = contact.history
    assert len(h) == 0 and not h and list(h) == [] and h.column("force").size == 0
    assert ContactHistory.FIELDS == tuple(f.name for f in dataclasses.fields(ContactStep))
    rng = np.random.default_rng(7)
    rows = []
    for m in (1, 255, 3, 700):  # (past 256, then past twice that)
        block = rng.random((m, c.LOG_COLUMNS))
        block[:, c.LOG_STEP] = len(rows) + 1 + np.arange(m)
        for k, top in ((c.LOG_NODES, nx - 1), (c.LOG_OUTCOME, 3), (c.LOG_SXX_NODE, nx + 5), (c.LOG_TRIALS, 9),
                       (c.LOG_SWEEPS, 30), (c.LOG_ZONES, 3), (c.LOG_RELEASED, 4)):
            block[:, k] = rng.integers(0, top, m)
        block[:, c.LOG_INNER] = np.where(block[:, c.LOG_NODES] > 0,
                                         rng.integers(0, 1 << 20, m) % np.maximum(block[:, c.LOG_NODES], 1), 1 << 30)
        contact.record(block)
        rows += list(block)
        assert h[-1] == _expected(s, rows[-1]) and len(h) == len(rows)
    steps = [_expected(s, r) for r in rows]
    assert len(h) == 959 and list(h) == steps and h[10:20] == steps[10:20] and h[500] == steps[500]
    assert contact.separated == any(x.outcome == "separated" for x in steps)
    for name in ContactHistory.FIELDS:
        col = h.column(name)
        assert col.tolist() == [getattr(x, name) for x in steps]
        with pytest.raises(ValueError):
            col[0] = col[1]
    best = max(steps, key=lambda x: x.max_sigma_xx)
    assert peak_tension(h) == peak_tension(steps) == (best.max_sigma_xx, best.max_sigma_xx_at, best.time)
    with pytest.raises(IndexError, match="959 steps"):
        h[959]
    with pytest.raises(KeyError, match="allowed step, time"):
        h.column("forces")
