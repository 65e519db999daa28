#!/bin/bash
# Twenty-fourth session: the depth cap without the empty-side bonus (`kdtree-vk.58`; pbrt's
# 8 + 1.3 log2 n ships: 34 for the dragon, 31 for res2), two levels shallower and two and four
# deeper (about 2 minutes)
BUDGET=${BUDGET:-200}; source .carry/common.sh
A=./kdtree-vk.58
C=""; for c in balanced balanced,depth=32 balanced,depth=36 balanced,depth=38 balanced; do C="$C --config $c"; done
run 90 $A bench $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/depth_dragon.json > $R/depth_dragon.md 2>&1
echo "depth dragon rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,depth=29 balanced,depth=33 balanced,depth=35 balanced; do C="$C --config $c"; done
run 60 $A bench $S/dragon_vrip_res2.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/depth_res2.json > $R/depth_res2.md 2>&1
echo "depth res2 rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py d=$R/depth_dragon.json r=$R/depth_res2.json | cut -c1-18,25-68,104-175
