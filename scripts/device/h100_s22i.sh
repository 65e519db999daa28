#!/bin/bash
# Twenty-first session, tenth run (about 2 minutes): the depth cap with leaves of up to 8
# (`kdtree-vk.41`; pbrt's 8 + 1.3 log2 n ships: 34 for the dragon, 29 res2, 29 sponza and the
# bunny, 21 suzanne, 22 the Cornell sphere, 24 the teapot): `depth=30, 26, 22` on the large
# scenes, `depth=18, 15` on the small ones; the driver's rows beside the large scenes.
BUDGET=${BUDGET:-170}; source .carry/common.sh
A=./kdtree-vk.41
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/stanford-bunny.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C=""; for c in balanced balanced,depth=30 balanced,depth=26 balanced,depth=22; do C="$C --config $c"; done
run 100 $A bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,depth=18 balanced,depth=15; do C="$C --config $c"; done
run 40 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/large.json s=$R/small.json
