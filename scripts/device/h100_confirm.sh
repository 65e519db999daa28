#!/bin/bash
# Short device run (about a minute): the defaults as shipped, no knobs - the dragon with the CPU
# reference and the driver's BVH, then sponza and res2 - to confirm a defaults commit on the H100.
BUDGET=${BUDGET:-120}; source .carry/common.sh
run 70 ./kdtree-vk bench $S/dragon_vrip.obj.gz --repeat 10 --json $R/confirm_dragon.json > $R/confirm_dragon.md 2>&1; save
run 30 ./kdtree-vk bench $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 0 --json $R/confirm_small.json > $R/confirm_small.md 2>&1; save
cat $R/device.txt $R/skipped.txt 2>/dev/null
grep -h "^| [a-z]" $R/confirm_dragon.md $R/confirm_small.md | grep -v "^| scene" | cut -c1-250
