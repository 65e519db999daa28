#!/bin/bash
# Device run of the fifth performance session, third part (results in $OUT/r, tarred to
# $OUT/run.tar.gz after every step, a short table printed last): the subtree pass's workgroup size
# (swg=) on the best configuration so far (B) and B without the subtree pass, on the three large
# scenes in one bench; the fastest dragon configuration (BEST) with the driver's BVH anchors and
# the CPU reference on every shared scene (merged and plotted); per-level stats; the GPU tests.
BUDGET=${BUDGET:-300}; source .carry/common.sh
BIG="$S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/dragon_vrip.obj.gz"
A=balanced,mid=256,wg=512,mwg=128
B=$A,subtree,lookback=nodes
CF="$A,lookback=nodes $B $B,swg=64 $B,swg=128"
NEW=""; for c in $CF; do NEW="$NEW --config $c"; done
run 70 ./kdtree-vk bench $BIG --no-cpu --no-anchors --repeat 10 --verify-size 0 $NEW --json $R/new.json > $R/new.md 2>&1; save
BEST=$(python3 -c "
import json
rows = [r for r in json.load(open('$R/new.json')) if r['scene'] == 'dragon_vrip.obj.gz']
print(min(rows, key=lambda r: r['build_ms_median'])['config'])" 2>/dev/null || echo $B)
echo "$BEST" > $R/best.txt
all_scenes $BEST quality fast
run 40 ./tests/gpu_build --test-threads 4 > $R/test_gpu_build.txt 2>&1; echo "gpu_build rc=$?" >> $R/tests.txt; save
run 20 ./tests/build_kernels --test-threads 4 > $R/test_build_kernels.txt 2>&1; echo "build_kernels rc=$?" >> $R/tests.txt; save
run 30 ./kdtree-vk stats $S/dragon_vrip.obj.gz --warmup 20 --config $BEST > $R/stats_dragon_best.txt 2>&1; save
cat $R/device.txt $R/best.txt $R/tests.txt $R/bench_rc.txt $R/skipped.txt 2>/dev/null | tr '\n' ' '; echo; grep -E "build |phases|empty" $R/stats_dragon*.txt
table new.json all.json
