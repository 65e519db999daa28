#!/bin/bash
# Twenty-fifth session, run 4 (about 4 minutes): issue 19, the subtree pass's write pass. Binaries,
# each its own process, alternating twice: `.67` = run 3's (the counting pass's frontier at 32, the
# planes' masks over 6n); `.68` = `.67` with the kept subtrees copied by build_subtree_kept.comp
# (no shared memory, 32 threads a root, 8 roots a workgroup), the write pass's heavy kernel
# dispatched only where the counting pass left a subtree to build again. Prediction (the write
# part of the subtree pass, run 3: the dragon 0.51 ms, res2 0.25, sponza 0.21, the bunny 0.03;
# its copy moves ~10 MB on the dragon, ~5 us of bandwidth): that part -60 to -80%, the dragon's
# build -0.3 to -0.4 ms, res2 -0.15, sponza -0.15, the small scenes -0.01 to -0.02.
BUDGET=${BUDGET:-330}; source .carry/common.sh
./kdtree-vk.68 kernel-stats > $R/kstats68.txt 2>&1
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne" alt_bench 75 67 68 67 68
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_subtree" $R/kstats68.txt | cut -c1-170
python3 phases.py $R
