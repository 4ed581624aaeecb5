"""How the interior update is launched on CUDA: the occupancy arithmetic that ``Solver._spare_sm`` relies on,
and the register-capped build of the march (``Solver.interior_registers``, ``elastodynamics.march_kernel``),
which must give the march's result (on the CPU the cap is ignored, so this checks the build and the solver's
use of it; tests/test_devices.py checks it bit for bit on a GPU)."""

import numpy as np

from warpplate.device import resident_blocks
from warpplate.kernels import elastodynamics as E
from warpplate.scenes import paper_case, run_contact
from warpplate.solver import Solver


def test_resident_blocks_by_registers_and_threads():
    """``device.resident_blocks`` against the CUDA occupancy rules worked by hand for an H100 (sm_90: 65536
    registers in units of 256 per warp, 2048 threads, 32 blocks an SM) and an sm_89 card."""
    assert resident_blocks(96, 256) == 2  # the march in float32: 3072 registers a warp, 24576 a block
    assert resident_blocks(96, 512) == 1  # 49152 of 65536
    assert resident_blocks(126, 512) == 1  # float64: rounded up to 128 a thread, exactly 65536
    assert resident_blocks(130, 512) == 0  # more than an SM holds
    assert resident_blocks(255, 256) == 1  # the search's block: 256 x 256
    assert resident_blocks(64, 1024) == 1 and resident_blocks(65, 1024) == 0  # the march capped at 64
    assert resident_blocks(32, 256) == 8  # 2048 threads an SM
    assert resident_blocks(16, 32) == 32  # 32 blocks an SM
    assert resident_blocks(32, 256, arch=89) == 6 and resident_blocks(16, 32, arch=89) == 16


def test_register_capped_march_equals_the_march_through_a_contact_run():
    """The paper's sphere on a free plate with the march built with at most 64 registers a thread: the contact
    history and the final field bit for bit against the march as compiled."""
    assert E.march_kernel(64) is E.march_kernel(64) and E.march_kernel(64) is not E.advance_interior
    p = paper_case("sphere", "free", cells_per_h=14, t_end=1.0, device="cpu")
    runs = []
    for registers in (None, 64):
        s = Solver(p)
        s.interior_registers = registers
        assert (s._march() is E.advance_interior) == (registers is None)
        run = run_contact(p, solver=s)[0]
        runs.append((run, s.displacement()))
    (a, (ua, wa)), (b, (ub, wb)) = runs
    assert np.abs(a.force).max() > 0
    for name in ("force", "contact_radius", "trials"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    np.testing.assert_array_equal(ua, ub)
    np.testing.assert_array_equal(wa, wb)
