#!/bin/bash
# Ready for the next session (not yet run; about 5 minutes): issue 19, the subtree counting pass's
# latency. `.71` = main (507447a's code) against `.72` = branch `exp/one-sweep` (e22bff1: a level
# of at most 4 candidates a thread takes its lowest cost and its lowest candidate at that cost in
# one sweep, each thread's candidates kept in registers, instead of computing them twice) and
# `.73` = e22bff1 with ST_KEEP at 8 (levels of up to 1,024 candidates), `.74` = 82dbf02, the
# branch's next commit (the workgroup prefix's trailing barrier gone: two barriers a level fewer),
# each its own process, alternating twice; `kernel-stats` of each (registers: 60 on main hold the
# counting kernel to 8 workgroups an SM). Build each as a stripped release binary into .carry
# (bin.tar.xz).
# Prediction: the counting pass -10 to -25% on the dragon and res2 (1.95-2.25 ms and 0.96 ms on
# main) if the registers stay at 64 or fewer, slower where they pass 64 (7 workgroups an SM);
# `.74` a further -5 to -10% (7 barriers a level -> 5).
BUDGET=${BUDGET:-400}; source .carry/common.sh
for b in 72 73 74; do ./kdtree-vk.$b kernel-stats > $R/kstats$b.txt 2>&1; done
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne" alt_bench 60 71 72 73 74 71 72 73 74
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_subtree" $R/kstats72.txt $R/kstats73.txt $R/kstats74.txt | cut -c1-170
python3 phases.py $R
