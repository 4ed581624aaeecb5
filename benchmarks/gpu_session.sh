#!/usr/bin/env bash
# One GPU session's checks and measurements, each logged to $OUT (or ./gpu-logs); run the parts in order:
#   bash benchmarks/gpu_session.sh devices   CPU/GPU agreement, captured-vs-eager equality (tests/test_devices.py)
#   bash benchmarks/gpu_session.sh contact   the full contact step, captured and eager (bench_step --scene contact),
#                                            the direct face solve and the sweeps, one and two streams, side by side
#   bash benchmarks/gpu_session.sh face-solve the short session: the direct face solve against the sweeps on the
#                                            GPU, captured against eager, two streams against one (those tests of
#                                            tests/test_devices.py), then the contact step with both solves, on
#                                            one and two streams, at 1e4, 2e5 and 1.6e7 points
#   bash benchmarks/gpu_session.sh short     the least: two streams on the GPU (tests), the contact
#                                            step (direct solve) at 1e4 and 1.6e7 on one and two streams
#   bash benchmarks/gpu_session.sh solves    the direct face solve against the sweeps, the contact step at 1e4 and 1.6e7
#   bash benchmarks/gpu_session.sh phases    the contact search phase by phase and its block primitives
#                                            (search_phases.py: 1e4, 2e5, 1.6e7, both solves and precisions)
#   bash benchmarks/gpu_session.sh baseline  the same with the tree in .baseline (an older commit, side by side)
#   bash benchmarks/gpu_session.sh solves-test   the direct solve and the sweeps, CPU against GPU (those tests of
#                                            tests/test_devices.py)
#   bash benchmarks/gpu_session.sh baseline-solves  the solves part with the tree in .baseline
#   bash benchmarks/gpu_session.sh pcr       the least for the shared-memory PCR: its CPU-against-GPU tests (wide
#                                            faces, contact, direct against sweeps), then the solves part in this
#                                            tree and in .baseline, one after the other
#   bash benchmarks/gpu_session.sh pcr-lite  less of the same (for a short device budget): the wide-face and
#                                            contact tests, both solves at 1e4 and 1.6e7 here, at 1e4 in .baseline
#   bash benchmarks/gpu_session.sh spare     the shared-memory PCR and the interior leaving an SM free: their CPU-against-GPU
#                                            and spare-against-every-SM tests, then the contact step with both solves
#                                            at 1e4, 2e5 and 1.6e7, the interior leaving an SM free and over every SM (--overlap spare on)
#                                            (then baseline-solves for the tree before, and phases)
#   bash benchmarks/gpu_session.sh first     the least for this tree in one call: the wide-face, contact (direct) and
#                                            spare-SM tests (march as compiled and capped at 64 registers), both
#                                            solves at 1e4 and 2e5, and at 1.6e7 the march as compiled and capped
#   bash benchmarks/gpu_session.sh registers the march with a register cap against the compiler's count (its spare-SM
#                                            test, then bench_step --interior march march@48 march@64 march@80 at
#                                            2e5, 1.6e7 and 6.4e7 points, --overlap spare)
#   bash benchmarks/gpu_session.sh interior  the interior kernel: its register caps' spare-SM test, rows per thread
#                                            against a register cap (interior_rows.py --interior march march@48
#                                            march@64 at 2e5 and 1.6e7), then the contact step at 1e4, 2e5 and 1.6e7
#                                            as compiled and at 64 registers (with the host's part of a step)
#   bash benchmarks/gpu_session.sh tail      the top face's tail condensed out of the search: its GPU test (and
#                                            Solver.advance's graphs of several steps, the two streams' forks),
#                                            then the contact step at 2e5 and 1.6e7 with the direct solve, tail
#                                            on and off
#   bash benchmarks/gpu_session.sh final-tests  the condensed tail's and Solver.advance's GPU tests (and the two
#                                            streams' forks)
#   bash benchmarks/gpu_session.sh final-bench  then the contact step with both face solves at 1e4, 2e5 and 1.6e7,
#                                            tail on and off, --graph-steps many (one call each: a call is 10 min)
#   bash benchmarks/gpu_session.sh anatomy  the captured contact step taken apart (step_anatomy.py: with and without
#                                            its conditional node, the search, edges, interior, an empty node alone)
#   bash benchmarks/gpu_session.sh go       the step without a conditional node (the go slots of kernels/control.py):
#                                            step_anatomy, the contact step at 1e4, 2e5, 1.6e7 (both solves), then
#                                            the GPU tests of the step's graphs (overlapped, advance, captured, condensed)
#   bash benchmarks/gpu_session.sh go-lite  less of it: the two streams' and advance's GPU tests and the stop inside a
#                                            graph on the GPU, then step_anatomy at 1e4 and 1.6e7
#   bash benchmarks/gpu_session.sh tail2     the same with the second stream forked before the search (--fork
#                                            search), then the sweeps (whole faces) in float32 at 1e4, 2e5, 1.6e7
#   bash benchmarks/gpu_session.sh rows      rows per interior thread by grid size (interior_rows.py)
#   bash benchmarks/gpu_session.sh load      the pressure-load step (bench_step --scene load)
#   bash benchmarks/gpu_session.sh accuracy  speed against error on the GPU (speed_vs_error: sphere float64 and
#                                            float32 against an 80 cells/H reference, cone against the exact solution)
#   bash benchmarks/gpu_session.sh tests4   every GPU test (tests/test_devices.py, the CUDA cases of tests/test_advance.py),
#                                            the step without its conditional node the default
#   bash benchmarks/gpu_session.sh key4     less of tests4: the GPU tests of the step's graphs, streams, register caps, condensed
#                                            tail, advance and CPU-against-GPU contact, and the stop inside a graph on the GPU
#   bash benchmarks/gpu_session.sh mini4    the least of key4 (for a short lease): advance's graphs, the stop inside a graph,
#                                            the condensed tail and the contact scenes, CPU against GPU
#   bash benchmarks/gpu_session.sh anatomy4 step_anatomy at 1e4, 2e5, 1.6e7, then at 1e4 and 1.6e7 in .baseline (the tree before,
#                                            e.g. a981800: the fourth session's changes side by side)
#   bash benchmarks/gpu_session.sh phases4  the search phase by phase at 1e4 and 2e5, and the block primitives (a PCR level too)
#   bash benchmarks/gpu_session.sh rows4    rows per interior thread against a register cap (interior_rows.py --interior
#                                            march march@48 march@64 at 2e5, 1.6e7, 6.4e7)
#   bash benchmarks/gpu_session.sh bench4   the contact step, the solver's defaults, at 1e4 .. 6.4e7, the march as
#                                            compiled and at 64 registers
#   bash benchmarks/gpu_session.sh tests5   the GPU tests of the direct solve (its PCR on equations divided through by
#                                            their diagonal blocks, in the field's precision): CPU against GPU, wide faces,
#                                            the condensed tail
#   bash benchmarks/gpu_session.sh measure5 the search phase by phase and its primitives at 1e4 and 2e5, step_anatomy at
#                                            1e4, 2e5, 1.6e7 here and at 1e4, 2e5 in .baseline (e.g. 88a79d7)
#   bash benchmarks/gpu_session.sh bench5   the contact step at 1e4 and 2e5, both solves, here and in .baseline side by
#                                            side, then at 2e5 with the tail condensed in chunks of 16, 8 and 4 nodes
#   bash benchmarks/gpu_session.sh rows8    rows per interior thread (R = 1 .. 32, one node a thread at R = 1) at 2e5
#                                            and 1.6e7, the march as compiled and at 64 registers (never run at 1.6e7)
#   bash benchmarks/gpu_session.sh s8       the GPU tests of the fifth to seventh sessions' changes (finite flag, contact
#                                            CPU against GPU, condensed tail, the interior leaving an SM free), rows a
#                                            thread at 1.6e7 (march as compiled and at 64 registers), step_anatomy
#                                            1e4 .. 1.6e7 (at 25e7d5d it also ran the node-by-node interior, since removed)
#   bash benchmarks/gpu_session.sh s9       the direct solve's inverse from one reciprocal (surfaces.inverse22): its
#                                            CPU-against-GPU tests (contact, wide faces, condensed tail, direct
#                                            against sweeps), the search's phases and PCR level at 1e4 and 2e5, then
#                                            the contact step at 1e4 and 2e5 here and in .baseline
#   bash benchmarks/gpu_session.sh s10      the solver's defaults after face_solve auto's float32 rule (direct on
#                                            narrow faces): CPU against GPU, then step_anatomy at 1e4 .. 2e5
#   bash benchmarks/gpu_session.sh s11      the direct solve two equations a thread (surfaces.solve_paired_system):
#                                            its CPU-against-GPU tests (wide faces), then the contact step at 2e4, 3e4,
#                                            5e4 points, both solves, here and in .baseline (the tree before it)
#   bash benchmarks/gpu_session.sh short5   the least of them for a short lease: tests5, the contact step at 1e4 and 2e5
#                                            (both solves) here and in .baseline, the search's phases at 1e4
#   bash benchmarks/gpu_session.sh tests6   the GPU tests of the sixth session's changes and the fifth's solve: CPU against
#                                            GPU (the energy's new sum among them), wide faces, the condensed tail, the
#                                            finiteness flag
#   bash benchmarks/gpu_session.sh mini6    the least of tests6 (a short lease): the contact scenes CPU against GPU (the
#                                            reduced PCR), one CPU-against-GPU energy, the finiteness flag
#   bash benchmarks/gpu_session.sh bench6   the contact step at 1e4 and 2e5, both solves, here and in .baseline, then
#                                            check_cost.py (the blow-up check's finiteness test and energy) at 1e4 .. 1.6e7
#   bash benchmarks/gpu_session.sh s7      the first of a seventh-session lease: the GPU tests of mini6 and the condensed tail's (its
#                                            chunks in blocks of 32 now), then the contact step at 1e4 and 2e5 here and in .baseline
#   bash benchmarks/gpu_session.sh anatomy7 step_anatomy at 1e4, 2e5, 1.6e7 (its body split: the face force's kernel, the tail's
#                                            chunk solves in blocks of 32 and of 256, its interface solve), then the contact
#                                            step at 1.6e7 forked at the start and at the search (the body's kernels, in small
#                                            blocks now, may run beside the interior)
#   bash benchmarks/gpu_session.sh registers7 the march capped at 64 registers against the compiler's count at 1.6e7
#   bash benchmarks/gpu_session.sh s12     the march on pointers, 1 to 3 nodes ahead: its GPU tests (every build bit for bit,
#                                            the spare SM, contact CPU against GPU, captured)
#   bash benchmarks/gpu_session.sh s12-rows the interior alone (interior_rows.py at 1.6e7 and 1e8, march+1..3 here, the
#                                            march in .baseline)
#   bash benchmarks/gpu_session.sh s12-step the contact step, both solves, at 1e4 2e5 and at 1.6e7 1e8, here and in .baseline
#   bash benchmarks/gpu_session.sh s12-spare the interior leaving an SM free in the largest block an SM holds once: its GPU
#                                            tests, the contact step at 1.6e7 and 1e8 with the interior leaving an SM free,
#                                            over every SM and on one stream, here and in .baseline; step_anatomy there
#   bash benchmarks/gpu_session.sh s13     the contact step with the interior leaving an SM free and over every SM, at 1e4 .. 4e6
#                                            (the direct solve) and at 1.6e7, 1e8 (the sweeps; the direct solve: s12-spare)
#   bash benchmarks/gpu_session.sh s14-tests the GPU tests of the condensed tail, wide faces, advance's graphs, the finite flag
#   bash benchmarks/gpu_session.sh s14     the contact step with the solver's defaults (both solves) at 1e4, 2e5, 1.6e7, 1e8
#   bash benchmarks/gpu_session.sh s15     the march taking columns i -/+ 1 from the lanes beside: every march build's GPU
#                                            test, then the interior alone at 1.6e7 and 1e8 (march and lanes, 1-3 ahead,
#                                            register caps) beside its memory traffic without the stencil (--ceiling)
#                                            (s15 ran at 4eb2c6f, which had the lanes: Solver.interior_lanes)
#   (bench_step.py's --face-solve defaults to auto, the solver's choice, from the thirteenth session's end; every part
#    run before, s27 and earlier, timed the direct solve where it named none: s21 to s25 now name it, the parts
#    before need --face-solve direct added to repeat them)
#   (from s16 on, march+K is the march with the solver's prefetch and march+Kp0 without it; the parts before ran
#    at trees without the prefetch, where march+K was march+Kp0 of this tree)
#   bash benchmarks/gpu_session.sh s16     the march fetching the lines rows ahead into L2: every march build's GPU test,
#                                            the interior alone at 1.6e7 and 1e8 (2, 3 ahead; prefetch 4, 8, 16 rows)
#                                            beside the stencil-free traffic, without and with prefetch (--ceiling 0 8)
#   bash benchmarks/gpu_session.sh s16-rows the prefetch's distance: 1, 2, 3 ahead with 2 to 6 rows, at 1e6 .. 1e8
#   bash benchmarks/gpu_session.sh s16-step the contact step, the march without the prefetch (float32 3 ahead, float64 2:
#                                            the defaults before) and with it (1 and 2 ahead, 4 rows), 1e4 .. 1e8
#   bash benchmarks/gpu_session.sh s16-tests every march build's GPU test and the spare-SM ones (the defaults' builds)
#   bash benchmarks/gpu_session.sh s18     at 2e5 and 1.6e7 the search's phases (float64 direct), at 2e5 the step here and
#                                            in .baseline (ran at 1408a9f: the tail's summary in groups), the tail's chunks
#                                            of 4 to 32 nodes
#   bash benchmarks/gpu_session.sh s19     the condensed tail written and tested after the search over many blocks: its
#                                            GPU tests, the contact step at 2e5, 1e6, 1.6e7 here (chunks of 16 and 4) and in .baseline, the anatomy
#   bash benchmarks/gpu_session.sh s20     (ran at ec1b84e: the second stream forked before the tails' solves, chunks of
#                                            8) the contact step at 2e5, 1e6, 1.6e7 here (chunks of 8 and 16) and in
#                                            .baseline, then the condensed and overlapped GPU tests
#   bash benchmarks/gpu_session.sh s21     the tail written by its test's blocks (Solver.tail_written_in_test): its GPU
#                                            test and the condensed ones, then the contact step at 1e4, 2e5, 1e6, 1.6e7
#                                            and 1e8 with --tail auto auto+t side by side
#                                            (ran at 247fa89; since, the top's tail is always written by its test, and
#                                            the part runs its condensed tests and the direct solve's defaults)
#   bash benchmarks/gpu_session.sh s22     the search's chain at the higher priority with the fork at the step's start,
#                                            and the tail's summary joined by its test's last block: their GPU tests and
#                                            the condensed ones, then the contact step at 2e5 .. 1e8, --overlap auto
#                                            priority x --fork auto start, and at 2e5 .. 1.6e7 --tail auto auto+c
#                                            (ran at cc70073; Solver.tail_closed_in_test, +c, and its part removed since)
#   bash benchmarks/gpu_session.sh s23     where the chain at the higher priority, forked at the start, starts to pay:
#                                            the contact step at 2.5e7, 4e7, 6.4e7, --overlap on priority x --fork
#                                            search start
#   bash benchmarks/gpu_session.sh s24     the defaults with the chain at the higher priority from PRIORITY_FROM points: the
#                                            contact step at 1e4 .. 1e8, --overlap auto on (on: over every SM, the fork
#                                            at the search, the defaults before from 1e7 points), then the GPU tests
#                                            of the step's graphs, streams, priority, condensed tail and contact
#                                            (ran with PRIORITY_FROM float32 4e7, above the 4e7 grid's 39,999,300 points)
#   bash benchmarks/gpu_session.sh s25     the float32 defaults from 2.5e7 to 6.4e7 points after PRIORITY_FROM float32 = 39e6,
#                                            --overlap auto on
#   bash benchmarks/gpu_session.sh s26     whether the interior beside the search slows it: the search's phases at 1.6e7 and 2.5e7
#                                            (direct), alone on the device and beside the interior (--streams one two),
#                                            then step_anatomy at 1.6e7 (ran on an H200 with "| head -12", which
#                                            stopped the search's phases after 1.6e7; now grep)
#   bash benchmarks/gpu_session.sh s27     float32 with the solver's own choice on wide faces (the sweeps) against the direct
#                                            solve (bench_step's default): the contact step at 2e5, 1.6e7, 4e7, 1e8
#   bash benchmarks/gpu_session.sh s34-test  the block reductions' GPU test and the contact scenes' CPU-against-GPU tests
#   bash benchmarks/gpu_session.sh s34-here  the contact step at the defaults, 1e4 .. 1.6e7, both precisions (s34-base:
#                                            the same in .baseline); s34-phases: search_phases.py with the primitives
#   bash benchmarks/gpu_session.sh s35-here  the same with 2e6 and 4e6 points (s35-base: in .baseline); s35-small-here,
#                                            s35-small-base: 1e4, 5e4, 2e5 only; s36-prims: the block primitives alone
#   bash benchmarks/gpu_session.sh s37-test  the direct solve four equations a thread (surfaces.solve_quad_system):
#                                            the wide faces' and the contact scenes' CPU-against-GPU tests, and
#                                            the block reductions' (a sweep's one reduction, block_vector_max)
#   bash benchmarks/gpu_session.sh s37-solves  the contact step from 1e4 to 2.6e5 points, both precisions, the
#                                            direct solve and the sweeps, the tail as the solver chooses and on
#                                            (a face held four a thread condensed too)
#   bash benchmarks/gpu_session.sh s37-small-here  the contact step at the defaults, 1e4 .. 4e5 points, both
#                                            precisions (s37-small-base: the same in .baseline)
#   bash benchmarks/gpu_session.sh s37-phases-here  the search phase by phase, the sweeps at 1e5 and 2e5 points
#                                            (s37-phases-base: in .baseline)
#   bash benchmarks/gpu_session.sh s37-large-here  the same from 1e4 to 1.6e7 points (s37-large-base76: in
#                                            .baseline76, the tree of 76ac119)
#   bash benchmarks/gpu_session.sh s37-f64-mid  the float64 step at 2e6 and 4e6 points, .baseline76 and here twice
#   bash benchmarks/gpu_session.sh s38-anatomy-here  the float64 step at 1e6 .. 4e6 taken apart (step_anatomy.py;
#                                            s38-anatomy-base76: in .baseline76); s38-phases-here, s38-phases-base76:
#                                            its search phase by phase (search_phases.py)
#   bash benchmarks/gpu_session.sh s39-test  two variants of the condensed tail's chunk solves (surfaces.tail_chunks),
#                                            each this tree with one commit's surfaces.py: .pipelined (5581855, the next
#                                            group's loads before this one's recurrence) and .prefetched (a46c0bd, the
#                                            chunk's coefficient rows fetched into L2 first); their GPU tests (condensed tail)
#   bash benchmarks/gpu_session.sh s39-anatomy  step_anatomy at 1e6 and 1.6e7, both precisions, here, in .pipelined and
#                                            .prefetched
#   bash benchmarks/gpu_session.sh s39-step-a  the contact step at the defaults, 1e6, 4e6, 1.6e7 points, both
#                                            precisions, in the same three trees (s39-step-b: in the reverse order)
#   (make each tree before the lease: mkdir .T && git archive HEAD warpplate benchmarks tests | tar -x -C .T, then
#    git diff SHA~1 SHA -- warpplate/kernels/surfaces.py | (cd .T && patch -p1))
#   bash benchmarks/gpu_session.sh s40-devices  every CPU-against-GPU test (tests/test_devices.py) of this tree
#   bash benchmarks/gpu_session.sh s40-overlap  float32 at 1.6e7 and 2.2e7: --overlap on spare priority x --fork
#                                            search start x --interior auto pairsr4
#   bash benchmarks/gpu_session.sh s40-rows  the chain at the higher priority forked at the start, the interior's
#                                            rows a thread 3 to 8 (float32, 8e6 .. 2.2e7) and 4 to 16 (float64), then
#                                            the defaults
#   bash benchmarks/gpu_session.sh s40-rows2 the same between: float32 1.4e7 .. 1.9e7 (3 rows), float64 1.2e7 .. 2.2e7
#   bash benchmarks/gpu_session.sh s40-defaults  the defaults that followed (1.2e7 .. 2.2e7) and the priority's GPU test
#   bash benchmarks/gpu_session.sh s41-test  the march's GPU tests (its builds, rows and leads against the solver's) and
#                                            the priority's
#   bash benchmarks/gpu_session.sh s41-lead  the interior's lead beside the chain at the higher priority: float32 3 rows
#                                            throughout, leads of 15, 25, 40% (3 rows, then 8), 8 throughout at 1.2e7
#                                            .. 2.2e7; float64 8 throughout, leads of 25, 50% (8, then 16), 16
#   bash benchmarks/gpu_session.sh s41-short the least of s41-lead: float32 at 1.6e7 and 1.9e7, 3 rows against leads of 25, 40%
#   bash benchmarks/gpu_session.sh s41-fork  the same leads at 1.6e7 and 1.9e7 (float32) with the fork at the search
#   bash benchmarks/gpu_session.sh s41-anatomy  where the step's time goes at 1.6e7 and 2.2e7 points (the chain alone)
#   bash benchmarks/gpu_session.sh runs6    where a whole run's time goes (run_profile.py: the sphere at 20, 40, 80 cells/H,
#                                            graphs of several steps against one step a graph: captures, reads, checks)
# (on the GPU host, warp importable: benchmarks/gpu_site.sh packs it into two upload parts; each part fits one 10-minute device call; .baseline is made here before the
#  call, mkdir .baseline && git archive COMMIT warpplate benchmarks | tar -x -C .baseline, and named in the call's
#  carry where it is git-ignored, e.g. by .git/info/exclude)
set -u
out=${OUT:-gpu-logs}
mkdir -p "$out"
export PYTHONUNBUFFERED=1
here=$(cd "$(dirname "$0")/.." && pwd)
nvidia-smi --query-gpu=name,driver_version,memory.total,clocks.max.sm --format=csv >"$out/gpu.txt"
both_trees() {  # the contact step at 1e4 and 2e5, both solves, here and in .baseline: both_trees TIMEOUT TAG
  for tree in "$here" "$here/.baseline"; do
    tag=$([ "$tree" = "$here" ] && echo here || echo baseline)
    (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout "$1" python3 benchmarks/bench_step.py --device cuda \
      --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 1e4 2e5 --copy-mib 256 \
      --face-solve direct sweeps 2>&1) | grep -v "^Module\|^Warp" | tee "$out/bench-$2-$tag.log" | grep -E "^ +[0-9]"
  done
}
tails_both_trees() {  # the contact step at 2e5, 1e6, 1.6e7 here (--tail TAILS) and in .baseline (auto): TAG TAILS
  for tree in "$here" "$here/.baseline"; do
    tag=$([ "$tree" = "$here" ] && echo here || echo baseline)
    tails=$([ "$tree" = "$here" ] && echo "$2" || echo auto)
    (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 200 python3 benchmarks/bench_step.py --device cuda \
      --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 2e5 1e6 1.6e7 --copy-mib 1024 \
      --tail $tails 2>&1) | grep -v "^Module\|^Warp" | tee "$out/bench-contact$1-$tag.log" | grep -E "^ +[0-9]"
  done
}
device_tests() {  # tests/test_devices.py's tests that match FILTER, logged: device_tests TIMEOUT TAG FILTER TAIL
  timeout "$1" python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -rA -k "$3" 2>&1 \
    | grep -v "^Module\|^Warp" | tee "$out/devices-$2.log" | tail -"$4"
}
for part in "$@"; do
  start=$(date +%s)
  case $part in
    devices)
      timeout 540 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -s 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices.log" | tail -30 ;;
    contact)
      timeout 560 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 2e5 --sizes 1e4 1e5 2e5 1e6 1.6e7 --copy-mib 512 --profile --face-solve direct sweeps \
        --overlap on off 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench_contact.log" | tail -40 ;;
    face-solve)
      timeout 180 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py \
        -k "direct_solve_and_sweeps or captured or overlapped" 2>&1 | grep -v "^Module\|^Warp" | tee "$out/devices-face-solve.log" \
        | tail -12
      timeout 270 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1.6e7 --copy-mib 512 --profile --face-solve direct sweeps --overlap on off 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-face-solve.log" | tail -50 ;;
    short)
      timeout 130 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py -k "overlapped" \
        2>&1 | grep -v "^Module\|^Warp" | tee "$out/devices-short.log" | tail -8
      timeout 170 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 1.6e7 --copy-mib 512 --profile --overlap on off 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-short.log" | tail -30 ;;
    solves)
      timeout 170 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 1.6e7 --copy-mib 512 --face-solve direct sweeps 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-solves.log" | tail -16 ;;
    phases)
      timeout 400 python3 benchmarks/search_phases.py --device cuda --sizes 1e4 2e5 1.6e7 --steps 30 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/search-phases.log" | tail -24 ;;
    solves-test)
      timeout 220 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py -k "agree and not random" \
        2>&1 | grep -v "^Module\|^Warp" | tee "$out/devices-solves.log" | tail -8 ;;
    baseline-solves)
      (cd "$here/.baseline" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 170 python3 benchmarks/bench_step.py --device cuda \
        --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 1e4 1.6e7 --copy-mib 512 \
        --face-solve direct sweeps 2>&1) | grep -v "^Module\|^Warp" | tee "$out/bench-contact-solves-baseline.log" | tail -16 ;;
    pcr)
      timeout 130 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py \
        -k "wide_faces or (agree_on_contact and direct) or direct_solve_and_sweeps" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-pcr.log" | tail -8
      for tree in "$here" "$here/.baseline"; do
        (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 160 python3 benchmarks/bench_step.py --device cuda \
          --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 1e4 1.6e7 --copy-mib 512 \
          --face-solve direct sweeps 2>&1) | grep -v "^Module\|^Warp" \
          | tee "$out/bench-contact-solves-$(basename "$tree").log" | tail -14
      done ;;
    spare)
      timeout 200 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py \
        -k "wide_faces or (agree_on_contact and direct) or leaving_an_sm or overlapped" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-spare.log" | tail -8
      timeout 330 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1.6e7 --copy-mib 512 --face-solve direct sweeps --overlap on spare 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-spare.log" | tail -22 ;;
    first)
      timeout 150 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py \
        -k "wide_faces or (agree_on_contact and direct) or leaving_an_sm" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-first.log" | tail -8
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 --copy-mib 512 --face-solve direct sweeps 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-small.log" | tail -8
      timeout 220 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 --copy-mib 512 --interior march march@64 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-large.log" | tail -12 ;;
    registers)
      timeout 150 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py -k "leaving_an_sm" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-registers.log" | tail -8
      timeout 420 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 2e5 1.6e7 6.4e7 --copy-mib 512 --overlap spare \
        --interior march march@48 march@64 march@80 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-registers.log" | tail -30 ;;
    interior)
      timeout 150 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py -k "leaving_an_sm" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-interior.log" | tail -8
      timeout 200 python3 benchmarks/interior_rows.py --device cuda --sizes 2e5 1.6e7 \
        --interior march march@48 march@64 2>&1 | grep -v "^Module\|^Warp" | tee "$out/interior_rows.log" | tail -16
      timeout 220 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1.6e7 --copy-mib 512 --interior march march@64 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-interior.log" | tail -16 ;;
    tail)
      timeout 200 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py \
        -k "condensed or advance or overlapped" 2>&1 | grep -v "^Module\|^Warp" | tee "$out/devices-tail.log" | tail -8
      timeout 250 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 2e5 1.6e7 --copy-mib 512 --face-solve direct --tail on off 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-tail.log" | tail -14 ;;
    final-tests)
      timeout 220 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py \
        -k "condensed or advance or overlapped" 2>&1 | grep -v "^Module\|^Warp" | tee "$out/devices-final.log" | tail -8 ;;
    final-bench)
      timeout 330 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1.6e7 --copy-mib 512 --face-solve direct sweeps --tail on off \
        --graph-steps many 2>&1 | grep -v "^Module\|^Warp" | tee "$out/bench-contact-final.log" | tail -30 ;;
    anatomy)
      timeout 240 python3 benchmarks/step_anatomy.py --device cuda --sizes 1e4 2e5 1.6e7 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/step-anatomy.log" | tail -12 ;;
    go)
      timeout 150 python3 benchmarks/step_anatomy.py --device cuda --sizes 1e4 2e5 1.6e7 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/step-anatomy-go.log" | tail -9
      timeout 150 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1.6e7 --copy-mib 512 --face-solve direct sweeps 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-go.log" | grep "^ [0-9]"
      timeout 260 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -rA \
        -k "overlapped or advance or captured or condensed" tests/test_advance.py 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/devices-go.log" | tail -14 ;;
    go-lite)
      timeout 170 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py tests/test_advance.py -rA \
        -k "overlapped or advance_equals_single_steps_on_gpu or (stop and cuda)" 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/devices-go.log" | tail -12
      timeout 100 python3 benchmarks/step_anatomy.py --device cuda --sizes 1e4 1.6e7 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/step-anatomy-go.log" | tail -6 ;;
    tail2)
      timeout 150 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 2e5 1.6e7 --copy-mib 512 --face-solve direct --tail on --fork search 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-tail-fork.log" | tail -8
      timeout 150 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1.6e7 --copy-mib 512 --face-solve sweeps --precision float32 --tail on off 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-tail-sweeps.log" | tail -8 ;;
    pcr-lite)
      timeout 100 python3 -m pytest -q -s -p no:cacheprovider tests/test_devices.py \
        -k "wide_faces or (agree_on_contact and direct)" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-pcr.log" | tail -8
      sizes="1e4 1.6e7"
      for tree in "$here" "$here/.baseline"; do
        (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 150 python3 benchmarks/bench_step.py --device cuda \
          --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes $sizes --copy-mib 512 \
          --face-solve direct sweeps 2>&1) | grep -v "^Module\|^Warp" \
          | tee "$out/bench-contact-solves-$(basename "$tree").log" | tail -14
        sizes="1e4"
      done ;;
    baseline)
      (cd "$here/.baseline" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 300 python3 benchmarks/bench_step.py --device cuda \
        --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 1e4 2e5 1.6e7 --copy-mib 512 2>&1) \
        | grep -v "^Module\|^Warp" | tee "$out/bench_contact_baseline.log" | tail -30 ;;
    rows)
      timeout 400 python3 benchmarks/interior_rows.py --device cuda --sizes 1e4 1e5 2e5 1e6 4e6 1.6e7 \
        --block-dims 256 512 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/interior_rows.log" | tail -16 ;;
    load)
      timeout 240 python3 benchmarks/bench_step.py --device cuda --scene load --repeats 3 --min-block 0.1 \
        --eager-up-to 1e5 --sizes 1e4 1e6 1e8 --copy-mib 512 --profile --face-solve direct sweeps 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench_load.log" | tail -25 ;;
    accuracy)
      for prec in float64 float32; do
        timeout 200 python3 benchmarks/speed_vs_error.py --device cuda --precision $prec --cells 10 14 20 28 40 \
          --reference 80 --repeats 3 2>&1 | grep -v "^Module\|^Warp" | tee "$out/speed_sphere_$prec.log" | tail -12
      done
      timeout 200 python3 benchmarks/speed_vs_error.py --device cuda --case cone --bottom halfspace --exact \
        --cells 10 14 20 28 40 56 80 --repeats 3 2>&1 | grep -v "^Module\|^Warp" | tee "$out/speed_cone.log" | tail -12 ;;
    tests4)
      timeout 500 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py tests/test_advance.py -rA 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-tests4.log" | tail -60 ;;
    key4)
      timeout 420 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -rA \
        -k "captured or overlapped or leaving_an_sm or condensed or advance or agree_on_contact" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-key4.log" | tail -40
      timeout 120 python3 -m pytest -q -p no:cacheprovider tests/test_advance.py -rA -k "stop and cuda" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/advance-key4.log" | tail -8 ;;
    mini4)
      timeout 330 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py tests/test_advance.py -rA \
        -k "advance_equals or condensed or agree_on_contact or (stop and cuda)" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-mini4.log" | tail -30 ;;
    anatomy4)
      timeout 200 python3 benchmarks/step_anatomy.py --device cuda --sizes 1e4 2e5 1.6e7 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/step-anatomy4.log" | tail -9
      (cd "$here/.baseline" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 120 python3 benchmarks/step_anatomy.py \
        --device cuda --sizes 1e4 1.6e7 2>&1) | grep -v "^Module\|^Warp" | tee "$out/step-anatomy4-baseline.log" | tail -6 ;;
    phases4)
      timeout 200 python3 benchmarks/search_phases.py --device cuda --sizes 1e4 2e5 --steps 30 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/search-phases4.log" | tail -20 ;;
    rows4)
      timeout 300 python3 benchmarks/interior_rows.py --device cuda --sizes 2e5 1.6e7 6.4e7 \
        --interior march march@48 march@64 2>&1 | grep -v "^Module\|^Warp" | tee "$out/interior-rows4.log" | tail -24 ;;
    bench4)
      timeout 560 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1e6 1.6e7 6.4e7 --copy-mib 512 --interior march march@64 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-bench4.log" | tail -30 ;;
    tests5)
      device_tests 300 tests5 "agree_on_contact or wide_faces or condensed" 30 ;;
    measure5)
      timeout 150 python3 benchmarks/search_phases.py --device cuda --sizes 1e4 2e5 --steps 30 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/search-phases5.log" | tail -20
      timeout 120 python3 benchmarks/step_anatomy.py --device cuda --sizes 1e4 2e5 1.6e7 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/step-anatomy5.log" | tail -9
      (cd "$here/.baseline" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 90 python3 benchmarks/step_anatomy.py \
        --device cuda --sizes 1e4 2e5 2>&1) | grep -v "^Module\|^Warp" | tee "$out/step-anatomy5-baseline.log" | tail -6 ;;
    bench5)
      both_trees 150 contact5
      timeout 150 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 2e5 --copy-mib 256 --tail on on@8 on@4 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/bench-contact5-chunks.log" | grep -E "^ +[0-9]" ;;
    short5)
      device_tests 200 short5 "agree_on_contact or wide_faces or condensed" 16
      both_trees 100 contact-short5
      timeout 60 python3 benchmarks/search_phases.py --device cuda --sizes 1e4 --steps 30 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/search-phases-short5.log" | tail -14 ;;
    tests6)
      device_tests 320 tests6 "agree or wide_faces or condensed or finite" 40 ;;
    mini6)
      device_tests 200 mini6 "finite or agree_on_contact or (cpu_and_gpu_agree and direct and float64 and \
axisymmetric and not random and not wide)" 12 ;;
    bench6)
      both_trees 100 contact6
      timeout 60 python3 benchmarks/check_cost.py --device cuda --sizes 1e4 2e5 1.6e7 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/check-cost6.log" | tail -5 ;;
    s7)
      device_tests 290 s7 "finite or agree_on_contact or condensed or (cpu_and_gpu_agree and direct and float64 and \
axisymmetric and not random and not wide)" 16
      both_trees 110 contact7 ;;
    anatomy7)
      timeout 300 python3 benchmarks/step_anatomy.py --device cuda --sizes 1e4 2e5 1.6e7 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/step-anatomy7.log" | tail -8
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 --copy-mib 512 --fork start search 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-fork7.log" | tail -8 ;;
    registers7)
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 --copy-mib 512 --interior march march@64 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact-registers7.log" | tail -8 ;;
    rows8)
      timeout 200 python3 benchmarks/interior_rows.py --device cuda --sizes 2e5 1.6e7 \
        --interior march march@64 2>&1 | grep -v "^Module\|^Warp" | tee "$out/interior-rows8.log" | tail -16 ;;
    s8)
      device_tests 230 s8 "finite or agree_on_contact or condensed or leaving_an_sm_free" 16
      timeout 120 python3 benchmarks/interior_rows.py --device cuda --sizes 1.6e7 --repeats 3 \
        --interior march march@64 2>&1 | grep -v "^Module\|^Warp" | tee "$out/interior-rows-s8.log" | tail -8
      timeout 200 python3 benchmarks/step_anatomy.py --device cuda --sizes 1e4 2e5 1.6e7 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/step-anatomy-s8.log" | tail -8 ;;
    s9)
      device_tests 200 s9 "agree_on_contact or wide_faces or condensed or direct_solve_and_sweeps or \
(cpu_and_gpu_agree and direct and not random)" 12
      timeout 150 python3 benchmarks/search_phases.py --device cuda --sizes 1e4 2e5 --steps 30 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/search-phases9.log" | tail -14
      (cd "$here/.baseline" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 60 python3 benchmarks/search_phases.py \
        --device cuda --sizes 1e4 2e5 --steps 30 2>&1) | grep -v "^Module\|^Warp" | tee "$out/search-phases9-baseline.log" \
        | tail -14
      both_trees 110 contact9 ;;
    s10)
      device_tests 150 s10 "agree_on_contact or (cpu_and_gpu_agree and not random)" 8
      timeout 90 python3 benchmarks/step_anatomy.py --device cuda --sizes 1e4 1.5e4 2e4 2e5 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/step-anatomy10.log" | tail -6 ;;
    s11)
      device_tests 130 s11 "wide_faces or agree_on_contact or direct_solve_and_sweeps" 10
      for tree in "$here" "$here/.baseline"; do
        tag=$([ "$tree" = "$here" ] && echo here || echo baseline)
        (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 60 python3 benchmarks/bench_step.py --device cuda \
          --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 2e4 3e4 5e4 --copy-mib 256 \
          --face-solve direct sweeps 2>&1) | grep -v "^Module\|^Warp" | tee "$out/bench-contact11-$tag.log" \
          | grep -E "^ +[0-9]"
      done ;;
    s12)
      device_tests 300 s12 "every_march_build or leaving_an_sm_free or agree_on_contact or captured" 20 ;;
    s12-rows)
      for tree in "$here" "$here/.baseline"; do
        tag=$([ "$tree" = "$here" ] && echo here || echo baseline)
        interiors=$([ "$tree" = "$here" ] && echo "march+1 march+2 march+3" || echo march)
        (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 280 python3 benchmarks/interior_rows.py --device cuda \
          --sizes 1.6e7 1e8 --repeats 3 --interior $interiors 2>&1) | grep -v "^Module\|^Warp" \
          | tee "$out/interior-rows12-$tag.log" | tail -14
      done ;;
    s12-step)
      for sizes in "1e4 2e5" "1.6e7 1e8"; do
        for tree in "$here" "$here/.baseline"; do
          tag=$([ "$tree" = "$here" ] && echo here || echo baseline)
          (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 140 python3 benchmarks/bench_step.py --device cuda \
            --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes $sizes --copy-mib 512 \
            --face-solve direct sweeps 2>&1) | grep -v "^Module\|^Warp" | tee "$out/bench-contact12-${sizes// /-}-$tag.log" \
            | grep -E "^ +[0-9]"
        done
      done ;;
    s12-spare)
      device_tests 200 s12-spare "every_march_build or leaving_an_sm_free" 10
      for tree in "$here" "$here/.baseline"; do
        tag=$([ "$tree" = "$here" ] && echo here || echo baseline)
        (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 200 python3 benchmarks/bench_step.py --device cuda \
          --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 1.6e7 1e8 --copy-mib 512 \
          --overlap spare on off 2>&1) | grep -v "^Module\|^Warp" | tee "$out/bench-contact12-spare-$tag.log" \
          | grep -E "^ +[0-9]"
      done
      timeout 150 python3 benchmarks/step_anatomy.py --device cuda --sizes 1.6e7 1e8 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/step-anatomy12.log" | tail -5 ;;
    s13)
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1e6 4e6 --copy-mib 512 --overlap spare on 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/bench-contact13-small.log" | grep -E "^ +[0-9]"
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 1e8 --copy-mib 512 --face-solve sweeps --overlap spare on 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact13-large.log" | grep -E "^ +[0-9]" ;;
    s14-tests)
      device_tests 150 s14 "condensed or wide_faces or advance_equals or finite" 20 ;;
    s14)
      timeout 120 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 --copy-mib 512 --face-solve direct sweeps 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/bench-contact14-small.log" | grep -E "^ +[0-9]"
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 1e8 --copy-mib 1024 --face-solve direct sweeps 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact14-large.log" | grep -E "^ +[0-9]" ;;
    s15)
      device_tests 200 s15 "every_march_build" 10
      timeout 330 python3 benchmarks/interior_rows.py --device cuda --sizes 1.6e7 1e8 --ceiling \
        --interior march+2 march+3 lanes+1 lanes+2 lanes+3 lanes+2@128 lanes+3@80 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/interior-rows15.log" | grep -E "^device|^\| [0-9]" ;;
    s16)
      device_tests 200 s16 "every_march_build" 10
      timeout 360 python3 benchmarks/interior_rows.py --device cuda --sizes 1.6e7 1e8 --ceiling 0 8 \
        --interior march+2p0 march+3p0 march+2p4 march+2p8 march+2p16 march+3p4 march+3p8 march+3p16 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/interior-rows16.log" | grep -E "^device|^\| [0-9]" ;;
    s16-rows)
      timeout 300 python3 benchmarks/interior_rows.py --device cuda --sizes 1e6 4e6 1.6e7 1e8 \
        --interior march+2p2 march+2p3 march+2p4 march+2p6 march+1p4 march+3p2 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/interior-rows16b.log" | grep -E "^device|^\| [0-9]" ;;
    s16-step)
      timeout 330 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1e6 1.6e7 1e8 --copy-mib 1024 --interior march+3p0 march+2p0 march+1p4 \
        march+2p4 2>&1 | grep -v "^Module\|^Warp" | tee "$out/bench-contact16.log" | grep -E "^ +[0-9]" ;;
    s16-tests)
      device_tests 200 s16b "every_march_build or leaving_an_sm" 8 ;;
    s18)  # (ran at 1408a9f with, first, the 1.6e7 step --overlap on priority and at the end the priority's GPU
      # test: that option is removed since, docs/performance.md, "On an H100 and an H200 on 2026-12-24")
      for tree in "$here" "$here/.baseline"; do
        tag=$([ "$tree" = "$here" ] && echo here || echo baseline)
        (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 150 python3 benchmarks/search_phases.py --device cuda \
          --sizes 2e5 1.6e7 --precision float64 --face-solve direct --steps 30 2>&1) | grep -v "^Module\|^Warp" \
          | tee "$out/search-phases18-$tag.log" | grep -E "^ +[0-9]"
        (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 100 python3 benchmarks/bench_step.py --device cuda \
          --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 2e5 --copy-mib 1024 2>&1) \
          | grep -v "^Module\|^Warp" | tee "$out/bench-contact18-2e5-$tag.log" | grep -E "^ +[0-9]"
      done
      timeout 100 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 2e5 --precision float64 --copy-mib 1024 --tail on@4 on@8 on@16 on@32 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact18-tail.log" | grep -E "^ +[0-9]" ;;
    s19)
      device_tests 200 s19 "condensed_tail or overlapped or captured or advance_equals" 12
      tails_both_trees 19 "auto on@4"
      timeout 150 python3 benchmarks/step_anatomy.py --device cuda --sizes 2e5 1.6e7 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/step-anatomy19.log" | tail -5 ;;
    s20)
      tails_both_trees 20 "auto on@16"
      device_tests 200 s20 "condensed_tail or overlapped" 8 ;;
    s21)
      device_tests 150 s21 "condensed_tail" 8
      timeout 330 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1e6 1.6e7 1e8 --copy-mib 1024 --face-solve direct 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact21.log" | grep -E "^ +[0-9]" ;;
    s22)
      device_tests 240 s22 "search_priority or condensed_tail" 14
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 2e5 1e6 1.6e7 1e8 --copy-mib 1024 --overlap auto priority --fork auto start \
        --face-solve direct 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact22-priority.log" | grep -E "^ +[0-9]" ;;
    s23)
      timeout 300 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 2.5e7 4e7 6.4e7 --copy-mib 1024 --overlap on priority --fork search start \
        --face-solve direct 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact23.log" | grep -E "^ +[0-9]" ;;
    s24)
      timeout 240 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1e6 1.6e7 2.5e7 4e7 6.4e7 1e8 --copy-mib 1024 --overlap auto on \
        --face-solve direct 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact24.log" | grep -E "^ +[0-9]"
      timeout 330 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -rA \
        -k "captured or overlapped or condensed or advance or agree_on_contact or search_priority" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-s24.log" | tail -40 ;;
    s25)
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 2.5e7 4e7 6.4e7 --precision float32 --copy-mib 1024 --overlap auto on \
        --face-solve direct 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact25.log" | grep -E "^ +[0-9]" ;;
    s26)
      timeout 240 python3 benchmarks/search_phases.py --device cuda --sizes 1.6e7 2.5e7 --face-solve direct \
        --steps 20 --streams one two 2>&1 | grep -v "^Module\|^Warp" | tee "$out/search-phases26.log" \
        | grep -E "^ +[0-9]"
      timeout 200 python3 benchmarks/step_anatomy.py --device cuda --sizes 1.6e7 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/step-anatomy26.log" | tail -8 ;;
    s27)
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 2e5 1.6e7 4e7 1e8 --precision float32 --copy-mib 1024 --face-solve direct sweeps 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact27.log" | grep -E "^ +[0-9]" ;;
    s28)  # the rows a thread by the launch's waves (Solver.interior_rows None) against 16; the interior leaving an
      # SM free with the fork at the start (the chain on that SM beside the interior on the others)
      timeout 150 python3 benchmarks/interior_rows.py --device cuda --sizes 1.6e7 2.5e7 1e8 \
        --rows 15 16 20 24 28 30 31 32 --repeats 3 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/interior-rows28.log" | grep -E "^\| [0-9]"
      timeout 240 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 2.5e7 --copy-mib 1024 --interior march marchr16 --overlap auto spare \
        --fork auto start 2>&1 | grep -v "^Module\|^Warp" | tee "$out/bench-contact28.log" | grep -E "^ +[0-9]"
      timeout 150 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 1e6 4e7 1e8 --copy-mib 1024 --interior march marchr16 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact28b.log" | grep -E "^ +[0-9]"
      timeout 200 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -rA -k "every_march_build" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-s28.log" | tail -8 ;;
    s29)  # float32's 31 rows a thread (solver.interior_rows) on more grids; the chain at the higher priority
      # beside an interior of shorter blocks (8 rows a thread)
      timeout 150 python3 benchmarks/interior_rows.py --device cuda --sizes 1.2e7 2e7 3e7 5e7 8e7 \
        --precision float32 --rows 16 24 30 31 32 --repeats 3 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/interior-rows29.log" | grep -E "^\| [0-9]"
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.2e7 1.6e7 2e7 2.5e7 3e7 --precision float32 --copy-mib 1024 \
        --interior march marchr16 2>&1 | grep -v "^Module\|^Warp" | tee "$out/bench-contact29.log" \
        | grep -E "^ +[0-9]"
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 2.5e7 4e7 --copy-mib 1024 --overlap priority --interior marchr8 marchr16 \
        2>&1 | grep -v "^Module\|^Warp" | tee "$out/bench-contact29b.log" | grep -E "^ +[0-9]"
      timeout 200 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -rA -k "every_march_build" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-s29.log" | tail -8 ;;
    s30)  # the march two columns a thread (Solver.interior_pairs): its GPU tests, the interior alone and the step
      timeout 200 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -rA \
        -k "every_march_build or leaving_an_sm_free" 2>&1 | grep -v "^Module\|^Warp" | tee "$out/devices-s30.log" \
        | tail -12
      timeout 150 python3 benchmarks/interior_rows.py --device cuda --sizes 1.6e7 2.5e7 1e8 --interior march pairs \
        --rows 8 16 31 --repeats 3 2>&1 | grep -v "^Module\|^Warp" | tee "$out/interior-rows30.log" \
        | grep -E "^\| [0-9]|odd"
      timeout 240 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 1e6 1.6e7 2.5e7 4e7 1e8 --copy-mib 1024 --interior march pairs pairsr16 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact30.log" | grep -E "^ +[0-9]" ;;
    s31)  # two columns a thread (Solver.interior_pairs) on the GPU: its tests (to rounding against the one column;
      # the spare SM's registers of a non-generic kernel), then the float32 step with it against one column, its
      # rows a thread, and with the chain at the higher priority (the resident search, measured first in this
      # lease at 65c9a1f, "git show 65c9a1f", is not in the tree: slower)
      timeout 420 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -rA \
        -k "every_march_build or leaving_an_sm_free" 2>&1 | grep -v "^Module\|^Warp" | tee "$out/devices-s31b.log" \
        | tail -16
      for args in "--sizes 1.6e7 2.5e7 4e7 1e8 --interior march pairs" \
                  "--sizes 1e4 2e5 1e6 1.6e7 2.5e7 --interior march pairs pairsr12 pairsr16" \
                  "--sizes 4e6 8e6 1.6e7 2.5e7 --overlap auto priority --interior march pairs" \
                  "--sizes 1.8e7 2e7 2.2e7 2.5e7 3e7 --overlap auto priority --interior pairs"; do
        timeout 300 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
          --eager-up-to 0 --precision float32 --copy-mib 1024 $args 2>&1 | grep -v "^Module\|^Warp" \
          | tee -a "$out/bench-contact31.log" | grep -E "^ +[0-9]"
      done ;;
    s32)  # the solver's defaults (two columns a thread in float32 from PAIRS_FROM_CUDA points, the chain at the
      # higher priority from PRIORITY_FROM), 1e4 to 1e8 points, both precisions
      timeout 330 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 2e5 1e6 1.6e7 2.5e7 4e7 1e8 --copy-mib 1024 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/bench-contact32-defaults.log" | grep -E "^ +[0-9]" ;;
    s33)  # (for the next lease) float32 from 1e6 to 8e6 points: the top face's tail condensed (on) against the
      # solver's choice (whole below CONDENSE_TAIL_FROM_FLOAT32_SWEEPS tail nodes: 177 us at 4e6 against 140 at 8e6)
      timeout 300 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e6 2e6 4e6 6e6 8e6 --precision float32 --copy-mib 1024 --tail auto on 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact33-tail.log" | grep -E "^ +[0-9]" ;;
    s34-test)  # block reductions by warp shuffles (kernels.control.block_reduction), which replaced Warp's tile
      # reductions in the one-block kernels: their GPU test, and the contact scenes' CPU-against-GPU tests
      timeout 400 python3 -m pytest -q -p no:cacheprovider tests/test_block_reduction.py tests/test_devices.py -rA \
        -k "block_reductions or agree_on_contact or condensed_tail" 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/devices-s34.log" | tail -14 ;;
    s34-here|s34-base)  # the contact step, the solver's defaults, 1e4 to 1.6e7 points, both precisions, in this
      # tree (here) or in .baseline (base: the tree before the block reductions, 76ac119)
      tree=$([ "$part" = s34-here ] && echo "$here" || echo "$here/.baseline")
      (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 500 python3 benchmarks/bench_step.py --device cuda \
        --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 1e4 2e5 1e6 1.6e7 --copy-mib 1024 \
        --precision float32 float64 2>&1) | grep -v "^Module\|^Warp" | tee -a "$out/bench-contact34-$part.log" \
        | grep -E "^ +[0-9]" ;;
    s34-phases)  # the search phase by phase at 1e4 and 2e5, and the block primitives (block_max beside tile_max,
      # block_trial_join beside tile_reduce)
      timeout 400 python3 benchmarks/search_phases.py --device cuda --sizes 1e4 2e5 --precision float32 float64 \
        --face-solve direct sweeps --steps 20 2>&1 | grep -v "^Module\|^Warp" | tee "$out/search-phases34.log" ;;
    s35-here|s35-base)  # the same after the reductions' second stage became butterflies too, and with float32's
      # tail condensed from 2048 nodes (CONDENSE_TAIL_FROM_FLOAT32_SWEEPS, from s33), 2e6 and 4e6 points added
      tree=$([ "$part" = s35-here ] && echo "$here" || echo "$here/.baseline")
      (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 500 python3 benchmarks/bench_step.py --device cuda \
        --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 1e4 2e5 1e6 2e6 4e6 1.6e7 \
        --copy-mib 1024 --precision float32 float64 2>&1) | grep -v "^Module\|^Warp" \
        | tee -a "$out/bench-contact35-$part.log" | grep -E "^ +[0-9]" ;;
    s35-small-here|s35-small-base)  # the contact step at 1e4, 5e4 and 2e5 points (the small-grid target), both
      # precisions, here or in .baseline
      tree=$([ "$part" = s35-small-here ] && echo "$here" || echo "$here/.baseline")
      (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 300 python3 benchmarks/bench_step.py --device cuda \
        --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 1e4 5e4 2e5 --copy-mib 1024 \
        --precision float32 float64 2>&1) | grep -v "^Module\|^Warp" | tee -a "$out/bench-contact35-$part.log" \
        | grep -E "^ +[0-9]" ;;
    s36-prims)  # the block primitives alone (search_phases.py --sizes with none; the reductions' loops from one
      # kernel factory since df802dc)
      timeout 200 python3 benchmarks/search_phases.py --device cuda --sizes 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/primitives36.log" | tail -10 ;;
    s37-test)  # the direct solve four equations a thread: the wide faces' (held 0, 2, 4) and the contact
      # scenes' CPU-against-GPU tests
      # (and the block reductions' GPU test: a sweep's one reduction of a pair, block_vector_max)
      timeout 500 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py tests/test_block_reduction.py -rA \
        -k "wide_faces or agree_on_contact or condensed_tail or block_reductions" 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/devices-s37.log" | tail -14 ;;
    s37-solves)  # the contact step where a face fits the block four equations a thread (up to 1024 nodes of
      # one face: 2.6e5 points at nx = 4 ny), the direct solve and the sweeps, the tail auto and on
      timeout 560 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1e4 1e5 2e5 2.6e5 --copy-mib 1024 --precision float32 float64 \
        --face-solve direct sweeps --tail auto on 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/bench-contact37-solves.log" | grep -E "^ +[0-9]" ;;
    s37-large-here|s37-large-base76)  # the contact step at the defaults, 1e4 .. 1.6e7 points with 2e6 and 4e6, here
      # or in .baseline76 (76ac119: before the block reductions and float32's tail from 2048 nodes, for an H100)
      tree=$([ "$part" = s37-large-here ] && echo "$here" || echo "$here/.baseline76")
      (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 500 python3 benchmarks/bench_step.py --device cuda \
        --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 1e4 2e5 1e6 2e6 4e6 1.6e7 \
        --copy-mib 1024 --precision float32 float64 2>&1) | grep -v "^Module\|^Warp" \
        | tee -a "$out/bench-contact37-$part.log" | grep -E "^ +[0-9]" ;;
    s37-phases-here|s37-phases-base)  # the search phase by phase with the sweeps at 1e5 and 2e5 points, here or in
      # .baseline (a sweep's one reduction against two)
      tree=$([ "$part" = s37-phases-here ] && echo "$here" || echo "$here/.baseline")
      (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 200 python3 benchmarks/search_phases.py --device cuda \
        --sizes 1e5 2e5 --face-solve sweeps --precision float32 2>&1) | grep -v "^Module\|^Warp" \
        | tee "$out/search-phases37-$part.log" | grep -E "^ +[0-9]" ;;
    s37-f64-mid)  # the float64 step at 2e6 and 4e6 points in .baseline76 (76ac119) and here, twice in turn (the
      # block reductions by shuffles slower there on an H100)
      for t in "$here/.baseline76" "$here" "$here/.baseline76" "$here"; do
        (cd "$t" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 100 python3 benchmarks/bench_step.py --device cuda \
          --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 2e6 4e6 --copy-mib 1024 \
          --precision float64 2>&1 | grep -E "^ +[0-9]" | sed "s|^|$(basename "$t") |")
      done | tee "$out/f64-2e6-4e6-base76-here.log" ;;
    s38-anatomy-here|s38-anatomy-base76)  # where the float64 step at 1e6 .. 4e6 points spends its device time
      # (step_anatomy.py: the search, the tails' solves and finish, edges, interior), here or in .baseline76
      tree=$([ "$part" = s38-anatomy-here ] && echo "$here" || echo "$here/.baseline76")
      (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 300 python3 benchmarks/step_anatomy.py --device cuda \
        --sizes 1e6 2e6 4e6 --precision float64 2>&1) | grep -v "^Module\|^Warp" \
        | tee "$out/anatomy38-$part.log" | tail -8 ;;
    s38-phases-here|s38-phases-base76)  # the float64 search phase by phase at 1e6 .. 4e6 points, here or in
      # .baseline76
      tree=$([ "$part" = s38-phases-here ] && echo "$here" || echo "$here/.baseline76")
      (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 200 python3 benchmarks/search_phases.py --device cuda \
        --sizes 1e6 2e6 4e6 --face-solve direct --precision float64 2>&1) | grep -v "^Module\|^Warp" \
        | tee "$out/search-phases38-$part.log" | grep -E "^ +[0-9]" ;;
    s37-small-here|s37-small-base)  # the contact step at the defaults from 1e4 to 4e5 points, here or in .baseline
      tree=$([ "$part" = s37-small-here ] && echo "$here" || echo "$here/.baseline")
      (cd "$tree" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 300 python3 benchmarks/bench_step.py --device cuda \
        --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 1e4 5e4 1e5 2e5 2.6e5 4e5 \
        --copy-mib 1024 --precision float32 float64 2>&1) | grep -v "^Module\|^Warp" \
        | tee -a "$out/bench-contact37-$part.log" | grep -E "^ +[0-9]" ;;
    s39-test)  # the two chunk-solve variants' GPU tests: the condensed tail, CPU against GPU
      for t in "$here/.pipelined" "$here/.prefetched"; do
        (cd "$t" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 280 python3 -m pytest -q -p no:cacheprovider \
          tests/test_devices.py -rA -k "condensed_tail" 2>&1 | grep -v "^Module\|^Warp" | tail -8 \
          | sed "s|^|$(basename "$t") |")
      done | tee "$out/devices-s39.log" ;;
    s39-anatomy)  # where the step's time goes (the body's chunks apart) in the three trees
      for t in "$here" "$here/.pipelined" "$here/.prefetched"; do
        (cd "$t" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 200 python3 benchmarks/step_anatomy.py --device cuda \
          --sizes 1e6 1.6e7 --precision float32 float64 2>&1 | grep -v "^Module\|^Warp" | sed "s|^|$(basename "$t") |")
      done | tee -a "$out/anatomy39.log" ;;
    s39-step-a|s39-step-b)  # the contact step at the defaults in the three trees, in turn (b: the reverse order)
      trees=("$here" "$here/.pipelined" "$here/.prefetched")
      [ "$part" = s39-step-b ] && trees=("$here/.prefetched" "$here/.pipelined" "$here")
      for t in "${trees[@]}"; do
        (cd "$t" && PYTHONPATH=$PWD:${PYTHONPATH:-} timeout 200 python3 benchmarks/bench_step.py --device cuda \
          --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 --sizes 1e6 4e6 1.6e7 --copy-mib 1024 \
          --precision float32 float64 2>&1 | grep -E "^ +[0-9]|GiB" | sed "s|^|$(basename "$t") |")
      done | tee -a "$out/bench-contact39-$part.log" ;;
    s40-devices)  # every CPU-against-GPU test of this tree (the eighteenth session changed the kernels the GPU
      # shares with the CPU's rows: interior_node's damped columns, advance_edges' first node)
      timeout 430 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -rA 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-s40.log" | tail -8 ;;
    s40-overlap)  # float32 at 1.6e7 and 2.2e7 points, where the 70% target is not met: the interior over every SM
      # (on), leaving one free (spare) or under the chain at the higher priority, forked at the search or the start,
      # the solver's rows and 4 a thread (shorter blocks, for the chain's kernels waiting among them)
      timeout 400 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 2.2e7 --copy-mib 1024 --precision float32 --overlap on spare priority \
        --fork search start --interior auto pairsr4 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/bench-contact40-overlap.log" | grep -E "^ +[0-9]|GiB" ;;
    s40-rows)  # the chain at the higher priority, forked at the start, with the interior's blocks shorter: float32
      # two columns a thread 3, 4, 6 and the solver's 8 rows a thread from 8e6 to 2.2e7 points (1.2e7 from the
      # second run on, the H100's), float64's march 4, 8 and its 16 at 1.6e7 and 2.5e7 (the solver's defaults
      # beside: --overlap auto, the fork auto)
      timeout 250 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 8e6 1.2e7 1.6e7 2.2e7 --copy-mib 1024 --precision float32 --overlap priority \
        --fork start --interior pairsr3 pairsr4 pairsr6 pairs 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/bench-contact40-rows.log" | grep -E "^ +[0-9]|GiB"
      timeout 250 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 2.5e7 --copy-mib 1024 --precision float64 --overlap priority \
        --fork start --interior marchr4 marchr8 march 2>&1 | grep -v "^Module\|^Warp" \
        | tee -a "$out/bench-contact40-rows.log" | grep -E "^ +[0-9]"
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 8e6 1.2e7 1.6e7 2.2e7 --copy-mib 1024 --precision float32 float64 2>&1 \
        | grep -v "^Module\|^Warp" | tee -a "$out/bench-contact40-rows.log" | grep -E "^ +[0-9]" ;;
    s40-rows2)  # the same at the sizes between (float32 1.4e7 .. 1.9e7 with 3 and the solver's rows, float64 1.2e7
      # .. 2.2e7 with 8 and 16), the chain at the default priority too (its rows "2 ... start": forked at the start)
      (python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 --eager-up-to 0 \
        --sizes 1.4e7 1.6e7 1.9e7 --copy-mib 1024 --precision float32 --overlap auto priority --fork start \
        --interior pairsr3 pairs 2>&1; python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 \
        --min-block 0.1 --eager-up-to 0 --sizes 1.2e7 1.6e7 2.2e7 --copy-mib 1024 --precision float64 \
        --overlap auto priority --fork start --interior marchr8 march 2>&1) | grep -v "^Module\|^Warp" \
        | tee "$out/bench-contact40-rows2.log" | grep -E "^ +[0-9]" ;;
    s40-defaults)  # the solver's defaults after s40-rows (the chain at the higher priority from 1.6e7 points, its
      # interior's rows a thread at most 3 / 8 below 2e7): the contact step at 1.2e7 .. 2.2e7 in both precisions,
      # then the priority's GPU test (its bits against one stream)
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.2e7 1.6e7 2.2e7 --copy-mib 1024 --precision float32 float64 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/bench-contact40-defaults.log" | grep -E "^ +[0-9]|GiB"
      timeout 150 python3 -m pytest -q -p no:cacheprovider tests/test_devices.py -rA -k "priority" 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/devices-s40-priority.log" | tail -6 ;;
    s41-test)  # the march's builds against the solver's on the GPU (rows, leads, prefetches) and the priority's test
      device_tests 400 s41 "every_march_build or priority" 8 ;;
    s41-lead)  # the interior's first rows (its lead, dispatched first) short beside the chain at the higher priority,
      # the rest long: float32 two columns a thread, float64 the march (the fork at the start); the first H200 run
      # had leads of 25, 40, 60% and the solver's rows (3 below 2e7) in place of 15, 25, 40% and 8 (r8, r16)
      timeout 330 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.2e7 1.6e7 1.9e7 2.2e7 --copy-mib 1024 --precision float32 --overlap priority \
        --fork start --interior pairsr3 pairsl15 pairsl25 pairsl40 pairsr8 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/bench-contact41-lead.log" | grep -E "^ +[0-9]|GiB"
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 2.2e7 --copy-mib 1024 --precision float64 --overlap priority \
        --fork start --interior marchr8 marchl25 marchl50 marchr16 2>&1 | grep -v "^Module\|^Warp" \
        | tee -a "$out/bench-contact41-lead.log" | grep -E "^ +[0-9]" ;;
    s41-short)  # the least of s41-lead (for a lease with little time): float32 at 1.6e7 and 1.9e7
      timeout 150 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 1.9e7 --copy-mib 1024 --precision float32 --overlap priority \
        --fork start --interior pairsr3 pairsl25 pairsl40 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/bench-contact41-short.log" | grep -E "^ +[0-9]|GiB" ;;
    s41-fork)  # the leads with the chain at the higher priority forked at the search (the body and tails on the
      # whole device first, the interior beside the one-block search): float32 at 1.6e7 and 1.9e7
      timeout 200 python3 benchmarks/bench_step.py --device cuda --scene contact --repeats 3 --min-block 0.1 \
        --eager-up-to 0 --sizes 1.6e7 1.9e7 --copy-mib 1024 --precision float32 --overlap priority \
        --fork search --interior pairsr3 pairsl25 pairsl40 pairsr8 2>&1 | grep -v "^Module\|^Warp" \
        | tee "$out/bench-contact41-fork.log" | grep -E "^ +[0-9]|GiB" ;;
    s41-anatomy)  # the step taken apart at 1.6e7 and 2.2e7 points: the chain (search, body, edges) alone, the interior
      timeout 200 python3 benchmarks/step_anatomy.py --device cuda --sizes 1.6e7 2.2e7 --precision float32 float64 \
        2>&1 | grep -v "^Module\|^Warp" | tee "$out/anatomy41.log" | tail -12 ;;
    runs6)
      timeout 150 python3 benchmarks/run_profile.py --device cuda --cells 20 40 80 --graph-steps many one 2>&1 \
        | grep -v "^Module\|^Warp" | tee "$out/run-profile6.log" | head -12 ;;
    *) echo "unknown part $part"; exit 2 ;;
  esac
  echo "== $part done in $(( $(date +%s) - start )) s"
done
