#!/bin/bash
# Ready for the next session (not yet run; about 6 minutes): issue 19, the split kernels.
# `.91` = main (the bucketed sweep in every row); `.92` = main with
# `git apply scripts/device/exp/heavy-bins.patch` (a node whose surviving bins would take more
# compares than twice the sort's compare-exchanges, sum of k^2 over bins of k keys, is swept
# sorted, the bounds' pruning kept); `.93` = main with `exp/split-reduce.patch` (the split
# kernels' best candidate by subgroup operations and one pass of thread 0 over the subgroups:
# 2 barriers where the tree over the threads took 1 + log2 of the workgroup size, 10 at 512);
# `.94` = main with both. The same trees on lavapipe (`stats` digests; the level's decisions
# against the CPU twin; heavy-bins also with every node taken sorted). Each its own process, in
# the order 91 92 93 94 91 92 93 94, the first with the driver's rows; configurations
# `balanced`, `balanced,wg=256` (the dragon -5% with the bucket at the twenty-seventh session,
# sponza +12%: its heavy bins shared by fewer threads), `balanced,sort` and `balanced,phase-ts`.
# Build each as a stripped release binary into .carry (bin.tar.xz).
# Prediction: `.92` sponza's split phase back to the sort's (0.63 ms from 0.68 on the H200) or
# below, its build -3 to -6%, the other scenes within 1% of `.91`; with `wg=256` the dragon
# ~5.2 ms and sponza no longer slower than at 512 threads. `.93` every split phase -3 to -8%
# (suzanne's most: its levels are short), the builds -1 to -3%.
BUDGET=${BUDGET:-420}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne"
sc=""; for s in $SC; do sc="$sc $S/$s.obj.gz"; done
b() { run 120 ./kdtree-vk.$1 bench $sc --no-cpu ${ANCH---no-anchors} --repeat 10 --verify-size 16 \
  --config balanced --config balanced,wg=256 --config balanced,sort --config balanced,phase-ts \
  --json $R/st$1.$2.json > /dev/null 2>&1; echo "$1 rc=$?" >> $R/bench_rc.txt; save; }
ANCH="" b 91 1
b 92 2
b 93 3
b 94 4
b 91 5
b 92 6
b 93 7
b 94 8
for v in 91 92 93 94; do ./kdtree-vk.$v kernel-stats > $R/kstats$v.txt 2>&1; done
./kdtree-vk.91 kernel-stats --config balanced,sort > $R/kstats91s.txt 2>&1
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_split" $R/kstats9*.txt | cut -c1-170
python3 phases.py $R
