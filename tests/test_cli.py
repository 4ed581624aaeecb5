"""The `warpplate` CLI, driven in-process (typer.testing.CliRunner) on the CPU at a small resolution: each case is
recorded and read back, and the logged series equal a direct `run_contact` of the same problem, step for step."""

from __future__ import annotations

import numpy as np
import pytest
import rerun as rr
from typer.testing import CliRunner

from warpplate_cli.main import app, build_problem

rr.set_strict_mode(True)
runner = CliRunner()
SMALL = ["--cells-per-h", "10", "--t-end", "1.5", "--device", "cpu", "-q"]


def invoke(*args):
    return runner.invoke(app, [str(a) for a in args])


def leftovers(folder, keep=()):
    return sorted(p.name for p in folder.rglob("*") if p.name not in keep)


@pytest.mark.parametrize("case", ["sphere", "cone", "wedge"])
def test_case_recording_matches_solver(case, tmp_path):
    from warpplate.output import read_history_csv
    from warpplate.output.readback import has_blueprint, read_series, read_static, read_strips
    from warpplate.scenes import paper_case, run_contact

    rec, csv = tmp_path / f"{case}.rrd", tmp_path / f"{case}.csv"
    res = invoke("simulate", "--case", case, *SMALL, "--record", rec, "--csv", csv)
    assert res.exit_code == 0, res.output
    assert leftovers(tmp_path) == sorted([rec.name, csv.name])  # no temporary files left

    # the CLI's defaults are the paper's case
    problem = paper_case(case, "clamped", cells_per_h=10, t_end=1.5, device="cpu")
    assert build_problem({"case": case, "cells_per_h": 10, "t_end": 1.5, "device": "cpu"}) == problem
    params = read_static(rec)
    assert params["case"] == case and params["cells_per_h"] == 10 and params["bottom"] == "clamped"
    assert read_static(rec, "scene/status")["status"] == "completed"
    assert has_blueprint(rec)
    pe = int(params["profile_every"])
    run, _ = run_contact(problem, profile_every=pe)
    n = len(run.time)
    steps = np.arange(1, n + 1)

    for entity, expect in (("contact/force", run.force), ("contact/radius", run.contact_radius),
                           ("indenter/penetration", run.penetration), ("indenter/velocity", run.velocity)):
        idx, val = read_series(rec, entity)
        np.testing.assert_array_equal(idx, steps)
        np.testing.assert_allclose(val, expect, rtol=1e-13, atol=1e-15, err_msg=entity)
    t_idx, _ = read_series(rec, "contact/force", index="time")
    np.testing.assert_allclose(t_idx, run.time, atol=1e-9)  # the duration timeline has ns resolution

    table = read_history_csv(csv)
    np.testing.assert_array_equal(table["step"], steps)
    for col, expect in (("t", run.time), ("penetration", run.penetration), ("velocity", run.velocity),
                        ("force", run.force), ("contact_radius", run.contact_radius)):
        np.testing.assert_array_equal(table[col], expect, err_msg=col)

    # surface stresses of every logged step
    pidx, strips = read_strips(rec, "profiles/sigma_zz")
    assert list(pidx[:-1]) == list(range(pe, n + 1, pe))[: len(pidx) - 1] and pidx[-1] == n
    by_step = dict(zip(run.profile_steps.tolist(), range(len(run.profile_steps))))
    common = [s for s in pidx if s in by_step]
    assert len(common) >= len(pidx) - 1
    for name, key in (("sigma_zz", "sigma_yy"), ("sigma_rr", "sigma_xx"), ("sigma_rz", "sigma_xy"), ("u_z", "w")):
        pidx, strips = read_strips(rec, f"profiles/{name}")
        for s, strip in zip(pidx, strips):
            if s in by_step:
                # rerun stores line-strip points as float32 (Vec2D): equal after the same rounding
                np.testing.assert_array_equal(strip[:, 0], run.x.astype(np.float32))
                np.testing.assert_array_equal(strip[:, 1], run.profiles[key][by_step[s]].astype(np.float32))
    # the summary's largest tensile radial stress is the solver's, over every step
    val, r, t = run.max_tension
    assert f"sigma_rr = {val:.4g}" in res.output and f"r/H = {r:.4g}" in res.output
    assert f"peak force P = {run.force.min():.5g}" in res.output
    assert "domain: lateral" in res.output and "steps/s on cpu" in res.output


def test_default_record_path_and_scene_file(tmp_path, monkeypatch):
    from warpplate.output.readback import read_static

    monkeypatch.chdir(tmp_path)
    scene = tmp_path / "scene.toml"
    scene.write_text('case = "cone"\nbottom = "free"\nt_end = 9.0\ncells-per-h = 10\ntan_theta = 0.12\n')
    res = invoke("simulate", "--scene", scene, "--t-end", "1.5", "--device", "cpu", "-q")  # the command line wins
    assert res.exit_code == 0, res.output
    rec = tmp_path / "recordings" / "cone-free.rrd"
    params = read_static(rec)
    assert params["t_end"] == 1.5 and params["tan_theta"] == 0.12 and params["bottom"] == "free"


