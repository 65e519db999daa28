#!/bin/bash
# Twenty-fifth session, run 5 (about 8 minutes): issue 19. (1) `.68` (run 4's: the kept subtrees'
# copy in build_subtree_kept.comp) against `.69` = `.68` with the counting pass's output arrays
# at 512 nodes and 1536 references (256 and 512 before: the subtrees that did not fit were built
# again by the write pass, a tail of 0.2 ms on sponza's 39 and 0.4 ms on the dragon's 3; on
# lavapipe none is left on any shared scene), each its own process, alternating twice. Prediction:
# the write part of the subtree pass 0.45 -> ~0.03 ms on the dragon, 0.22 -> ~0.02 on sponza and
# res2; the counting pass unchanged (8 workgroups an SM by registers either way). (2) The final
# table: `.69` on every shared scene and the embedded one with the CPU reference and the driver.
BUDGET=${BUDGET:-540}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne" alt_bench 75 68 69 68 69
BIN=./kdtree-vk.69 LIMX=17 all_scenes balanced
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 phases.py $R
python3 rows.py a=$R/all.json | cut -c1-18,25-68,104-175
