#!/bin/bash
# Twenty-first session, second run (about 2 minutes): after h100_s22.sh found leaves of up to 8
# references faster to build and to trace on every scene, the SAH's own lever for leaf sizes: its
# intersection cost against a traversal step of 1 (`isect=2`, `isect=5`, `isect=10`; pbrt's 80
# ships), beside `leaf=8`, `leaf=16` and `leaf=8,isect=10`; the driver's rows beside the large
# scenes (the rule of issues 18 and 19).
BUDGET=${BUDGET:-170}; source .carry/common.sh
A=./kdtree-vk.37
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/stanford-bunny.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/CornellBox-Original.obj.gz"
C=""; for c in balanced balanced,leaf=8 balanced,leaf=16 balanced,isect=2 balanced,isect=5 balanced,isect=10 balanced,leaf=8,isect=10; do C="$C --config $c"; done
run 120 $A bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
run 50 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/large.json s=$R/small.json
