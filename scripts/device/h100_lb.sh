#!/bin/bash
# Device run of the fifth performance session, second part (results in $OUT/r, tarred to
# $OUT/run.tar.gz after every step, a short table printed last): the look-back scans per scan
# (lookback=nodes / lookback=refs / both) with the 256-tile walk window, on the split kernels'
# best measured sizes (A), with and without the subtree pass, on the three large scenes in one
# bench; kdtree-vk.head (c46e20a: the 32-tile window) on the same configurations; the level
# harness on the device (levels of more than 256 tiles); the fastest dragon configuration (BEST)
# with the driver's BVH anchors and the CPU reference on every shared scene; per-level stats; the
# procedural scaling with and without the subtree pass; the whole-build GPU tests.
BUDGET=${BUDGET:-300}; source .carry/common.sh
BIG="$S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/dragon_vrip.obj.gz"
A=balanced,mid=256,wg=512,mwg=128
CF="$A $A,lookback=nodes $A,lookback $A,lookback=refs $A,subtree,lookback=nodes $A,subtree,lookback"
NEW=""; for c in $CF; do NEW="$NEW --config $c"; done
run 80 ./kdtree-vk bench $BIG --no-cpu --no-anchors --repeat 10 --verify-size 0 $NEW --json $R/new.json > $R/new.md 2>&1; save
run 40 ./tests/build_kernels --test-threads 4 > $R/test_build_kernels.txt 2>&1; echo "build_kernels rc=$?" >> $R/tests.txt; save
run 40 ./kdtree-vk.head bench $BIG --no-cpu --no-anchors --repeat 10 --verify-size 0 --config $A --config $A,lookback --json $R/head.json > $R/head.md 2>&1; save
BEST=$(python3 -c "
import json
rows = [r for r in json.load(open('$R/new.json')) if r['scene'] == 'dragon_vrip.obj.gz']
print(min(rows, key=lambda r: r['build_ms_median'])['config'])" 2>/dev/null || echo $A)
echo "$BEST" > $R/best.txt
all_scenes $BEST quality fast
run 30 ./kdtree-vk stats $S/dragon_vrip.obj.gz --warmup 20 --config $BEST > $R/stats_dragon_best.txt 2>&1; save
run 90 ./tests/gpu_build --test-threads 4 > $R/test_gpu_build.txt 2>&1; echo "gpu_build rc=$?" >> $R/tests.txt; save
run 60 ./kdtree-vk bench terrain:1000000 terrain:4000000 terrain:10000000 --config $A,lookback=nodes --config $A,subtree,lookback=nodes --no-cpu --no-anchors --repeat 3 --verify-size 32 --json $R/terrain.json > $R/terrain.md 2>&1; save
cat $R/device.txt $R/best.txt $R/tests.txt $R/bench_rc.txt $R/skipped.txt 2>/dev/null | tr '\n' ' '; echo; grep -E "build |phases|empty" $R/stats_dragon*.txt
table head.json new.json all.json terrain.json
