#!/bin/bash
# h100_s59.sh (thirty-seventh session, about 420 s, BUDGET=540): h100_s58 found the 10M terrain's
# series at about half the H100's best clock in three processes of four (nvidia-smi: the clocks
# climb from idle in steps and hold 1005-1110 MHz for seconds; the warm-up, its probe made anew
# for each scene, took two steady submissions on such a step for the best clock and reported
# clock_ratio 1.0): 1M 4.36-7.74 ms, 10M 39.9-68.7 ms with every phase scaled alike. The bench now
# keeps one probe for the process (its best clock from the first scene on) and warms at least 2 s
# the first time. (1) Must 3 again with it: 1M then 10M, and 10M then 1M, each its own process,
# the clocks sampled every 100 ms and the bench's progress timestamped. (2) The final table at
# this code: every shared scene with the CPU reference and the driver (Must 1, 2, 4). (3) The
# tests that failed on the H100 in h100_s58 (gpu, cli: their lavapipe assumptions fixed).
# Prepare: `scripts/device/prepare.sh h100_s59.sh n=HEAD` (SCENES: all eight, the .mtl files),
# then tests/gpu and tests/cli and the test-hooks kdtree-vk (stripped, xz) into .carry/tests.
# Predictions: every series at the best clock (clock_ratio <= 1.02); 1M ~4.4 ms, 10M ~40 ms
# (about 4.0 ms per million: Must 3 holds); the dragon 4.9-5.0, the teapot 0.49-0.50; the gpu
# and cli tests pass (their validation-layer test aside: no layer there).
BUDGET=${BUDGET:-540}; source .carry/common.sh
nvidia-smi --query-gpu=timestamp,clocks.sm,power.draw --format=csv -lms 100 > $R/smi.csv 2>&1 &
SMI=$!
T="--no-cpu --no-anchors --repeat 5 --verify-size 16 --width 960 --height 540"
run 90 ./kdtree-vk.n bench terrain:1000000 terrain:10000000 $T --json $R/ta.json > $R/ta.md 2> $R/ta.err
echo "ta rc=$?" >> $R/bench_rc.txt; save
run 90 ./kdtree-vk.n bench terrain:10000000 terrain:1000000 $T --json $R/tb.json > $R/tb.md 2> $R/tb.err
echo "tb rc=$?" >> $R/bench_rc.txt; save
kill $SMI
BIN=./kdtree-vk.n LIMX=7 SCENES="teapot suzanne CornellBox-Sphere CornellBox-Original stanford-bunny sponza_dabrovic \
  dragon_vrip_res2 dragon_vrip" all_scenes balanced
(cd tests && for f in *.xz; do unxz -f $f; done && chmod +x *)
mkdir -p /work/main/target/release && cp tests/kdtree-vk /work/main/target/release/kdtree-vk
run 60 ./tests/gpu > $R/gpu.log 2>&1; echo "gpu rc=$?" >> $R/bench_rc.txt; save
run 60 ./tests/cli > $R/cli.log 2>&1; echo "cli rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/*.log; do echo "$(basename $f): $(grep -hE 'test result' $f | head -1)"; grep -hE "^test .*FAILED|panicked" $f | head -4; done
python3 rows.py ta=$R/ta.json tb=$R/tb.json all=$R/all.json | cut -c1-150
python3 -c "
import json
for r in json.load(open('$R/all.json')):
    print(r['scene'][:16], r['config'][:18], 'sah_ratio', r.get('sah_ratio'), 'mm', r['mismatches'], r.get('shadow_mismatches'), r.get('diffuse_mismatches'), 'clk', r.get('clock_ratio'))
"
