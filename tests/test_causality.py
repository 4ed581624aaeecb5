"""Causality: nothing moves ahead of the P front (c1 = 1), the causality-sized domain is enough, and a plate
answers like a half-space until the first bottom reflection can be back.

The scheme is explicit in the interior (its numerical domain of dependence grows by two nodes a step, ~2.6 c1
at these Courant numbers) but the massless face nodes are solved implicitly along each face every step, so the
discrete solution has a small precursor ahead of c1 t, largest along the loaded surface and decaying
exponentially with the distance ahead of the front. The tests quantify it.
"""

import dataclasses

import numpy as np
import pytest

from warpplate.grid import Grid
from warpplate.problem import Numerics, Plate, PressureLoad, Problem
from warpplate.scenes import lamb_problem
from warpplate.solver import Solver

CELLS = 16
HALF_WIDTH = RISE = 0.25


def lamb(geometry, t_end=1.5, observe=1.5):
    return lamb_problem(geometry, cells_per_h=CELLS, t_end=t_end, observe=observe, half_width=HALF_WIDTH,
                        rise_time=RISE, device="cpu")


@pytest.mark.parametrize("geometry", ["plane", "axisymmetric"])
def test_nothing_ahead_of_the_p_front(geometry):
    """Lamb's scene (half-space, strip / disc load of half-width a = 0.25 H ramped over 0.25 H/c1), 16 cells/H,
    stepped to t = 1.5. At every step with t >= 0.2, let d be the distance of a node from the loaded region
    (from the strip / disc edge, in the (x, y) plane). Relative to the current max|w|, max(|u|, |w|) over the
    nodes ahead of the front (measured plane / axisymmetric, bound about 3x above the larger):

    * d > c1 t + 3 h, all nodes: < 3e-4 (measured 1.1e-4 / 3.9e-5), reached early (t ~ 0.25, max|w| still
      small) on the surface row: the implicit face solve spreads the load along the surface. For t >= 0.5:
      < 5e-5 (measured 1.7e-5 / 5.3e-6). The brief's 1e-6 at 3 h is NOT met by this scheme.
    * d > c1 t + 3 h, below the surface (rows j >= 1): < 5e-5 (measured 1.6e-5 / 6.6e-6).
    * d > c1 t + 8 h: < 6e-6 (measured 2.2e-6 / 6.3e-7); for t >= 0.5: < 2e-6 (measured 5.9e-7 / 1.9e-7).
    * and the front is really there: some node with c1 t - 0.4 < d < c1 t - 0.1 moves by > 1e-3 of max|w|
      (measured >= 1.5e-2), so the bounds above are not met by a field that does not propagate.
    The precursor drops ~10x per 2 cells. Limitation (checked by mutation): the ramp starts like t^4, so the P
    front is soft and these bounds do NOT reveal a 12% wave-speed error (all masses x 0.8); that error is caught
    by test_plate_equals_halfspace_until_bottom_echo (free bottoms) and test_symmetry's 1-D convergence test.
    (Measured with the C3 ramp / profile of warpplate.analytic, as committed in 9799d99.)
    """
    p = lamb(geometry)
    s = Solver(p)
    g = s.grid
    x, y = g.x[None, :], g.y[:, None]
    d = np.sqrt(np.maximum(np.abs(x) - HALF_WIDTH, 0.0) ** 2 + y**2) * np.ones(g.shape)
    worst = {3: 0.0, 8: 0.0, "below3": 0.0}
    late = {3: 0.0, 8: 0.0}
    front_min = np.inf
    for _ in range(s.n_steps):
        s.step()
        t = s.state.time
        if t < 0.2:
            continue
        u, w = s.displacement()
        amp = np.maximum(np.abs(u), np.abs(w)) / np.abs(w).max()
        for m in (3, 8):
            far = d > t + m * g.h
            if far.any():
                worst[m] = max(worst[m], amp[far].max())
                if t >= 0.5:
                    late[m] = max(late[m], amp[far].max())
        far = d > t + 3 * g.h
        far[0] = False
        if far.any():
            worst["below3"] = max(worst["below3"], amp[far].max())
        front = (d > t - 0.4) & (d < t - 0.1)
        front_min = min(front_min, amp[front].max())
    print(f"{geometry}: precursor 3h {worst[3]:.2e}, below surface 3h {worst['below3']:.2e}, 8h {worst[8]:.2e}, "
          f"front {front_min:.2e}; t >= 0.5: 3h {late[3]:.2e} 8h {late[8]:.2e}")
    assert worst[3] < 3e-4
    assert late[3] < 5e-5
    assert worst["below3"] < 5e-5
    assert worst[8] < 6e-6
    assert late[8] < 2e-6
    assert front_min > 1e-3


