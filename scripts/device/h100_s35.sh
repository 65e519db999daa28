#!/bin/bash
# Twenty-sixth session, run 1 (about 8 minutes; `.81` gets kernel-stats only): issue 19, the subtree counting pass's latency and
# the dead subtree-root references. `.80` = 156d778 (the session's start) against `.81` = a level
# of at most 4 candidates a thread swept once (each thread keeps its runs' lowest cost and
# candidate in registers; pass 1 only offers them), `.82` = `.81` with the two workgroup prefixes
# of a level in two halves of their scratch (no barrier after their reads: 8 barriers a level ->
# 6), `.84` = 360974d (`.80` with the subtree roots' references at the end of the leaf reference
# buffer: none left dead in the tree), `.85` = `.84` + `.82`; each its own process, alternating
# twice; `kernel-stats` of each; `stats` of the dragon with `.80` (the per-level split times);
# then, with what time is left, `.85` with the driver's BVH on the same scenes.
# Prediction: the counting pass -10 to -25% on the dragon and res2 (2.2 and 0.96 ms at `.80`) if
# the registers stay at 64 or fewer, slower where they pass 64 (7 workgroups an SM); `.82` a
# further -5 to -10%; `.84`: the dragon's tree 131.7 -> ~77 MiB, its build -0.05 to -0.1 ms
# (leaf_tris writes 43% fewer triangles).
BUDGET=${BUDGET:-430}; source .carry/common.sh
for b in 80 81 82 84 85; do ./kdtree-vk.$b kernel-stats > $R/kstats$b.txt 2>&1; done
run 30 ./kdtree-vk.80 stats $S/dragon_vrip.obj.gz --warmup 2 > $R/stats80.txt 2>&1
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne" alt_bench 45 80 82 84 85 80 82 84 85
save
p=""; for s in dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne; do p="$p $S/$s.obj.gz"; done
run 110 ./kdtree-vk.85 bench $p --no-cpu --repeat 10 --verify-size 32 --json $R/final85.json > $R/final85.md 2>&1
echo "final rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_subtree" $R/kstats80.txt $R/kstats81.txt $R/kstats82.txt $R/kstats85.txt | cut -c1-170
grep -E "phases|level " $R/stats80.txt | cut -c1-60,120-240
python3 phases.py $R
python3 rows.py F=$R/final85.json 2>/dev/null | head -40
