#!/bin/bash
# Ready for the next session (not yet run; about 4-5 minutes): issue 19, sponza's heavy bins.
# `.91` = main (the bucketed sweep in every row) against `.92` = main with
# `git apply scripts/device/exp/heavy-bins.patch` (a node whose surviving bins would take more
# compares than twice the sort's compare-exchanges, sum of k^2 over bins of k keys, is swept sorted,
# the bounds' pruning kept: the same trees on lavapipe, also with every node taken sorted), each
# its own process, alternating, the first with the driver's rows; configurations `balanced`,
# `balanced,wg=256` (the dragon -5% with the bucket at the twenty-seventh session, sponza +12%:
# its heavy bins shared by fewer threads), `balanced,sort` and the phase-timestamped `balanced`.
# Build each as a stripped release binary into .carry (bin.tar.xz).
# Prediction: `.92` sponza's split phase back to the sort's (0.63 ms from 0.68 on the H200) or
# below, its build -3 to -6%; the other scenes within 1% of `.91`; with `wg=256` the dragon
# 5.2 ms and sponza no longer slower than at 512 threads.
BUDGET=${BUDGET:-300}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne"
sc=""; for s in $SC; do sc="$sc $S/$s.obj.gz"; done
b() { run 120 ./kdtree-vk.$1 bench $sc --no-cpu ${ANCH---no-anchors} --repeat 10 --verify-size 16 \
  --config balanced --config balanced,wg=256 --config balanced,sort --config balanced,phase-ts \
  --json $R/st$1.$2.json > /dev/null 2>&1; echo "$1 rc=$?" >> $R/bench_rc.txt; save; }
ANCH="" b 91 1
b 92 2
b 91 3
b 92 4
for v in 91 92; do ./kdtree-vk.$v kernel-stats > $R/kstats$v.txt 2>&1; done
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_split" $R/kstats91.txt $R/kstats92.txt | cut -c1-170
python3 phases.py $R
