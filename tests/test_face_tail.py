"""The traction-free tail of the top face condensed out of the contact search (``warpplate.face_tail``).

The condensation is exact algebra (a Schur complement and a partitioned solve), so it must give the whole-face
solve's answer to rounding: its set-up against a dense solve of the same equations, then whole contact runs
with and without it (the contact sets step by step, the force, the face's largest sigma_rr, the field).
"""

import dataclasses

import numpy as np
import pytest

from warpplate.face_tail import CHUNK_NODES, FaceTail, tail_start
from warpplate.problem import Material
from warpplate.scenes import paper_case, run_contact
from warpplate.solver import Solver


def _solver(case="sphere", bottom="clamped", poisson=None, cells=24, t_end=5.0, precision="float64"):
    p = paper_case(case, bottom, cells_per_h=cells, t_end=t_end, device="cpu", precision=precision)
    if poisson is not None:
        p = dataclasses.replace(p, material=Material(poisson=poisson))
    return p, Solver(p)


@pytest.mark.parametrize("case,poisson,head,chunk", [("sphere", None, 40, CHUNK_NODES), ("wedge", None, 40, CHUNK_NODES),
                                                     ("cone", 0.45, 40, CHUNK_NODES), ("sphere", None, 0, CHUNK_NODES),
                                                     ("wedge", None, 0, CHUNK_NODES), ("sphere", None, 40, 4),
                                                     ("wedge", None, 0, 3)])
