#!/bin/bash
# Twenty-fourth session: the leaf size again without the empty-side bonus (`kdtree-vk.58`: leaves
# of up to 4, 6, 12 and 16 references against the shipped 8, other trees) on the issue-18 scenes,
# the bunny and the teapot (about 3 minutes)
BUDGET=${BUDGET:-230}; source .carry/common.sh
A=./kdtree-vk.58
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
SM="$S/teapot.obj.gz $S/stanford-bunny.obj.gz"
C=""; for c in balanced balanced,leaf=4 balanced,leaf=6 balanced,leaf=12 balanced,leaf=16 balanced; do C="$C --config $c"; done
run 130 $A bench $L --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/leaf_large.json > $R/leaf_large.md 2>&1
echo "leaf large rc=$?" >> $R/bench_rc.txt; save
run 60 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/leaf_small.json > $R/leaf_small.md 2>&1
echo "leaf small rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/leaf_large.json s=$R/leaf_small.json | cut -c1-18,25-68,104-175
