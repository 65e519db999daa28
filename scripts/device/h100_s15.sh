#!/bin/bash
# Fourteenth session (about 7 minutes): this session's binary `.24` against its own ablations in
# one bench (same binary, ratios), `.23` (a59abb0) and `.old` (dda0808, issue 16's old binary):
# 1. the small scenes (issue 19 Must 2): `.24` shipped (8 lanes a tiny node, the sort through
#    shared memory) against twg=64 (one lane), reg-sort, both (= `.23`'s split), and two probes of
#    where a small level's split goes (mwg=256: twice the mid kernel's threads; tiny=32: nodes of
#    17-32 references to the lane kernel), with the driver's BVH; `.23` beside it;
# 2. `stats` of suzanne and the teapot with `.24` (per-level phases);
# 3. the dragon, sponza and res2 (issues 16, 18, 19): shipped, reg-sort, twg=64, trace=f64 (the
#    f64 arithmetic of before issue 16 on the same rays: KDTREE_F64=1), trace=refs, and the
#    driver's BVH; then `.old` on the same scenes; then shipped and reg-sort again (noise).
# One line a row last.
BUDGET=${BUDGET:-500}; source .carry/common.sh  # BUDGET: seconds of work, in order of need
export KDTREE_F64=1
run 15 ./kdtree-vk.24 bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 0 > /dev/null 2>&1
SM="$S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C=""; for c in balanced balanced,twg=64 balanced,reg-sort balanced,twg=64,reg-sort balanced,mwg=256 balanced,tiny=32; do C="$C --config $c"; done
run 100 ./kdtree-vk.24 bench $SM --no-cpu --repeat 10 --verify-size 16 $C --json $R/small_24.json > $R/small_24.md 2>&1
echo "small24 rc=$?" >> $R/bench_rc.txt; save
run 40 ./kdtree-vk.23 bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --json $R/small_23.json > /dev/null 2>&1; save
for sc in suzanne teapot; do run 20 ./kdtree-vk.24 stats $S/$sc.obj.gz --warmup 10 > $R/stats_$sc.txt 2>&1; done; save
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
C=""; for c in balanced balanced,reg-sort balanced,twg=64 balanced,trace=f64 balanced,trace=refs; do C="$C --config $c"; done
run 170 ./kdtree-vk.24 bench $L --no-cpu --repeat 15 --verify-size 16 $C --json $R/large_24.json > $R/large_24.md 2>&1
echo "large24 rc=$?" >> $R/bench_rc.txt; save
run 70 ./kdtree-vk.old bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 --json $R/large_old.json > /dev/null 2>&1; save
run 70 ./kdtree-vk.24 bench $L --no-cpu --no-anchors --repeat 15 --verify-size 8 --config balanced --config balanced,reg-sort \
  --json $R/large_24b.json > /dev/null 2>&1; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -h "^build\|phases" $R/stats_*.txt
python3 rows.py s24=$R/small_24.json s23=$R/small_23.json l24=$R/large_24.json old=$R/large_old.json l24b=$R/large_24b.json