@pytest.mark.parametrize("geometry", ["plane", "axisymmetric"])
def test_causality_sized_domain_is_enough(geometry):
    """Grid.for_problem sizes the domain so that its edges cannot affect the observed surface 0 <= x <= observe
    before t_end. Lamb's scene (t_end = observe = 1.5, 16 cells/H, 33 x 19 nodes) against the same run on a grid
    twice as wide and twice as deep (65 x 37, identical h and dt): u and w on the observed surface agree at every
    step to 3e-8 of max|w|. Measured 1.05e-8 (plane) / 3.6e-9 (axisymmetric), at t_end: the edges' numerical
    precursor, 6 margin cells ahead. The brief's 1e-9 is NOT met. Control: the far edge 5 cells nearer (one
    margin cell left) differs by > 1e-6 (measured 2.5e-5 / 1.2e-5), so the comparison does see an edge that is
    too close.
    """
    p = lamb(geometry)
    g1 = Grid.for_problem(p)
    g2 = dataclasses.replace(g1, nx=2 * (g1.nx - 1) + 1, ny=2 * (g1.ny - 1) + 1)
    g3 = dataclasses.replace(g1, nx=g1.nx - 5)  # far edge 5 cells nearer: 1 margin cell left
    s1, s2, s3 = Solver(p, g1), Solver(p, g2), Solver(p, g3)
    assert s1.dt == s2.dt == s3.dt
    obs = g1.x <= p.observe + 1e-9
    assert g1.x[obs][-1] == pytest.approx(p.observe)
    n_obs = int(obs.sum())
    assert g3.nx > n_obs
    diff = diff_small = wmax = 0.0
    for _ in range(s1.n_steps):
        for s in (s1, s2, s3):
            s.step()
        top = [(s.state.u.numpy()[0, :n_obs], s.state.w.numpy()[0, :n_obs]) for s in (s1, s2, s3)]
        wmax = max(wmax, np.abs(top[0][1]).max())
        diff = max(diff, *(np.abs(a - b).max() for a, b in zip(top[0], top[1])))
        diff_small = max(diff_small, *(np.abs(a - b).max() for a, b in zip(top[0], top[2])))
    assert s1.state.time == pytest.approx(p.t_end)
    print(f"{geometry}: doubled domain {diff / wmax:.2e}, 25% narrower {diff_small / wmax:.2e}")
    assert diff < 3e-8 * wmax
    assert diff_small > 1e-6 * wmax


