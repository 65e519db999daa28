#!/bin/bash
# Twenty-fifth session, run 6 (about 8 minutes): issue 19. (1) `.68` (run 4's: the kept subtrees'
# copy in build_subtree_kept.comp) against `.70` = `.68` where the counting pass builds a subtree
# that did not fit its shared arrays (256 nodes, 512 references) again itself, straight into its
# scratch, instead of leaving it to the write pass (run 5's `.69` made the arrays larger instead:
# the write part 0.45 -> 0.11 ms on the dragon, but its counting pass +0.26 ms with the larger
# shared memory), each its own process, alternating twice. Prediction: the write part as `.69`'s
# (the dragon ~0.11, sponza and res2 ~0.03 ms), the counting pass as `.68`'s (+0-0.02 ms for the
# few built twice): the dragon -0.3 ms, sponza -0.19, res2 -0.2. (2) The final table: `.70` on
# every shared scene and the embedded one with the CPU reference and the driver.
BUDGET=${BUDGET:-540}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne" alt_bench 75 68 70 68 70
BIN=./kdtree-vk.70 LIMX=17 all_scenes balanced
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 phases.py $R
python3 rows.py a=$R/all.json | cut -c1-18,25-68,104-175
