#!/bin/bash
# Seventeenth session (about 10 minutes): `kdtree-vk.31` (the builder of f531e82, the trace and bench of this commit: the subtree pass a level at a time,
# the precise SAH, the node scan beside the reference scan's first pass, and the reference scan in
# one pass as the knob `one-pass-refs`) against its own ablations in one bench per scene set (same
# binary, ratios), with the driver's BVH, in order of need:
# 1. the small scenes (issue 19 Must 2): shipped (H100 row: one lane a tiny node, the sort through
#    shared memory, no subtree pass but for the 34-triangle box, the node scan beside the
#    reference scan, the reference scan's pass 3) against node-scan-after, coarse-ts (no
#    timestamp after each pass: what the five a level cost), twg=512, reg-sort, mid-count (alone
#    and with twg=512), the subtree pass in its wide order (`subtree`), one-pass-refs (alone and
#    with twg=512 and mid-count): the H100 row is set from these;
# 2. the driver's BVH launched in rows of 4096 rays (KDTREE_RT_LAUNCH_WIDTH=4096, the launch of
#    sessions 8-14) on the dragon, sponza and res2, against the one-row launch in 3 (issue 18's
#    driver rule);
# 2b. the same three, ours and the driver's, each timed trace after an untimed one of the same
#    rays (KDTREE_TRACE_WARM=1: what the traces spend on misses of a cache the previous kind's 2M
#    rays left cold; sponza's shadow rays are 8k live rays of 2M, a latency chain);
# 3. the dragon, sponza and res2 (issues 16, 18, 19): shipped, st-deep (the dragon's subtree pass
#    depth-first, the order of sessions 3-15), subtree (sponza's and res2's with the wide order),
#    twg=512, mid-count, one-pass-refs, coarse-ts, trace=f64 (the f64 arithmetic of before issue
#    16 on the same rays: KDTREE_F64=1), trace=popload (the pop that loads the far child's record,
#    the loop of before this commit: what stacking the record saves);
# 4. the same without anchors: node-scan-after, reg-sort, trace=refs, leaf=4, leaf=8;
# 5. `stats` of suzanne and the dragon (per-level phases);
# 6. `.old` (dda0808, before issue 16) on the same scenes, then shipped and trace=f64 again;
# 7. the test binary gpu_build.test (tests/gpu_build.rs of the same commit): the subtree-pass,
#    one-pass and determinism tests after the large scenes (the precise SAH, the wide order and
#    the one-pass scan on NVIDIA's compiler), then the whole file with what is left.
# One line a row last.
BUDGET=${BUDGET:-570}; source .carry/common.sh  # BUDGET: seconds of work, in order of need
export KDTREE_F64=1
B=${B:-./kdtree-vk.31}
run 15 $B bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 0 > /dev/null 2>&1
SM="$S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C=""; for c in balanced balanced,node-scan-after balanced,coarse-ts balanced,twg=512 balanced,reg-sort balanced,mid-count balanced,mid-count,twg=512 balanced,subtree balanced,one-pass-refs balanced,one-pass-refs,twg=512,mid-count; do C="$C --config $c"; done
run 135 $B bench $SM --no-cpu --repeat 10 --verify-size 16 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
run 45 env KDTREE_RT_LAUNCH_WIDTH=4096 $B bench $L --no-cpu --repeat 5 --verify-size 8 --config balanced --json $R/rows4096.json > $R/rows4096.md 2>&1
echo "rows4096 rc=$?" >> $R/bench_rc.txt; save
run 45 env KDTREE_TRACE_WARM=1 $B bench $L --no-cpu --repeat 5 --verify-size 8 --config balanced --json $R/warm.json > $R/warm.md 2>&1
echo "warm rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,trace=popload balanced,st-deep balanced,subtree balanced,twg=512 balanced,mid-count balanced,one-pass-refs balanced,coarse-ts balanced,trace=f64; do C="$C --config $c"; done
run 165 $B bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
run 75 ./gpu_build.test --test-threads 1 subtree_pass two_gpu_builds one_pass lookback > $R/tests.txt 2>&1
echo "tests rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,node-scan-after balanced,reg-sort balanced,trace=refs balanced,leaf=4 balanced,leaf=8; do C="$C --config $c"; done
run 115 $B bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 $C --json $R/large2.json > $R/large2.md 2>&1
echo "large2 rc=$?" >> $R/bench_rc.txt; save
run 20 $B stats $S/suzanne.obj.gz --warmup 10 > $R/stats_suzanne.txt 2>&1
run 20 $B stats $S/dragon_vrip.obj.gz --warmup 5 > $R/stats_dragon.txt 2>&1; save
[ -x ./kdtree-vk.old ] && { run 60 ./kdtree-vk.old bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 --json $R/large_old.json > /dev/null 2>&1; save; }
run 45 $B bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced,trace=f64 \
  --json $R/large_b.json > /dev/null 2>&1; save
run 120 ./gpu_build.test --test-threads 4 > $R/tests_all.txt 2>&1; echo "tests_all rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -h "^build\|phases\|empty" $R/stats_*.txt; grep -h "^test \|test result" $R/tests*.txt
python3 rows.py s=$R/small.json l=$R/large.json old=$R/large_old.json r4096=$R/rows4096.json warm=$R/warm.json l2=$R/large2.json lb=$R/large_b.json
