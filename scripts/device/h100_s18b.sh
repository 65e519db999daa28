#!/bin/bash
# Seventeenth session, short form (about 6.5 minutes; BUDGET 400 runs steps 1-5): the rows of
# h100_s18.sh that decide the most, in order of need, for a session with little device time left:
# 1. the dragon, sponza and res2: shipped (`kdtree-vk.28`), trace=f64 (issue 16's 3% bar on the
#    same rays), one-pass-refs, st-deep, coarse-ts (issue 19);
# 2. the small scenes: shipped against node-scan-after, coarse-ts, twg=512, mid-count (alone and
#    with twg=512), subtree, one-pass-refs (alone and with twg=512 and mid-count);
# 3. the gpu_build tests of the subtree pass, the one-pass and look-back scans and determinism;
# 4. `.old` (dda0808, before issue 16) on the large scenes;
# 5. the driver's BVH launched in rows of 4096 (issue 18's driver rule);
# 6. the large scenes again: subtree, twg=512, mid-count, node-scan-after beside shipped.
# One line a row last.
BUDGET=${BUDGET:-400}; source .carry/common.sh  # BUDGET: seconds of work, in order of need
export KDTREE_F64=1
B=${B:-./kdtree-vk.31}
run 15 $B bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 0 > /dev/null 2>&1
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
C=""; for c in balanced balanced,trace=f64 balanced,trace=popload balanced,one-pass-refs balanced,st-deep balanced,coarse-ts; do C="$C --config $c"; done
run 110 $B bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
SM="$S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C=""; for c in balanced balanced,node-scan-after balanced,coarse-ts balanced,twg=512 balanced,mid-count balanced,mid-count,twg=512 balanced,subtree balanced,one-pass-refs balanced,one-pass-refs,twg=512,mid-count; do C="$C --config $c"; done
run 120 $B bench $SM --no-cpu --repeat 10 --verify-size 16 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
run 75 ./gpu_build.test --test-threads 1 subtree_pass two_gpu_builds one_pass lookback > $R/tests.txt 2>&1
echo "tests rc=$?" >> $R/bench_rc.txt; save
[ -x ./kdtree-vk.old ] && { run 60 ./kdtree-vk.old bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 --json $R/large_old.json > /dev/null 2>&1; save; }
run 45 env KDTREE_RT_LAUNCH_WIDTH=4096 $B bench $L --no-cpu --repeat 5 --verify-size 8 --config balanced --json $R/rows4096.json > $R/rows4096.md 2>&1
echo "rows4096 rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,subtree balanced,twg=512 balanced,mid-count balanced,node-scan-after; do C="$C --config $c"; done
run 110 $B bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 $C --json $R/large2.json > $R/large2.md 2>&1
echo "large2 rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -h "^test \|test result" $R/tests*.txt
python3 rows.py s=$R/small.json l=$R/large.json old=$R/large_old.json r4096=$R/rows4096.json l2=$R/large2.json
