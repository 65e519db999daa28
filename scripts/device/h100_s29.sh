#!/bin/bash
# Twenty-fifth session, run 3 (about 5 minutes): issue 19, the subtree pass's counting pass with
# less shared memory. Binaries, each its own process, alternating twice: `.60` = main with the
# subtree pass's own timestamps; `.66` = the counting pass's frontier 32 nodes (the write pass's
# 128; buffer 1 kept at the deep order's 64-entry stack): about 7 KiB less shared memory a
# workgroup; `.67` = `.66` with the candidate planes' masks computed over the root's 6n planes (not
# 6 BUILD_SUBTREE_MAX, of which the threads past 6n idled). `kernel-stats` of `.66` and `.67` (the
# build kernels' registers and shared memory). Prediction (run 2: `.63`'s frontier of 32 in both
# passes took the dragon's counting pass 2.44 -> 2.00 ms, but the write pass's rebuilds of the
# largest subtrees went deep, +0.28 ms): `.66` the counting pass -15 to -20%, the write pass as
# `.60`'s, the dragon's build -0.3 to -0.5 ms; `.67` a further -3 to -5% of the counting pass.
BUDGET=${BUDGET:-420}; source .carry/common.sh
./kdtree-vk.66 kernel-stats > $R/kstats66.txt 2>&1
./kdtree-vk.67 kernel-stats > $R/kstats67.txt 2>&1
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne" XCFG_67=balanced,swg=64 alt_bench 75 60 66 67 60 66 67
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_subtree" $R/kstats66.txt $R/kstats67.txt | cut -c1-170
python3 phases.py $R
