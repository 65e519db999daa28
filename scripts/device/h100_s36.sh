#!/bin/bash
# Ready for the next session (not yet run; about 7 minutes): issue 19, the subtree counting pass's
# barriers and the split phase's per-level profile. `.86` = main (7ce695b's code) against `.87` =
# main with `exp/subgroup-prefix.patch` (a level's frontier of at most a subgroup's nodes takes
# both of its prefixes as subgroup scans: on the H100, whose subgroups are 32 and whose frontiers
# are at most 32 nodes, every level, 6 barriers a level -> 4) and `.88` = `.87` with ST_KEEP 8
# (levels of up to 1,024 candidates swept once), `.89` = main with `exp/mailbox.patch` (issue 18: each ray
# skips a triangle it tested among its last 4, the same hits), each its own process, alternating;
# `kernel-stats` of each; `stats` of the dragon with `.86` (the per-level split times, for the
# split phase's lever).
# Build each as a stripped release binary into .carry (bin.tar.xz).
# Prediction: `.87` the counting pass -3 to -8% on the dragon (1.89 ms at `.86`) if the registers
# stay at 64 or fewer; `.88` -0 to -5% more on sponza (whose counting pass the one sweep moved
# least, -2%), level elsewhere; `.89` shadow and diffuse rays -5 to -20% where a ray meets the
# same triangle in several leaves (the trees hold 1.7-3.4 leaf references a triangle), primary
# -0 to -10%, or slower if the compares' registers cost occupancy (trace kernel 48-56 now).
BUDGET=${BUDGET:-420}; source .carry/common.sh
for b in 86 87 88 89; do ./kdtree-vk.$b kernel-stats > $R/kstats$b.txt 2>&1; done
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne" alt_bench 40 86 87 88 89 86 87 88 89
run 40 ./kdtree-vk.86 stats $S/dragon_vrip.obj.gz --warmup 2 > $R/stats86.txt 2>&1
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_subtree|^trace" $R/kstats86.txt $R/kstats87.txt $R/kstats88.txt $R/kstats89.txt | cut -c1-170
grep -E "phases|level " $R/stats86.txt | cut -c1-60,120-240
python3 phases.py $R