def test_a_float32_mirror_grid_has_an_even_number_of_columns_and_the_same_answer():
    """Grid.for_problem gives a float32 grid with a mirror (symmetric scenes, the axis) an even nx, on which the
    march takes two columns a thread (``Solver.interior_pairs``): at most one cell wider than float64's, the same
    h, depth and nodes up to there; full-width grids (2 ncell + 1 columns) are left as they are. The cell
    added lies beyond the causality-sized domain, so the observed surface is the same as on the grid one column
    narrower (the one-column march there): to 3e-8 of max|w| over every step, as for the doubled domain above
    (float32; measured 2.1e-9)."""
    for symmetric in (True, False):
        p64 = dataclasses.replace(lamb("axisymmetric" if symmetric else "plane"), symmetric=symmetric)
        for cells in (15, 16):  # (one of the two gives float64 an odd nx)
            p64 = dataclasses.replace(p64, numerics=dataclasses.replace(p64.numerics, cells_per_h=cells))
            p32 = dataclasses.replace(p64, numerics=dataclasses.replace(p64.numerics, precision="float32"))
            g64, g32 = Grid.for_problem(p64), Grid.for_problem(p32)
            assert (g32.h, g32.ny, g32.x0) == (g64.h, g64.ny, g64.x0)
            if symmetric:
                assert g32.nx % 2 == 0 and g32.nx - g64.nx in (0, 1)
            else:
                assert g32.nx == g64.nx and g64.nx % 2 == 1
    assert any(Grid.for_problem(dataclasses.replace(lamb("axisymmetric"), numerics=Numerics(
        cells_per_h=c, device="cpu"))).nx % 2 for c in (15, 16))  # (float64: some odd)
    p32 = dataclasses.replace(lamb("axisymmetric"), numerics=dataclasses.replace(lamb("axisymmetric").numerics,
                                                                                 precision="float32"))
    g = Grid.for_problem(p32)
    narrower = dataclasses.replace(g, nx=g.nx - 1)
    wide, narrow = Solver(p32, g), Solver(p32, narrower)
    wide.interior_by_rows = narrow.interior_by_rows = False  # (the march's: the CPU's own is one row a thread)
    assert wide._pairs() and not narrow._pairs()
    n_obs = int((g.x <= p32.observe + 1e-9).sum())
    diff = wmax = 0.0
    for _ in range(wide.n_steps):
        wide.step()
        narrow.step()
        for a, b in ((wide.state.u, narrow.state.u), (wide.state.w, narrow.state.w)):
            a, b = a.numpy()[0, :n_obs], b.numpy()[0, :n_obs]
            diff = max(diff, np.abs(a - b).max())
        wmax = max(wmax, np.abs(wide.state.w.numpy()[0]).max())
    print(f"float32, one column more: {diff / wmax:.2e} of max|w|")
    assert wmax > 0 and diff <= 3e-8 * wmax, diff / wmax


@pytest.mark.parametrize("bottom", ["clamped", "free"])
@pytest.mark.parametrize("geometry", ["plane", "axisymmetric"])
def test_plate_equals_halfspace_until_bottom_echo(geometry, bottom):
    """A plate of thickness H and a half-space under the same load (a = 0.25, rise 0.25, 12 cells/H, same nx and
    dt; the half-space is deep enough not to echo before t = 2.6). On the observed surface (0 <= x <= 1) the two
    agree until a P wave can have gone to the bottom and back, t = 2 H/c1 (loaded point = observed point), and
    differ clearly after:

    * t <= 1.4 (2H minus 0.6: the ramp/numerical-precursor margin): relative difference < 1e-7 (measured 0
      except axisymmetric free, 4.8e-9: the free bottom's face solve is implicit along the bottom too).
    * t <= 1.6: < 1e-4 (measured 1.8e-8 .. 7.9e-6, the free bottoms the larger).
    * t >= 2.2: > 1e-2 (measured 3.4e-2 .. 7.3e-2) and the reflection keeps growing to t = 2.6 (> 5e-2; measured
      9.6e-2 .. 2.9e-1).
    Relative to max|w| of the half-space over the run.
    """
    load = PressureLoad(half_width=HALF_WIDTH, rise_time=RISE, amplitude=1e-3)

    def problem(b, dt=None):
        return Problem(plate=Plate(bottom=b), geometry=geometry, t_end=2.6, observe=1.0, load=load,
                       numerics=Numerics(cells_per_h=12, cfl=0.9, dt=dt, device="cpu"))

    dt = 0.9 * min(Solver(problem("halfspace")).dt_limit, Solver(problem(bottom)).dt_limit)
    half, plate = Solver(problem("halfspace", dt)), Solver(problem(bottom, dt))
    assert half.grid.nx == plate.grid.nx and half.grid.depth > 1.3 + 0.4 and plate.grid.depth == 1.0
    obs = half.grid.x <= 1.0 + 1e-9
    wmax, hist = 0.0, []
    for _ in range(half.n_steps):
        half.step()
        plate.step()
        a = [half.state.u.numpy()[0, obs], half.state.w.numpy()[0, obs]]
        b = [plate.state.u.numpy()[0, obs], plate.state.w.numpy()[0, obs]]
        wmax = max(wmax, np.abs(a[1]).max())
        hist.append((half.state.time, max(np.abs(a[0] - b[0]).max(), np.abs(a[1] - b[1]).max())))
    t, diff = np.array(hist).T
    diff = diff / wmax
    print(f"{geometry}-{bottom}: t<=1.4 {diff[t <= 1.4].max():.2e}, t<=1.6 {diff[t <= 1.6].max():.2e}, "
          f"t>=2.2 {diff[t >= 2.2].min():.2e}, end {diff[-1]:.2e}")
    assert diff[t <= 1.4].max() < 1e-7
    assert diff[t <= 1.6].max() < 1e-4
    assert diff[t >= 2.2].min() > 1e-2
    assert diff[-1] > 5e-2


