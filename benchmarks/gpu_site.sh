#!/usr/bin/env bash
# gpu_site.sh: the wheels of ../shared/gpu/pack-wheels (.gpu/part-*) as one installed site, xz-compressed and cut
# into two parts (.gpu/xz-0, .gpu/xz-1, 52 MiB at most), so that a GPU lease needs two upload calls, not three.
# Warp's tests and examples are left out (8 MB the benchmarks do not use). Run from the repository's root:
#   ../shared/gpu/pack-wheels warp-lang==1.19.0 pytest    # (once: .gpu/part-*)
#   bash benchmarks/gpu_site.sh
# then one run per part (carry [".gpu/xz-K"], command "mkdir -p ~/parts && cp .gpu/xz-K ~/parts/"), the last one
# followed by the line this script prints.
set -euo pipefail
ls .gpu/part-* >/dev/null
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cat .gpu/part-* | tar -x -C "$work"
mkdir "$work/site"
for w in "$work"/wheels/*.whl; do python3 -m zipfile -e "$w" "$work/site"; done
rm -rf "$work/site/warp/tests" "$work/site/warp/examples"
rm -f .gpu/xz-*
tar -C "$work/site" -c . | xz -9 -T0 | split -b 52M -d -a 1 - .gpu/xz-
ls -l .gpu/xz-*
echo "on the host, after the last part: mkdir -p ~/site && cat ~/parts/xz-* | python3 -c \"import sys, tarfile;" \
     "tarfile.open(fileobj=sys.stdin.buffer, mode='r|xz').extractall('\$HOME/site')\" && export PYTHONPATH=~/site:\$PWD"
