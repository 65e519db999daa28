#!/bin/bash
# Eighteenth session, short form (about 5 minutes), in order of need: `kdtree-vk.31`
# 1. the dragon, sponza and res2 with the driver's BVH: shipped against trace=f64 (issue 16's 3%
#    bar, the same rays: KDTREE_F64=1), trace=popload (the pop that loads the far child's record,
#    the loop of before bcc0c72), one-pass-refs and node-scan-after (issue 19);
# 2. the same three, ours and the driver's, each timed trace right after an untimed one of the
#    same rays (KDTREE_TRACE_WARM=1: what the traces lose to cold caches);
# 3. the small scenes (issue 19 Must 2): shipped against twg=512, mid-count, one-pass-refs,
#    subtree, node-scan-after;
# 4. the driver's BVH launched in rows of 4096 rays (issue 18's driver rule);
# 5. the gpu_build test binary's subtree-pass, one-pass and look-back tests.
# One line a row last.
BUDGET=${BUDGET:-300}; source .carry/common.sh  # BUDGET: seconds of work, in order of need
export KDTREE_F64=1
B=${B:-./kdtree-vk.31}
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
C=""; for c in balanced balanced,trace=f64 balanced,trace=popload balanced,one-pass-refs balanced,node-scan-after; do C="$C --config $c"; done
run 120 $B bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
run 45 env KDTREE_TRACE_WARM=1 $B bench $L --no-cpu --repeat 5 --verify-size 8 --config balanced --config balanced,trace=popload \
  --json $R/warm.json > $R/warm.md 2>&1
echo "warm rc=$?" >> $R/bench_rc.txt; save
SM="$S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C=""; for c in balanced balanced,twg=512 balanced,mid-count balanced,one-pass-refs balanced,subtree balanced,node-scan-after; do C="$C --config $c"; done
run 80 $B bench $SM --no-cpu --repeat 10 --verify-size 16 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
run 40 env KDTREE_RT_LAUNCH_WIDTH=4096 $B bench $L --no-cpu --repeat 5 --verify-size 8 --config balanced --json $R/rows4096.json > $R/rows4096.md 2>&1
echo "rows4096 rc=$?" >> $R/bench_rc.txt; save
run 60 ./gpu_build.test --test-threads 1 subtree_pass one_pass lookback > $R/tests.txt 2>&1
echo "tests rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -h "^test \|test result" $R/tests*.txt
python3 rows.py l=$R/large.json warm=$R/warm.json s=$R/small.json r4096=$R/rows4096.json
