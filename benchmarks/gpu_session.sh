#!/usr/bin/env bash
# One GPU session's checks and measurements, in order of importance, each log to $OUT (or ./gpu-logs):
#   1. CPU/GPU agreement and captured-vs-eager equality (tests/test_devices.py)
#   2. the full contact step on the device, captured and eager (bench_step.py --scene contact)
#   3. the pressure-load step (bench_step.py --scene load)
# usage (on the GPU host, warp importable): bash benchmarks/gpu_session.sh [budget seconds, default 480]
set -u
out=${OUT:-gpu-logs}
mkdir -p "$out"
export PYTHONUNBUFFERED=1
budget=${1:-480}
start=$(date +%s)
left() { echo $(( budget - ($(date +%s) - start) )); }
nvidia-smi --query-gpu=name,driver_version,memory.total --format=csv | tee "$out/gpu.txt"
timeout $(( $(left) * 2 / 5 )) python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -s 2>&1 \
  | grep -v "^Module\|^Warp" | tee "$out/devices.log" | tail -25
timeout $(( $(left) * 2 / 3 )) python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 \
  --min-block 0.1 --eager-up-to 1e5 --sizes 1e4 1e5 2e5 1e6 1e7 1.6e7 1e8 2>&1 | tee "$out/bench_contact.log" | tail -22
timeout $(( $(left) - 10 )) python3 benchmarks/bench_step.py --device cuda --scene load --repeats 3 --min-block 0.1 \
  --eager-up-to 1e5 --sizes 1e4 1e6 1e8 2>&1 | tee "$out/bench_load.log" | tail -16
echo "gpu session done in $(( $(date +%s) - start )) s"
