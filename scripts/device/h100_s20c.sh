#!/bin/bash
# Nineteenth session, fourth run (about 2.5 minutes): `kdtree-vk.34` (the subtree pass from 120k
# triangles) against `.33` (from 500k) on res2 and the bunny; what the phase timestamps cost
# (`coarse-ts`: a BOTTOM_OF_PIPE timestamp after each of a level's passes, off) on every scene;
# the subtree pass's workgroup size on the dragon and res2 (swg=32, swg=128).
BUDGET=${BUDGET:-180}; source .carry/common.sh
A=./kdtree-vk.34; O=./kdtree-vk.33
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
SM="$S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz"
C=""; for c in balanced balanced,coarse-ts balanced,swg=32 balanced,swg=128; do C="$C --config $c"; done
run 80 $A bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
run 40 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced,coarse-ts --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
run 30 $O bench $S/dragon_vrip_res2.obj.gz $S/stanford-bunny.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --json $R/old.json > $R/old.md 2>&1
echo "old rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/large.json s=$R/small.json old=$R/old.json
