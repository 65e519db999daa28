#!/bin/bash
# Twenty-first session, seventh run (about 2.5 minutes): with the subtree pass for every scene the
# levels split only nodes of more than 64 references (the mid kernel 65-256, the group kernel
# above): the H100 row's workgroup sizes and the mid kernel's range again (`kdtree-vk.39`):
# `mwg=64`, `mwg=256`, `wg=256`, `mid=128`, `swg=64`; the driver's rows beside the large scenes.
BUDGET=${BUDGET:-170}; source .carry/common.sh
A=./kdtree-vk.39
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/stanford-bunny.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C=""; for c in balanced balanced,mwg=64 balanced,mwg=256 balanced,wg=256 balanced,mid=128 balanced,swg=64; do C="$C --config $c"; done
run 110 $A bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
run 50 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/large.json s=$R/small.json | cut -c1-100
