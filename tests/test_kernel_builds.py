"""A Solver's construction declares and builds every kernel module its run launches (``Solver._prepare_kernels``):
no module is built, or loaded from the kernel cache, after it on the CPU, for each kind of scene. Run in a fresh
process, where no earlier test has declared an overload (Warp's overloads are global to a process)."""

from __future__ import annotations

import subprocess
import sys

import pytest

SCRIPT = r"""
import sys
import warp as wp
from warp._src.context import Module

from warpplate import scenes
from warpplate.solver import Solver

loads = []  # (module name) of each load that built a module or read it from the cache
load = Module.load


def counted(self, *args, **kwargs):
    before = {id(e) for e in self.execs.values()}
    out = load(self, *args, **kwargs)
    if out is not None and id(out) not in before:
        loads.append(self.name)
    return out


Module.load = counted
prepare = Solver._prepare_kernels
marks = []


def prepared(self):
    prepare(self)
    marks.append(len(loads))


Solver._prepare_kernels = prepared
case = sys.argv[1]
if case == "lamb":
    scenes.run_lamb(scenes.lamb_problem(cells_per_h=10, device="cpu"), n_times=4)
else:
    name, bottom, precision = case.split("-")
    scenes.run_contact(scenes.paper_case(name, bottom, cells_per_h=10, t_end=1.5, precision=precision,
                                         device="cpu"))
print("built at construction:", loads[:marks[-1]])
print("built later:", loads[marks[-1]:])
"""


@pytest.mark.parametrize("case", ["sphere-clamped-float64", "sphere-clamped-float32", "cone-free-float64",
                                  "wedge-halfspace-float64", "lamb"])
def test_a_run_builds_no_kernel_module_after_its_solver_is_made(case):
    out = subprocess.run([sys.executable, "-c", SCRIPT, case], capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    lines = dict(line.split(": ", 1) for line in out.stdout.splitlines() if line.startswith("built "))
    assert lines["built later"] == "[]", out.stdout
    assert "warpplate.kernels.elastodynamics" in lines["built at construction"], out.stdout
