#!/bin/bash
# Twenty-first session, fourth run (about 2 minutes): the H100 row's size thresholds again now that
# nodes of at most 8 references are leaves (`kdtree-vk.38`): the subtree pass for every scene or
# none (`subtree`, `no-subtree`; shipped from 120k triangles), the tiny kernel up to 32 references
# (`tiny=32`), the counting mid kernel (`mid-count`), leaves of up to 12 (`leaf=12`, another tree);
# the driver's rows beside the large scenes (the rule of issues 18 and 19).
BUDGET=${BUDGET:-170}; source .carry/common.sh
A=./kdtree-vk.38
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/stanford-bunny.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/CornellBox-Original.obj.gz"
C=""; for c in balanced balanced,subtree balanced,no-subtree balanced,tiny=32 balanced,mid-count balanced,leaf=12; do C="$C --config $c"; done
run 120 $A bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
run 50 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/large.json s=$R/small.json
