#!/bin/bash
# Twenty-fourth session: the leaf size again without the empty-side bonus (`kdtree-vk.58`: leaves
# of up to 4, 6, 12 and 16 references against the shipped 8, other trees) on the issue-18 scenes,
# the bunny and the teapot (about 3 minutes)
BUDGET=${BUDGET:-230}; source .carry/common.sh
A=./kdtree-vk.58
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
SM="$S/teapot.obj.gz $S/stanford-bunny.obj.gz"
large_small leaf 130 60 balanced balanced,leaf=4 balanced,leaf=6 balanced,leaf=12 balanced,leaf=16 balanced
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/leaf_large.json s=$R/leaf_small.json | cut -c1-18,25-68,104-175