BAD = [
    (["--case", "ball"], "--case"),
    (["--thickness", "-1"], "--thickness"),
    (["--t-end", "-1"], "--t-end"),
    (["--t-end", "0"], "--t-end"),
    (["--poisson", "0.5"], "--poisson"),
    (["--poisson", "-1.5"], "--poisson"),
    (["--mass", "0"], "--mass"),
    (["--mass", "-3"], "--mass"),
    (["--velocity", "1.5"], "--velocity"),
    (["--cells-per-h", "4"], "--cells-per-h"),
    (["--case", "wedge", "--cells-per-h", "8"], "--cells-per-h"),
    (["--case", "cone", "--radius", "3"], "--radius"),
    (["--profile-every", "0"], "--profile-every"),
    (["--bottom", "halfspace", "--absorbing", "0.1"], "--absorbing"),
    (["--face-solve", "thomas"], "--face-solve"),
    (["--boundary-tol", "1e-8"], "--boundary-tol"),  # the sweeps' tolerance, without the sweeps
    (["--boundary-max-sweeps", "50"], "--boundary-max-sweeps"),
    (["--face-solve", "sweeps", "--boundary-tol", "0.5"], "--boundary-tol"),
]


@pytest.mark.parametrize("args,option", BAD, ids=[" ".join(a) for a, _ in BAD])
def test_bad_input(args, option, tmp_path):
    rec, csv = tmp_path / "out.rrd", tmp_path / "out.csv"
    res = invoke("simulate", *SMALL, *args, "--record", rec, "--csv", csv)
    assert res.exit_code == 2, res.output
    assert option in res.output and "allowed" in res.output.lower() or "not one of" in res.output
    assert leftovers(tmp_path) == []


def test_bad_input_messages_are_one_line(tmp_path):
    res = invoke("simulate", *SMALL, "--poisson", "0.7", "--record", tmp_path / "a.rrd")
    assert res.exit_code == 2
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert lines == ["error: --poisson: poisson = 0.7 is out of range: allowed -1 < nu < 0.5"]
    res = invoke("simulate", "--cells-per-h", "5", "--t-end", "1.0", "--record", tmp_path / "a.rrd")
    assert res.exit_code == 2 and "too coarse" in res.output and "allowed --cells-per-h >= " in res.output


@pytest.mark.parametrize("target", ["blocker/out.rrd", "out.txt", "."])
def test_unwritable_record_path(target, tmp_path):
    (tmp_path / "blocker").write_text("a file, not a folder")
    res = invoke("simulate", *SMALL, "--record", tmp_path / target)
    assert res.exit_code == 2, res.output
    assert "--record" in res.output and "allowed" in res.output
    assert leftovers(tmp_path) == ["blocker"]


def test_unwritable_csv_path(tmp_path):
    (tmp_path / "blocker").write_text("x")
    res = invoke("simulate", *SMALL, "--record", tmp_path / "a.rrd", "--csv", tmp_path / "blocker" / "a.csv")
    assert res.exit_code == 2 and "--csv" in res.output
    assert leftovers(tmp_path) == ["blocker"]


@pytest.mark.parametrize("text,needle", [
    ("t_end = = 2\n", "malformed TOML"),
    ("colour = 3\n", "unknown key 'colour'"),
    ('poisson = "a quarter"\n', "allowed a number"),
    ('case = "ball"\n', "allowed sphere | cone | wedge"),
    ("poisson = 0.7\n", "--poisson"),
])
def test_malformed_scene_file(text, needle, tmp_path):
    scene = tmp_path / "scene.toml"
    scene.write_text(text)
    res = invoke("simulate", *SMALL, "--scene", scene, "--record", tmp_path / "a.rrd", "--csv", tmp_path / "a.csv")
    assert res.exit_code == 2, res.output
    assert needle in res.output and len([ln for ln in res.output.splitlines() if ln.strip()]) == 1
    assert leftovers(tmp_path) == ["scene.toml"]


def test_missing_scene_file(tmp_path):
    res = invoke("simulate", *SMALL, "--scene", tmp_path / "none.toml", "--record", tmp_path / "a.rrd")
    assert res.exit_code == 2 and "--scene" in res.output and leftovers(tmp_path) == []


def test_ctrl_c_keeps_a_readable_recording_and_csv(tmp_path, monkeypatch):
    from warpplate.output import read_history_csv
    from warpplate.output.readback import read_series, read_static
    from warpplate.solver import Solver

    real_advance, calls = Solver.advance, []

    def advance(self, steps):  # (a Ctrl-C as the 8th step starts, whatever the batches)
        for _ in range(steps):
            calls.append(1)
            if len(calls) == 8:
                raise KeyboardInterrupt
            real_advance(self, 1)

    monkeypatch.setattr(Solver, "advance", advance)
    rec, csv = tmp_path / "run.rrd", tmp_path / "run.csv"
    res = invoke("simulate", *SMALL, "--record", rec, "--csv", csv)
    assert res.exit_code == 130, res.output
    assert "interrupted after step 7" in res.output and "hold the 7 steps done" in res.output
    assert leftovers(tmp_path) == ["run.csv", "run.rrd"]
    idx, force = read_series(rec, "contact/force")
    assert list(idx) == list(range(1, 8))
    assert list(read_history_csv(csv)["step"]) == list(range(1, 8))
    np.testing.assert_array_equal(read_history_csv(csv)["force"], force)
    assert read_static(rec, "scene/status")["status"] == "interrupted after step 7"


