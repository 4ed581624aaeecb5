"""The Rerun recording writer (warpplate.output): what it logs is what the solver computed, the file holds the
default blueprint, partial runs stay readable, failed runs leave nothing, and the solver runs without rerun."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest
import rerun as rr

from warpplate.output.readback import entity_paths, has_blueprint, read_series, read_static, read_strips
from warpplate.output.recording import RecordingWriter, diverging_rgb
from warpplate.output.runner import run_with_outputs
from warpplate.scenes import paper_case

rr.set_strict_mode(True)


@pytest.fixture(scope="module")
def sphere_run(tmp_path_factory):
    path = tmp_path_factory.mktemp("rec") / "sphere.rrd"
    problem = paper_case("sphere", "free", cells_per_h=10, t_end=1.5, device="cpu")
    res = run_with_outputs(problem, record=path, scene={"case": "sphere"}, profile_every=3, field_every=5)
    return path, res


def test_logged_equals_read_back(sphere_run):
    path, res = sphere_run
    log = res.logged
    h = res.history
    np.testing.assert_array_equal(log["force"], [c.force for c in h])
    for key, entity in (("force", "contact/force"), ("radius", "contact/radius"),
                        ("plate_kinetic", "energy/plate_kinetic"), ("total", "energy/total"),
                        ("indenter_kinetic", "energy/indenter_kinetic")):
        idx, val = read_series(path, entity)
        np.testing.assert_array_equal(val, log[key], err_msg=entity)
    idx, strips = read_strips(path, "profiles/sigma_zz")
    np.testing.assert_array_equal(idx, log["profile_step"])
    assert list(idx) == [3, 6, 9, 12, 15, 18, 20]
    for s, k in zip(strips, range(len(idx))):
        np.testing.assert_array_equal(s[:, 1], np.float32(log["profile_sigma_zz"][k]))
    assert list(log["field_step"]) == [5, 10, 15, 20]


def test_contents_static_and_blueprint(sphere_run):
    path, res = sphere_run
    ents = entity_paths(path)
    for e in ("/contact/force", "/contact/radius", "/indenter/penetration", "/indenter/velocity",
              "/energy/total", "/profiles/sigma_zz", "/profiles/sigma_rr", "/profiles/sigma_rz", "/profiles/u_z",
              "/geometry/surface", "/geometry/indenter", "/geometry/plate", "/fields/sigma_zz", "/fields/sigma_rr",
              "/fields/sigma_rz", "/fields/sigma_tt", "/scene/parameters", "/scene/description"):
        assert e in ents, e
    p = read_static(path)
    assert p["case"] == "sphere" and p["nx"] == res.solver.grid.nx and p["rerun_version"] == rr.__version__
    assert "lateral" in p["domain"]
    assert has_blueprint(path)


def test_impact_energy_is_conserved(sphere_run):
    path, res = sphere_run
    _, total = read_series(path, "energy/total")
    e0 = 0.5 * res.solver.problem.drive.mass * res.solver.problem.drive.velocity**2
    assert abs(total - e0).max() < 1e-3 * e0


def test_deformed_surface_and_indenter(sphere_run):
    path, res = sphere_run
    idx, surf = read_strips(path, "geometry/surface")
    _, ind = read_strips(path, "geometry/indenter")
    x = res.solver.grid.x
    assert surf[-1].shape == (2 * len(x) - 1, 2)
    np.testing.assert_allclose(surf[-1][len(x) - 1:, 1], res.logged["profile_u_z"][-1], rtol=1e-6, atol=1e-7)
    tip = ind[-1][len(ind[-1]) // 2]
    assert tip[0] == 0 and abs(tip[1] - res.history[-1].penetration) < 1e-6


def test_abort_leaves_nothing(tmp_path):
    problem = paper_case("cone", "clamped", cells_per_h=10, t_end=1.5, device="cpu")
    from warpplate.solver import Solver

    w = RecordingWriter(tmp_path / "x.rrd", Solver(problem))
    assert w.file.tmp.exists()
    w.abort()
    assert list(tmp_path.iterdir()) == []


def test_failure_removes_partial_files(tmp_path, monkeypatch):
    from warpplate.solver import Solver

    problem = paper_case("wedge", "clamped", cells_per_h=10, t_end=1.5, device="cpu")
    real, calls = Solver.advance, []

    def advance(self, steps):  # (a failure as the 5th step starts, whatever the batches)
        for _ in range(steps):
            calls.append(1)
            if len(calls) == 5:
                raise RuntimeError("boom")
            real(self, 1)

    monkeypatch.setattr(Solver, "advance", advance)
    with pytest.raises(RuntimeError):
        run_with_outputs(problem, record=tmp_path / "w.rrd", csv=tmp_path / "w.csv")
    assert list(tmp_path.iterdir()) == []


def test_colormap():
    f = np.array([[-2.0, 0.0, 1.0, 2.0]])
    img = diverging_rgb(f, 2.0)
    assert img.dtype == np.uint8 and img.shape == (1, 4, 3)
    assert img[0, 0, 2] > img[0, 0, 0] and img[0, 3, 0] > img[0, 3, 2]  # blue compression, red tension
    m = diverging_rgb(f[:, 1:], 2.0, mirror="odd")
    np.testing.assert_array_equal(m[0, 0], img[0, 0])  # f(-x) = -f(x): the left end is -2


def test_solver_runs_without_rerun():
    code = ("import sys; from warpplate.output.runner import run_with_outputs; from warpplate.scenes import "
            "paper_case; r = run_with_outputs(paper_case('cone', cells_per_h=8, t_end=1.0, device='cpu')); "
            "assert r.steps > 0; assert 'rerun' not in sys.modules, 'rerun was imported'")
    subprocess.run([sys.executable, "-c", code], check=True, capture_output=True)
