#!/bin/bash
# Nineteenth session, second run (about 7 minutes), in order of need: `kdtree-vk.33` (f4ef230: the
# pop loads the record again, the f64 trace on GH100, twg=512 and one-pass-refs in the H100 row)
# against `kdtree-vk.32` (f5c24a1, the eighteenth session's) in one call:
# 1. the dragon, sponza and res2 with the driver's BVH: shipped, trace=ff (the f64-free kernel),
#    trace=stacked (the eighteenth session's loop), the row's build choices off (two-pass-refs,twg=64);
# 2. `.32` on the same scenes, shipped (no driver);
# 3. the small scenes with the driver: shipped, twg=64, two-pass-refs, subtree; `.32` shipped;
# 4. res2 (its split 4.9 ms, above the dragon's): reg-sort, subtree, mid-count; `stats` (per level);
# 5. the stress suite (shipped, then KDTREE_NO_F64=1) and the gpu_build subtree/one-pass/look-back
#    tests (f4ef230's test binaries).
# One line a row last.
BUDGET=${BUDGET:-420}; source .carry/common.sh  # BUDGET: seconds of work, in order of need
A=./kdtree-vk.33; O=./kdtree-vk.32
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
SM="$S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C=""; for c in balanced balanced,trace=ff balanced,trace=stacked balanced,two-pass-refs,twg=64; do C="$C --config $c"; done
run 110 $A bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
run 50 $O bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --json $R/large_old.json > $R/large_old.md 2>&1
echo "large_old rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,twg=64 balanced,two-pass-refs balanced,subtree; do C="$C --config $c"; done
run 60 $A bench $SM --no-cpu --repeat 10 --verify-size 16 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
run 25 $O bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --json $R/small_old.json > $R/small_old.md 2>&1
echo "small_old rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,reg-sort balanced,subtree balanced,mid-count; do C="$C --config $c"; done
run 40 $A bench $S/dragon_vrip_res2.obj.gz --no-cpu --no-anchors --repeat 5 --verify-size 8 $C --json $R/res2.json > $R/res2.md 2>&1
echo "res2 rc=$?" >> $R/bench_rc.txt
run 20 $A stats $S/dragon_vrip_res2.obj.gz > $R/res2_stats.txt 2>&1; save
run 60 ./stress.test --test-threads 2 > $R/tests_stress.txt 2>&1
echo "stress rc=$?" >> $R/bench_rc.txt; save
run 60 env KDTREE_NO_F64=1 ./stress.test --test-threads 2 > $R/tests_stress_nof64.txt 2>&1
echo "stress_nof64 rc=$?" >> $R/bench_rc.txt; save
run 60 ./gpu_build.test --test-threads 1 subtree_pass one_pass lookback > $R/tests.txt 2>&1
echo "tests rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -h "^test \|test result" $R/tests*.txt
python3 rows.py l=$R/large.json old=$R/large_old.json s=$R/small.json sold=$R/small_old.json res2=$R/res2.json
