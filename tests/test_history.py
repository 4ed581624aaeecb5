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


def test_record_turns_log_rows_into_steps():
    """Each field from its row by the formulas of ContactStep's definitions, written out here one row at a time:
    the contact radius midway past the outermost node, no tension and inner radius without contact, the
    outcome's name, the node of the largest sigma_xx kept on the face, the energies of a rigid-body impact."""
    s = Solver(paper_case("sphere", "clamped", cells_per_h=6, t_end=0.5, device="cpu"))
    contact, g = s.contact, s.grid
    rows = np.array([_row(1, 0, 1 << 30, 0, 1 << 30), _row(2, 3, 0, 1, 4), _row(3, 5, 2, 2, g.nx - 1)])
    contact.record(rows)
    h = contact.history
    assert len(h) == 3 and contact.separated
    mass = contact.drive.mass
    for k, step in enumerate(h):
        r = rows[k]
        nodes = int(r[c.LOG_NODES])
        v = (r[c.LOG_PENETRATION] - r[c.LOG_PREVIOUS]) / s.dt
        assert step.step == k + 1 and step.time == (k + 1) * s.dt and step.sweeps == 4 + k
        assert step.velocity == v and step.force == r[c.LOG_FORCE] and step.contact_nodes == nodes
        assert step.contact_radius == max(nodes - 0.5, 0.0) * g.h
        assert step.tension == (r[c.LOG_TENSION] if nodes else 0.0)
        assert step.inner_radius == (g.x[int(r[c.LOG_INNER])] if nodes else 0.0)
        assert step.outcome == ("converged", "chatter", "separated")[k]
        assert step.max_sigma_xx_at == g.x[min(int(r[c.LOG_SXX_NODE]), g.nx - 2)]
        assert step.indenter_kinetic == 0.5 * mass * v * v
        assert step.total_energy == 1.5 + 2.5 + 0.5 * mass * v * v
        assert step.released == (k + 1) % 2 and step.zones == (1 if nodes else 0)
        assert type(step.step) is int and type(step.force) is float and type(step.outcome) is str
    assert (contact.p, contact.p_prev, contact.force) == (0.01, 0.009, -1.5)


def test_history_columns_items_and_growth():
    """Columns, items, iteration and slices agree, over blocks that outgrow the first capacity; columns are
    read-only; a bad index or column name is an error that names it."""
    h = ContactHistory()
    assert len(h) == 0 and not h and list(h) == [] and h.column("force").size == 0
    names = ContactHistory.FIELDS
    assert names == tuple(f.name for f in dataclasses.fields(ContactStep))
    rng = np.random.default_rng(7)
    steps = []
    for m in (1, 255, 3, 700):  # (past 256, then past twice that)
        block = {}
        for f in dataclasses.fields(ContactStep):
            if f.type == "int":
                block[f.name] = rng.integers(0, 100, m)
            elif f.type == "str":
                block[f.name] = rng.choice(["converged", "chatter", "separated"], m)
            else:
                block[f.name] = rng.random(m)
        steps += [ContactStep(*(block[n][i].item() for n in names)) for i in range(m)]
        h.extend(block)
    assert len(h) == len(steps) == 959
    assert list(h) == steps and h[-1] == steps[-1] and h[10:20] == steps[10:20] and h[500] == steps[500]
    for name in names:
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
