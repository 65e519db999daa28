#!/bin/bash
# Ready for the next session (not yet run; about 9-10 minutes, the second round cut where time runs
# out): issue 19, the split kernels and the subtree counting pass.
# `.91` = main (the bucketed sweep in every row); `.92` = main with
# `git apply scripts/device/exp/heavy-bins.patch` (a node whose surviving bins would take more
# compares than twice the sort's compare-exchanges, sum of k^2 over bins of k keys, is swept
# sorted, the bounds' pruning kept); `.93` = main with `exp/split-reduce.patch` (the split
# kernels' best candidate by subgroup operations and one pass of thread 0 over the subgroups:
# 2 barriers where the tree over the threads took 1 + log2 of the workgroup size, 10 at 512);
# `.94` = main with both; `.95` = main with `exp/bucket-regs.patch` (the bucketed sweep's
# references' bounds loaded once into registers for its three passes where a thread has at most
# 2 (mid: 1), instead of three rounds of loads; it conflicts with heavy-bins.patch). The same trees on lavapipe (`stats` digests; the level's decisions
# against the CPU twin; heavy-bins also with every node taken sorted). Each its own process, in
# the order 91 92 93 94 95 91 92 93 94 95, the first with the driver's rows; configurations
# `balanced`, `balanced,wg=256` (the dragon -5% with the bucket at the twenty-seventh session,
# sponza +12%: its heavy bins shared by fewer threads) and `balanced,phase-ts`, `.91` also
# `balanced,sort`.
# `.96` = main + `exp/subtree-clock.patch` (stats only, with KDTREE_ST_CLOCK=1), `.97` = main +
# `exp/bucket-scan.patch`, `.98` = main + `exp/st-lean.patch`, `.99` = main +
# `exp/mid-spread.patch`, `.m0` = main + `exp/margin0.patch` (the twenty-eighth session's; not
# run yet either).
# Build each as a stripped release binary into .carry (bin.tar.xz): `cargo build --release`
# for `.91`; each patch in a worktree (`git worktree add /work/wt HEAD`, `mkdir target; ln -s
# /work/main/target/shaderc-system target/`, `git apply scripts/device/exp/X.patch`,
# `CARGO_TARGET_DIR=/work/tgt-dev cargo build --release`); `strip -o kdtree-vk.NN`; `tar cJf
# .carry/bin.tar.xz kdtree-vk.9*`; copy common.sh, rows.py, phases.py and this script into .carry.
# Prediction: `.92` sponza's split phase back to the sort's (0.63 ms from 0.68 on the H200) or
# below, its build -3 to -6%, the other scenes within 1% of `.91`; with `wg=256` the dragon
# ~5.2 ms and sponza no longer slower than at 512 threads. `.93` every split phase -3 to -8%
# (suzanne's most: its levels are short), the builds -1 to -3%. `.95` the split phase -3 to -10%
# if the registers do not cost occupancy. `.97` the split phase -1 to -3%. `.96`: if the GPU
# splits the counting pass's time like lavapipe's work (BENCHMARKS.md, twenty-eighth session:
# the sweep ~50%, the root masks ~20%), the sweep is the lever; if latency rules, the short
# phases between barriers (the prefixes, the decisions) weigh far more than their lavapipe shares.
BUDGET=${BUDGET:-580}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne"
sc=""; for s in $SC; do sc="$sc $S/$s.obj.gz"; done
# (the GPU's clocks up before the first timed process: the twenty-seventh session's first series
# ran at a cold start)
run 20 ./kdtree-vk.91 bench $S/dragon_vrip_res2.obj.gz --no-cpu --no-anchors --repeat 5 > /dev/null 2>&1
b() { run 120 ./kdtree-vk.$1 bench $sc --no-cpu ${ANCH---no-anchors} --repeat 10 --verify-size 16 \
  --config balanced --config balanced,wg=256 --config balanced,phase-ts ${XC:-} \
  --json $R/st$1.$2.json > /dev/null 2>&1; echo "$1 rc=$?" >> $R/bench_rc.txt; save; }
ANCH="" XC="--config balanced,sort" b 91 1
# `.9c` = main + heavy-bins, split-reduce, bucket-scan, st-lean and mid-spread together (what
# would ship if each gains; mid-spread's candidates also take the sorted counts of a heavy node):
# prediction: the dragon 5.49 -> 5.0-5.2 ms (H200), sponza's split back to the sort's
b 9c 1
b 92 2
b 93 3
# `.97` = main + exp/bucket-scan.patch (the bucketed sweep's six bin prefixes a subgroup each, not a
# thread each over 32 / 64 bins): prediction: split phase -1 to -3%
b 97 5
# `.98` = main + exp/st-lean.patch (the counting pass without two integer divisions a candidate,
# the root's masks a loop a mask word): prediction: the counting pass -5 to -12% if it is bound
# by instructions issued, ~0 if by latency
b 98 5
# `.99` = main + exp/mid-spread.patch (the mid kernel's bucketed sweep a thread a candidate, 6m
# over its 256 threads instead of 6 a reference on m of them, its bounds kept in shared memory
# by the bins pass for the counting sort and the candidates): prediction: the split phase -5 to
# -15% (the mid nodes hold most of the dragon's levels 12-17), builds -2 to -5% on the dragon,
# res2 and the bunny
b 99 5
# `.m0` = main + exp/margin0.patch (LEVEL_MARGIN 0: a rebuild records no empty level; a measure
# of what the two empty levels cost, not a change to ship as is: a deforming mesh's deeper tree
# would re-run): prediction: suzanne and the teapot -3 to -8%, the large scenes within 1%
b m0 5
# `.96` = main + exp/subtree-clock.patch: SM cycles per phase of the subtree counting pass and the
# bucketed split kernels (thread 0 between its barriers, summed over the workgroups in units of 16
# cycles), `stats`
for s in dragon_vrip sponza_dabrovic stanford-bunny suzanne; do
  run 40 env KDTREE_ST_CLOCK=1 ./kdtree-vk.96 stats $S/$s.obj.gz > $R/clock.$s.txt 2>&1; done; save
for v in 91 9c 92 93 94 95 97 98 99; do ./kdtree-vk.$v kernel-stats > $R/kstats$v.txt 2>&1; done
./kdtree-vk.91 kernel-stats --config balanced,sort > $R/kstats91s.txt 2>&1
save
b 95 5
b 94 4
XC="--config balanced,sort" b 91 6
b 9c 6
b 92 7
b 93 8
b 94 9
b 95 10
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_split" $R/kstats9*.txt | cut -c1-170
grep -H -E "clock|count [0-9]" $R/clock.*.txt | cut -c1-200
python3 phases.py $R