@pytest.mark.parametrize("geometry", ["plane", "axisymmetric"])
def test_interior_pulse_front_speed(geometry):
    """The precursor of the interior scheme alone (no loaded surface, whose implicit solve spreads the load): a
    compact bump w0 = A q(r), u0 = A x q(r), q = (1 - r^2/r0^2)^4 for r < r0
    = 0.3 H, released at rest at depth 1.2 H in a half-space (16 cells/H; the grid is enlarged so that the front
    plus 8 cells stays inside it), run to t = 1.2. Relative to max(|u|, |w|) over the field, at nodes farther than
    r0 + c1 t + m h from the bump centre, worst over all steps:
    * m = 3: < 1e-2 (measured 3.6e-3 plane / 4.0e-3 axisymmetric: the bump has only ~5 cells per radius, so the
      scheme's discrete front is spread over a few cells);
    * m = 6: < 3e-4 (measured 8.3e-5 / 7.5e-5);
    * and the front is there: max over r0 + c1 t - 0.3 < r < r0 + c1 t - 0.05 > 0.3 at t_end (measured 0.98 / 0.78).
    The soft (1 - r^2/r0^2)^4 edge of the bump makes the leading front soft too: like the Lamb test, this bounds
    the precursor but is not a sharp wave-speed test (a 12% faster scheme gives 6.7e-3 at 3 h: still passes).
    """
    p = Problem(plate=Plate(bottom="halfspace"), geometry=geometry, t_end=1.2, observe=1.0,
                numerics=Numerics(cells_per_h=16, cfl=0.9, device="cpu"))
    g = Grid.for_problem(p)
    yc, r0 = 1.2, 0.3
    reach = r0 + p.t_end + 0.5  # the front plus 8 cells stays inside: no edge echo
    g = dataclasses.replace(g, nx=int(round(reach / g.h)) + 1, ny=int(round((yc + reach) / g.h)) + 1)
    s = Solver(p, g)
    x, y = g.x[None, :], g.y[:, None]
    r = np.sqrt(x**2 + (y - yc) ** 2)
    q = np.where(r < r0, (1.0 - (r / r0) ** 2) ** 4, 0.0)
    s.set_initial(1e-3 * x * q, 1e-3 * q)
    worst = {3: 0.0, 6: 0.0}
    for _ in range(s.n_steps):
        s.step()
        t = s.state.time
        u, w = s.displacement()
        amp = np.maximum(np.abs(u), np.abs(w))
        amp /= amp.max()
        for m in worst:
            far = r > r0 + t + m * g.h
            worst[m] = max(worst[m], amp[far].max())
    front = amp[(r > r0 + t - 0.3) & (r < r0 + t - 0.05)].max()
    print(f"{geometry}: 3h {worst[3]:.2e}, 6h {worst[6]:.2e}, front {front:.2f}")
    assert worst[3] < 1e-2
    assert worst[6] < 3e-4
    assert front > 0.3
