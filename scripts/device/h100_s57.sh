#!/bin/bash
# h100_s57.sh (thirty-seventh session; h100_s56.sh with tests/embed, about 300 s, BUDGET=540):
# h100_s56 found two tests/gpu_build failures on the H100 (fixed at 8ee4f14); this re-runs it all.
# what issue 19 still needs shown at the final code, on one machine. (1) tests/gpu_build and
# tests/stress on the H100 (subgroups of 32; lavapipe has 8): the ranked levels and the fused
# preparation against their reference trees there. (2) Must 3: terrains of 1M and 10M triangles
# (ms per million), and 30M built and verified. (3) Must 4's SAH ratios: the shared scenes with
# the CPU reference and the driver (`all_scenes`, the dragon last: its CPU build is the longest).
# Prepare: `scripts/device/prepare.sh h100_s56.sh n1=HEAD` (SCENES: all eight, and the Cornell
# boxes' .mtl copied into .carry/scenes), then the test binaries: `cargo test --release
# --features test-hooks --no-run --test stress --test gpu_build`, each `strip -o
# .carry/tests/NAME target/release/deps/NAME-HASH` and `xz -3` (about 3 MB each).
# Predictions: every test passes; the figures as h100_s56's at e71943e (the fix changes only a
# paused build): terrain:1M ~7.2 ms, 10M ~57.6, 30M ~122, 0 mismatches; SAH ratios the same
# (<= 1.048); the dragon 4.90-4.98 ms, the teapot 0.49-0.50.
BUDGET=${BUDGET:-540}; source .carry/common.sh
(cd tests && unxz -f gpu_build.xz stress.xz embed.xz && chmod +x gpu_build stress embed)
run 90 ./tests/gpu_build > $R/gpu_build.log 2>&1; echo "gpu_build rc=$?" >> $R/bench_rc.txt; save
run 80 ./tests/stress > $R/stress.log 2>&1; echo "stress rc=$?" >> $R/bench_rc.txt; save
run 60 ./tests/embed > $R/embed.log 2>&1; echo "embed rc=$?" >> $R/bench_rc.txt; save
run 100 ./kdtree-vk.n1 bench terrain:1000000 terrain:10000000 --no-cpu --no-anchors --repeat 5 --verify-size 16 \
  --width 960 --height 540 --json $R/t_10m.json > $R/t_10m.md 2>&1; echo "t10m rc=$?" >> $R/bench_rc.txt; save
run 140 ./kdtree-vk.n1 bench terrain:30000000 --no-cpu --no-anchors --repeat 3 --warmup 1 --verify-size 8 \
  --width 960 --height 540 --json $R/t_30m.json > $R/t_30m.md 2>&1; echo "t30m rc=$?" >> $R/bench_rc.txt; save
BIN=./kdtree-vk.n1 LIMX=6 SCENES="teapot suzanne CornellBox-Sphere CornellBox-Original stanford-bunny sponza_dabrovic \
  dragon_vrip_res2 dragon_vrip" all_scenes balanced
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -hE "test result|FAILED|panicked" $R/gpu_build.log $R/stress.log $R/embed.log | head -10
python3 rows.py t10m=$R/t_10m.json t30m=$R/t_30m.json all=$R/all.json | cut -c1-150
python3 -c "
import json
for r in json.load(open('$R/all.json')):
    print(r['scene'][:16], r['config'][:18], 'sah_ratio', r.get('sah_ratio'), 'mm', r['mismatches'])
"
