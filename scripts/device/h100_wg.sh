#!/bin/bash
# Device run of the fifth performance session (within one call's 600 s; results in $OUT/r, tarred
# to $OUT/run.tar.gz after every step, a short table printed last): the split kernels' workgroup
# sizes (wg=, mwg=) and the windowed look-back against the session's start binary
# (kdtree-vk.head) on the three large scenes in one bench; the configuration with the fastest
# dragon build is then picked (BEST) and run with the driver's BVH anchors and the CPU reference
# on every shared scene (merged and plotted), per-level stats, the procedural scaling, the GPU tests.
BUDGET=${BUDGET:-300}; source .carry/common.sh
BIG="$S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/dragon_vrip.obj.gz"
CF="balanced balanced,mid=256 balanced,mid=256,wg=256 balanced,mid=256,wg=512 balanced,mid=256,wg=512,mwg=128 balanced,mid=256,wg=512,mwg=256 balanced,mid=256,wg=512,lookback balanced,wg=512 balanced,subtree,mid=256,wg=512 balanced,subtree,mid=256,wg=512,lookback"
NEW=""; for c in $CF; do NEW="$NEW --config $c"; done
run 90 ./kdtree-vk bench $BIG --no-cpu --no-anchors --repeat 10 --verify-size 0 $NEW --json $R/new.json > $R/new.md 2>&1; save
run 30 ./kdtree-vk.head bench $BIG --no-cpu --no-anchors --repeat 10 --verify-size 0 --json $R/head.json > $R/head.md 2>&1; save
BEST=$(python3 -c "
import json
rows = [r for r in json.load(open('$R/new.json')) if r['scene'] == 'dragon_vrip.obj.gz']
print(min(rows, key=lambda r: r['build_ms_median'])['config'])" 2>/dev/null || echo balanced)
echo "$BEST" > $R/best.txt
run 40 ./kdtree-vk stats $S/dragon_vrip.obj.gz --warmup 20 --config $BEST > $R/stats_dragon_best.txt 2>&1; save
all_scenes balanced $BEST quality fast
run 60 ./kdtree-vk bench terrain:100000 terrain:1000000 terrain:4000000 terrain:10000000 --config balanced --config $BEST --no-cpu --no-anchors --repeat 3 --verify-size 32 --json $R/terrain.json > $R/terrain.md 2>&1; save
for t in gpu_build build_kernels; do
  run 150 ./tests/$t --test-threads 4 > $R/test_$t.txt 2>&1; echo "$t rc=$?" >> $R/tests.txt
done
save
cat $R/device.txt $R/best.txt $R/tests.txt $R/bench_rc.txt $R/skipped.txt 2>/dev/null | tr '\n' ' '; echo; grep -E "build |phases|empty" $R/stats_dragon*.txt
table head.json new.json all.json terrain.json