def test_cases_lists_the_presets():
    res = invoke("cases")
    assert res.exit_code == 0
    for word in ("sphere", "cone", "wedge", "R0/H = 5", "tan(theta) = 0.1", "impact", "constant speed"):
        assert word in res.output


def test_replay(tmp_path, monkeypatch):
    res = invoke("replay", tmp_path / "none.rrd")
    assert res.exit_code == 2 and "allowed an existing .rrd file" in res.output
    f = tmp_path / "x.rrd"
    f.write_bytes(b"")
    for var in ("DISPLAY", "WAYLAND_DISPLAY", "WAYLAND_SOCKET"):
        monkeypatch.delenv(var, raising=False)
    res = invoke("replay", f)
    assert res.exit_code == 1 and "rerun --web-viewer --bind 127.0.0.1" in res.output


@pytest.mark.parametrize("cmd", [[], ["simulate"], ["cases"], ["replay"], ["lamb"]])
def test_help(cmd):
    res = invoke(*cmd, "--help")
    assert res.exit_code == 0 and "Usage" in res.output


def test_simulate_help_names_every_option():
    import re

    res = runner.invoke(app, ["simulate", "--help"], terminal_width=200)
    text = re.sub(r"\x1b\[[0-9;]*m", "", res.output)
    for opt in ("--case", "--bottom", "--t-end", "--cells-per-h", "--velocity", "--poisson", "--radius",
                "--tan-theta", "--mass", "--device", "--precision", "--record", "--csv", "--scene", "--face-solve",
                "--boundary-tol"):
        assert opt in text, opt


def test_accuracy_chooses_the_resolution(tmp_path):
    """--accuracy: two pilots, the chosen cells/H and an a-posteriori estimate are printed, the CSV is written;
    with --cells-per-h, or out of range, it is refused (exit 2, nothing written)."""
    csv = tmp_path / "a.csv"
    res = invoke("simulate", "--case", "cone", "--bottom", "halfspace", "--t-end", "1.5", "--accuracy", "0.05",
                 "--no-record", "--csv", csv, "-q")
    assert res.exit_code == 0, res.output
    assert "pilot runs at" in res.output and "estimated force-history error" in res.output
    chosen = int(res.output.split(" cells/H, predicted")[0].rsplit(" ", 1)[-1])
    assert chosen >= 20 and csv.exists()
    for bad in (["--accuracy", "2"], ["--accuracy", "0.01", "--cells-per-h", "20"]):
        out = tmp_path / "b.csv"
        res = invoke("simulate", *bad, "--no-record", "--csv", out)
        assert res.exit_code == 2 and "--accuracy" in res.output and not out.exists()


def test_absorbing_layer_from_the_command_line(tmp_path):
    """--absorbing ends the half-space with the layer: a smaller grid than causality sizing, reported in the
    domain line, and the impact's peak force within 1% of the causality-sized run's."""
    import re

    out = {}
    for extra in ([], ["--absorbing", "7"]):
        res = invoke("simulate", "--bottom", "halfspace", "--t-end", "30", "--cells-per-h", "10",
                     "--stop-at-separation", "--no-record", "-q", *extra)
        assert res.exit_code == 0, res.output
        peak = float(re.search(r"peak force P = (-?[0-9.]+)", res.output).group(1))
        nodes = re.search(r"(\d+) x (\d+) nodes", res.output)
        out[bool(extra)] = (peak, int(nodes.group(1)) * int(nodes.group(2)), res.output)
    assert "absorbing layer 4" in out[True][2]
    assert out[True][1] * 2 < out[False][1]
    assert out[True][0] == pytest.approx(out[False][0], rel=0.01)


def test_face_solve_from_the_command_line(tmp_path):
    """--face-solve sweeps (with its tolerance) and the default direct solve give the same peak force to the
    digits printed; the summary says which solve ran."""
    import re

    out = {}
    for extra in ([], ["--face-solve", "sweeps", "--boundary-tol", "1e-11"]):
        res = invoke("simulate", *SMALL, "--no-record", "-q", *extra)
        assert res.exit_code == 0, res.output
        out[bool(extra)] = (re.search(r"peak force P = (-?[0-9.]+)", res.output).group(1), res.output)
    assert out[False][0] == out[True][0]
    assert "solved directly" in out[False][1] and "Gauss-Seidel sweeps per step" in out[True][1]
