#!/bin/bash
# Twenty-sixth session, run 1 (about 4 minutes): issue 19, the subtree counting pass's latency and
# the dead subtree-root references. `.80` = 156d778 (the session's start), `.84` = 360974d (the
# subtree roots' references at the end of the leaf reference buffer: none left dead in the tree),
# `.85` = `.84` with a level of at most 4 candidates a thread swept once (each thread keeps its
# runs' lowest cost and candidate in registers; pass 1 only offers them) and the level's two
# workgroup prefixes in two halves of their scratch (no barrier after their reads: 8 barriers a
# level -> 6); each its own process, alternating; the last `.85` process with the driver's BVH
# (its rows beside ours); `kernel-stats` of each (`.81` = `.80` with the one sweep alone, `.82`
# = `.81` with the prefixes' halves).
# Prediction: `.85` the counting pass -10 to -25% on the dragon and res2 (2.2 and 0.96 ms at
# `.80`) if the registers stay at 64 or fewer, slower where they pass 64 (7 workgroups an SM);
# `.84`: the dragon's tree 131.7 -> ~77 MiB, its build -0.05 to -0.1 ms (leaf_tris writes 43%
# fewer triangles).
BUDGET=${BUDGET:-260}; source .carry/common.sh
for b in 80 81 82 84 85; do ./kdtree-vk.$b kernel-stats > $R/kstats$b.txt 2>&1; done
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne" alt_bench 40 80 84 85 80 84
p=""; for s in dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne; do p="$p $S/$s.obj.gz"; done
run 70 ./kdtree-vk.85 bench $p --no-cpu --repeat 10 --verify-size 16 --config balanced --config balanced,phase-ts \
  --json $R/st85.6.json > $R/final85.md 2>&1
echo "85 with the driver rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_subtree" $R/kstats80.txt $R/kstats81.txt $R/kstats82.txt $R/kstats85.txt | cut -c1-170
python3 phases.py $R
python3 rows.py F=$R/st85.6.json 2>/dev/null | grep vk_ | head -20