def test_tail_solve_equals_a_dense_solve(case, poisson, head, chunk):
    """T + S x_{M-1} from the chunks' factors, their responses and R^-1 against numpy's dense solve of the tail's
    rows of the face matrix (``Solver.face_matrix``), for random right-hand sides and x_{M-1}; head = 0: a whole
    free bottom, node 0's u (the axis' / mirror's) held at 0; in chunks of at least ``chunk`` nodes."""
    _, s = _solver(case, "free" if head == 0 else "clamped", poisson=poisson, cells=40)
    side = 1 if head == 0 else 0
    band = s._band.numpy()[side].astype(np.float64)
    m = s.grid.nx - 1
    tail = FaceTail(band, head, m, fixed=(True, False) if head == 0 else (False, False), chunk_nodes=chunk)
    assert tail.chunks > 3 and tail.chunks == min(256, tail.nodes // chunk)  # (the interfaces' system exercised)
    k = s.face_matrix(side)  # -dF/dx: the equations band . x = d are -k x = d
    rng = np.random.default_rng(7)
    d = rng.standard_normal((m - head, 2))
    x_head = rng.standard_normal(2)
    if head == 0:  # u_0 = 0: its row and column out
        rows = np.arange(1, 2 * m)
        dense = np.zeros((m, 2))
        dense.ravel()[1:] = np.linalg.solve(-k[np.ix_(rows, rows)], d.ravel()[1:])
        x_head = np.zeros(2)
    else:
        rows = np.arange(2 * head, 2 * m)
        coupling = -k[np.ix_(rows, np.arange(2 * head - 2, 2 * head))] @ x_head
        dense = np.linalg.solve(-k[np.ix_(rows, rows)], d.ravel() - coupling).reshape(-1, 2)
    err = np.abs(tail.solve(d, x_head) - dense).max() / np.abs(dense).max()
    print(f"{case} head {head}: {tail.chunks} chunks over {tail.nodes} nodes, max |tail - dense| / max |dense| = "
          f"{err:.1e}")
    assert err < 1e-12


def test_a_tail_nodes_chunk_is_found_by_arithmetic():
    """The kernels find a tail node's chunk as floor(((t + 1) P - 1) / n) (``surfaces.tail_chunk``), not from a
    table: it must be the chunk whose ``starts`` range holds the node, for every node, for tails of many lengths
    cut into chunks of 2 to 64 nodes (2 to 92 chunks)."""
    import warp as wp

    from warpplate.kernels import surfaces

    @wp.kernel(module="unique")
    def chunk_of(nodes: int, chunks: int, out: wp.array(dtype=wp.int32)):
        t = wp.tid()
        out[t] = surfaces.tail_chunk(t, nodes, chunks)

    _, s = _solver(cells=40)
    band = s._band.numpy()[0].astype(np.float64)
    m = s.grid.nx - 1
    counts = set()
    for head in (2, 3, 40, 101):
        for chunk in (2, 3, 5, 16, 64):
            if m - head < 2 * chunk:
                continue
            tail = FaceTail(band, head, m, chunk_nodes=chunk)
            out = wp.zeros(tail.nodes, dtype=wp.int32, device="cpu")
            wp.launch(chunk_of, dim=tail.nodes, inputs=[tail.nodes, tail.chunks, out], device="cpu")
            expected = np.repeat(np.arange(tail.chunks), np.diff(tail.starts))
            np.testing.assert_array_equal(out.numpy(), expected)
            counts.add(tail.chunks)
    assert min(counts) == 2 and max(counts) > 64 and len(counts) > 10


def test_short_tails_are_refused():
    _, s = _solver()
    band = s._band.numpy()[0].astype(np.float64)
    with pytest.raises(ValueError, match="too short"):
        FaceTail(band, 40, 40 + 2 * CHUNK_NODES - 1)
    with pytest.raises(ValueError, match="chunk_nodes = 1 is out of range"):
        FaceTail(band, 40, 80, chunk_nodes=1)


def test_tail_starts_past_observe():
    x = np.arange(10) * 0.25
    assert tail_start(x, 1.0) == 5 + 2  # nodes 0..4 within observe, then the margin of 2


@pytest.mark.parametrize("case,bottom,precision", [("sphere", "clamped", "float64"), ("cone", "halfspace", "float64"),
                                                   ("wedge", "clamped", "float64"), ("sphere", "clamped", "float32"),
                                                   ("sphere", "free", "float64"), ("wedge", "free", "float64")])
def test_condensed_contact_equals_the_whole_face(case, bottom, precision, monkeypatch):
    """The paper's cases on a wide face (the active region's boxes each with their own tail), the direct solve:
    the same contact sets at every step, the force and the largest sigma_rr to 1e-12 of their largest values in
    float64 (to the float32 runs' own distance from float64 in float32), and the final field."""
    _condensed_against_whole(case, bottom, precision, "direct", monkeypatch)


@pytest.mark.parametrize("case,bottom", [("sphere", "clamped"), ("wedge", "free")])
def test_condensed_sweeps_equal_the_whole_face(case, bottom, monkeypatch):
    """The sweeps over the head, its last node closed by the tail (``relax_face_node``), against the whole
    face's sweeps: the same contact sets, and the answer within the sweeps' tolerance (1e-12 of the face
    displacement a step, in float64)."""
    _condensed_against_whole(case, bottom, "float64", "sweeps", monkeypatch, tol=1e-9)


@pytest.mark.parametrize("threads", [26, 13])
def test_condensed_contact_in_a_block_equals_the_whole_face(threads, monkeypatch):
    """The same with the condensed search in a block of cooperative CPU threads (as on CUDA), against the whole
    face solved by one thread: 26, so that a head of up to 52 nodes (the last box's is 50) is solved two
    equations a thread (``Solver.held`` = 2: ``surfaces.solve_paired_system`` on a condensed head); 13, so that
    a head of 27-52 nodes, which would fit four a thread, goes through ``system`` (a head is held at most two a
    thread: ``Solver.held``)."""
    import warp as wp

    seen = set()
    held = Solver.held

    def recorded(self, tail=None):
        k = held(self, tail)
        if tail is not None:
            seen.add(k)
        return k

    monkeypatch.setattr(Solver, "held", recorded)
    monkeypatch.setattr(wp.config, "enable_cpu_blocks", True)
    _condensed_against_whole("sphere", "clamped", "float64", "direct", monkeypatch, threads=threads)
    print("equations a thread of the condensed heads' solves (0: through system):", sorted(seen))
    assert (2 in seen) if threads == 26 else (0 in seen and 4 not in seen)


def _condensed_against_whole(case, bottom, precision, face_solve, monkeypatch, tol=None, threads=1):
    import warpplate.solver as solver_module

    monkeypatch.setattr(solver_module, "ACTIVE_MIN_POINTS", 0)  # (the box grows: narrow ones whole, then tails)
    p, _ = _solver(case, bottom, precision=precision)
    p = dataclasses.replace(p, numerics=dataclasses.replace(p.numerics, face_solve=face_solve))
    runs = {}
    for cond in (None, 2 * CHUNK_NODES):
        monkeypatch.setattr(Solver, "condense_tail_from", cond)
        s = Solver(p)
        s._face_threads = 1 if cond is None else threads  # (the condensed run's one-block kernels)
        runs[cond] = run_contact(p, solver=s)[0], s.displacement(), s
    (whole, (u0, w0), _), (cond, (u1, w1), s) = runs[None], runs[2 * CHUNK_NODES]
    tails = s.contact._tails
    assert len(tails) >= 2 and all(t.chunks >= 2 for t in tails.values())  # (condensed, in chunks, per box)
    assert all((t.bottom is not None) == (bottom == "free") for t in tails.values())
    np.testing.assert_array_equal(whole.contact_radius, cond.contact_radius)
    df = np.abs(cond.force - whole.force).max() / np.abs(whole.force).max()
    sxx = np.array([h.max_sigma_xx for h in s.contact.history])
    dsxx = np.abs(sxx - np.array([h.max_sigma_xx for h in runs[None][2].contact.history])).max() / np.abs(sxx).max()
    dfield = max(np.abs(u1 - u0).max(), np.abs(w1 - w0).max()) / np.abs(w0).max()
    print(f"{case} {bottom} {precision} {face_solve}: head {s.contact._head} of {s.grid.nx} nodes, {len(tails)} "
          f"boxes; force {df:.1e}, sigma_rr {dsxx:.1e}, field {dfield:.1e}")
    tol = tol or (1e-12 if precision == "float64" else 2e-4)
    assert df < tol and dsxx < tol and dfield < tol
    assert dfield > 0  # the condensed search ran (bit for bit the whole face's answer: it did not)
    assert whole.max_tension[1:] == cond.max_tension[1:] or precision == "float32" or face_solve == "sweeps"


def test_the_tail_written_in_its_test_equals_the_tail_written_first(monkeypatch):
    """``contact.tail_test``: its blocks write the tail, each its own nodes and the ones just beyond its ends. On
    random face rows, tail solutions, head values and log rows, in blocks of 4 cooperative CPU threads (the CPU
    runs the blocks one after another, so a block's last stress reads its right neighbour's node before that
    block writes it, unless the block wrote it too), the written tail, the gaps, every block's part of the
    summary (its largest sigma_rr, often at a block's end), the log and the step's state equal those of the tail
    written first by its own launch (``surfaces.tail_write``), then tested and joined."""
    import warp as wp

    monkeypatch.setattr(wp.config, "enable_cpu_blocks", True)
    monkeypatch.setattr(Solver, "condense_tail_from", 2 * CHUNK_NODES)
    p, _ = _solver("sphere", "clamped", cells=40)
    s = Solver(p)
    s.use_active_region, s._face_threads = False, 4
    tail = s.contact.tail()
    assert tail is not None and tail.partial.shape[0] > 20
    rng = np.random.default_rng(3)
    u, w = s.state.u_prev, s.state.w_prev
    start = {a: rng.standard_normal(a.shape) for a in (u, w, tail.y, tail.z, s._log)}
    start.update({a: a.numpy().copy() for a in (s._ctl, s._running, s._energy)})  # (the step's state as it is)
    results = []
    for first in (True, False):
        for a, values in start.items():
            a.assign(values.astype(a.numpy().dtype))
        if first:
            wp.launch(s._k_surf.tail_write, dim=tail.nodes, inputs=[u, w, tail.coef, tail.y, tail.z, 0, tail.head,
                                                                   s._ctl, s._slot], device=s.device)
        s.contact.tail_finish(u, w, tail, 1)
        results.append([a.numpy().copy() for a in (u, w, tail.partial, s.contact._gap, s._log, s._ctl)])
        # (copies: on the CPU a view)
    for a, b in zip(*results):
        np.testing.assert_array_equal(b, a)
    ends = results[0][2][:, 9] == tail.head - 1 + 4 * np.arange(tail.partial.shape[0]) + 3
    assert ends.sum() > 3  # (blocks whose largest sigma_rr is at their last node: the right end's write counts)


def test_contact_beyond_observe_is_caught_at_the_same_step(monkeypatch):
    """A sphere driven past its observed region: the condensed search reports the same error at the same step
    (the contact reaches the head's nodes beyond observe first)."""
    from warpplate.contact import ContactNotResolved

    p, _ = _solver("sphere", "clamped", t_end=5.0)
    p = dataclasses.replace(p, observe=0.5)
    messages = []
    for cond in (None, 2 * CHUNK_NODES):
        monkeypatch.setattr(Solver, "condense_tail_from", cond)
        with pytest.raises(ContactNotResolved, match="beyond observe") as err:
            run_contact(p)
        messages.append(str(err.value))
    assert messages[0] == messages[1]


def test_the_cpu_default_does_not_condense():
    """On the CPU ``condense_tail_from`` (auto) resolves to None, never (its one-thread search gains nothing); a
    number of tail nodes condenses on either device."""
    from warpplate.solver import CONDENSE_TAIL_FROM

    _, s = _solver("sphere", "clamped", cells=120, t_end=10.0)
    assert s.condense_tail_from is None and s.grid.nx - 1 - s.contact._head >= CONDENSE_TAIL_FROM
    assert s.contact.tail() is None
    s.condense_tail_from = CONDENSE_TAIL_FROM
    assert s.contact.tail() is not None
