#!/usr/bin/env bash
# The short GPU session (when little device time is left): the direct face solve against the sweeps on the GPU
# and captured against eager (tests/test_devices.py, those tests), then the full contact step with both face
# solves side by side at 1e4, 2e5 and 1.6e7 points, kernel by kernel (bench_step --profile). Logs to $OUT.
set -u
out=${OUT:-gpu-logs}
mkdir -p "$out"
export PYTHONUNBUFFERED=1
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv | tee "$out/gpu.txt"
timeout 150 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py -k "direct_solve_and_sweeps or captured" \
  2>&1 | grep -v "^Module\|^Warp" | tee "$out/devices-face-solve.log" | tail -12
timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 \
  --sizes 1e4 2e5 1.6e7 --copy-mib 512 --profile --face-solve direct sweeps 2>&1 | grep -v "^Module\|^Warp" \
  | tee "$out/bench-contact-face-solve.log" | tail -34
