#!/bin/bash
# Ready for the next session (not yet run; about 9 minutes (BUDGET=540), the second round cut where time runs
# out): issue 19, the subtree counting pass and the dragon's disturbed first series.
# `.b0` = main (the thirtieth session's: 68a7ba9's kernels, and 3380e1c's paused builds, which
# change nothing for a rebuild that fits its levels); `.b1` = main +
# `git apply scripts/device/exp/st-fuse.patch` (the counting pass's level prefix fused into the
# previous level's decisions: each split's children's candidate counts computed where the
# children are made, one scan of two values for the leaf references, children and candidates,
# so a level takes 4 barriers where it took 6 and no pass over the frontier of its own); `.b2` =
# main + `exp/st-keep2.patch` (ST_KEEP 4 -> 2: the once-swept levels keep 2 runs a thread, 4
# registers fewer; the counting kernel's 63 registers hold it at 8 workgroups an SM, and 56 would
# give 9); `margin0` = main's `balanced,margin=0` against `balanced`, alternating in one
# process (`Tuning::level_margin`: no empty levels recorded on rebuilds; since 3380e1c a deeper
# tree continues in a second submission instead of re-running, so a candidate to ship);
# `.b6` = main + `exp/subtree-clock.patch` (`stats` with KDTREE_ST_CLOCK=1). The same trees on
# lavapipe (`stats` digests of suzanne and the teapot for each; st-fuse also the bunny and
# tests/build_kernels.rs, tests/gpu_build.rs).
# Build: `cargo build --release` for `.b0`; each patch in a worktree (`git worktree add /work/wt
# HEAD`, `mkdir target; ln -s /work/main/target/shaderc-system target/`, `git apply
# scripts/device/exp/X.patch`, `CARGO_TARGET_DIR=/work/tgt-dev cargo build --release`); `strip
# -o kdtree-vk.bN`; `tar cJf .carry/bin.tar.xz kdtree-vk.b*`; copy common.sh, rows.py,
# phases.py and this script into .carry.
# Predictions: `.b1` the counting pass -8 to -15% (its level prefix was 16% of its cycles on the
# H200, BENCHMARKS.md twenty-ninth session; the children's counts cost a little in the
# decisions), the dragon's build -0.15 to -0.3 ms, the other scenes -2 to -5%; `.b2` the
# counting pass -3 to -10% if the registers drop below 57 (`kernel-stats`), else within 1%;
# `margin=0` suzanne and the teapot -3 to -8%, the large scenes within 1%; `first-guess`
# (combined with it in one config: it changes only the fresh build, margin only the rebuilds)
# the fresh builds -5 to -20% on the small scenes (5-7 empty levels recorded where there were
# 11-14), -2 to -5% on the dragon. The first series: if the
# SM clock (sampled every 100 ms during the first process) sits below its later value while the
# dragon's first series runs, the disturbance is the clocks; if the process that allocated and
# freed 4 GiB first (`pw4096`) has a first series as fast as its second and the one that did not
# (`pw0`) not, it is the driver's fresh allocations (every build allocates its own buffers).
BUDGET=${BUDGET:-540}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne"
sc=""; for s in $SC; do sc="$sc $S/$s.obj.gz"; done
nvidia-smi --query-gpu=timestamp,clocks.sm,clocks.mem,utilization.gpu,power.draw --format=csv -lms 100 > $R/smi.csv 2>&1 &
SMI=$!
run 20 ./kdtree-vk.b0 bench $S/dragon_vrip_res2.obj.gz --no-cpu --no-anchors --repeat 5 > /dev/null 2>&1
b() { run 90 ./kdtree-vk.$1 bench $sc --no-cpu ${ANCH---no-anchors} --repeat 10 --verify-size 16 \
  --config balanced --config balanced,phase-ts --config balanced \
  --json $R/st$1.$2.json > $R/st$1.$2.log 2>&1; echo "$1 rc=$? $(date +%T.%N)" >> $R/bench_rc.txt; save; }
ANCH="" b b0 1
# the first series and fresh allocations: the dragon alone in a process that first allocates,
# writes and frees 4 GiB (bench's KDTREE_PREWARM_MB), then in one that does not
pw() { run 40 env KDTREE_PREWARM_MB=$1 ./kdtree-vk.b0 bench $S/dragon_vrip.obj.gz --no-cpu --no-anchors \
  --repeat 10 --verify-size 16 --config balanced --config balanced --json $R/pw$1.json > $R/pw$1.log 2>&1
  echo "pw$1 rc=$? $(date +%T.%N)" >> $R/bench_rc.txt; save; }
pw 4096
pw 0
b b1 2
run 90 ./kdtree-vk.b0 bench $sc --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced \
  --config balanced,margin=0,first-guess --config balanced --config balanced,margin=0,first-guess \
  --json $R/margin.json > $R/margin.log 2>&1
echo "margin rc=$? $(date +%T.%N)" >> $R/bench_rc.txt; save
b b2 3
for s in dragon_vrip sponza_dabrovic stanford-bunny; do
  run 40 env KDTREE_ST_CLOCK=1 ./kdtree-vk.b6 stats $S/$s.obj.gz > $R/clock.$s.txt 2>&1; done; save
for v in b0 b1 b2; do ./kdtree-vk.$v kernel-stats > $R/kstats$v.txt 2>&1; done
save
b b0 5
b b1 6
b b2 7
kill $SMI 2>/dev/null
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_subtree" $R/kstats*.txt | cut -c1-170
grep -H -E "clock" $R/clock.*.txt | cut -c1-200
python3 phases.py $R
python3 rows.py pw4096=$R/pw4096.json pw0=$R/pw0.json margin=$R/margin.json
# the fresh builds (first-guess records the levels a tree is expected to use; `balanced` all)
python3 -c "import json; [print('%-16s %-30s fresh %7.3f rebuilds %7.3f' % (r['scene'][:16], r['config'], \
  r['build_ms_fresh'], r['build_ms_median'])) for r in json.load(open('$R/margin.json'))]" 
# the SM clock during the first process (its first series is the dragon's)
awk -F', ' 'NR > 1 && NR % 10 == 0 { print $1, $2, $4 }' $R/smi.csv | head -60
