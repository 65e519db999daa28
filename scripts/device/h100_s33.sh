#!/bin/bash
# Twenty-fifth session, run 7 (about 3 minutes): issue 19. `.69` (run 5's: the counting pass's
# output arrays at 512 nodes and 1536 references; its final table) against `.71` = `.69` with the
# leaf references kept as root positions, a byte each (s_out_ref 6 KiB -> 1.5 KiB of shared
# memory), and the write pass's frontier at 32 like the counting pass's (both passes choose a
# subtree's order alike), each its own process, alternating twice, with the driver's rows.
# Prediction (run 5: the larger arrays took the dragon's counting pass 1.95 -> 2.22 ms with 6 KiB
# more shared memory): the counting pass back to ~1.95 ms on the dragon (~0.86 on res2), the write
# part as `.69`'s: the dragon -0.2 to -0.3 ms, res2 -0.1.
BUDGET=${BUDGET:-300}; source .carry/common.sh
./kdtree-vk.71 kernel-stats > $R/kstats71.txt 2>&1
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny" EXTRA=--no-cpu alt_bench 60 69 71 69 71
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_subtree" $R/kstats71.txt | cut -c1-170
python3 phases.py $R
