#!/bin/bash
# Issue 19: the bucketed sweep (`bucket`: the group and mid kernels' exact sweep without the
# bitonic sort: a counting sort of each axis's keys into 64 (mid: 32) bins of the cell, a
# candidate counted against its own bin's keys, bins whose lower bound is above the lowest upper
# bound skipped; the same trees on lavapipe). `.90` = main + the bucket variants (configs
# `balanced` and `balanced,bucket`, with and without phase timestamps, in one process); `.87` =
# main + exp/subgroup-prefix.patch, `.89` = main + exp/mailbox.patch (issue 18), each its own
# process, after `stats` of the dragon with the bucket (per-level split) (a short budget: the
# session's tries that got no machine spent most of its device time).
# The first `.90` process with the driver's BVH; the second also `bucket,mwg=128` and
# `bucket,wg=256` (the kernels' sizes with the cheaper sweep).
# Prediction: the split phase -30 to -60% on the dragon (2.43 ms: the group kernel's 55 barriers
# of a 1024-key sort against ~6), the build -0.7 to -1.4 ms.
BUDGET=${BUDGET:-300}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne"
sc=""; for s in $SC; do sc="$sc $S/$s.obj.gz"; done
b90() { run 150 ./kdtree-vk.90 bench $sc --no-cpu ${ANCH---no-anchors} --repeat 10 --verify-size 16 \
  --config balanced,bucket --config balanced --config balanced,bucket,phase-ts --config balanced,phase-ts ${X90:-} \
  --json $R/st90.$1.json > /dev/null 2>&1; echo "90 rc=$?" >> $R/bench_rc.txt; save; }
./kdtree-vk.90 kernel-stats --config balanced,bucket > $R/kstats90b.txt 2>&1
ANCH="" b90 1
run 40 ./kdtree-vk.90 stats $S/dragon_vrip.obj.gz --warmup 2 --config balanced,bucket > $R/stats90b.txt 2>&1
save
X90="--config balanced,bucket,mwg=128 --config balanced,bucket,wg=256" b90 2
SC="$SC" alt_bench 40 89 87
for b in 86 87 89; do ./kdtree-vk.$b kernel-stats > $R/kstats$b.txt 2>&1; done
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_split|^trace" $R/kstats90b.txt $R/kstats87.txt $R/kstats89.txt | cut -c1-170
grep -E "phases" $R/stats90b.txt $R/stats90.txt | cut -c1-250
python3 phases.py $R
