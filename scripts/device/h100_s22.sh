#!/bin/bash
# Twenty-first session (about 2 minutes): what the tree's shape does to build and trace times on
# the device (never measured there): leaves of up to 2, 4 or 8 references (`leaf=N`), the SAH's
# intersection cost (`isect=20`, `isect=160`) against the shipped `balanced`, the driver's rows
# beside the large scenes (the rule of issues 18 and 19); the small scenes also with the subtree
# pass for every node of at most 64 references (`subtree`) and a depth cap of 16 (`depth=16`).
BUDGET=${BUDGET:-170}; source .carry/common.sh
A=./kdtree-vk.37
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/stanford-bunny.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/CornellBox-Original.obj.gz"
C="--config balanced --config balanced,leaf=2 --config balanced,leaf=4 --config balanced,leaf=8 --config balanced,isect=20 --config balanced,isect=160"
run 110 $A bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
CS="--config balanced --config balanced,leaf=2 --config balanced,leaf=4 --config balanced,leaf=8 --config balanced,subtree --config balanced,depth=16"
run 50 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $CS --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/large.json s=$R/small.json
