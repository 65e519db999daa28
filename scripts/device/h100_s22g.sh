#!/bin/bash
# Twenty-first session, eighth run (about 2.5 minutes): a leaf's next triangle loaded before the
# current one is tested (`kdtree-vk.41`: `trace=f64prefetch` against the shipped f64 kernel,
# `trace=prefetch` against the f64-free `trace=ff`): the longest rays' serial chains of loads are
# what the shadow and diffuse traces wait on; the driver's rows beside the large scenes.
BUDGET=${BUDGET:-170}; source .carry/common.sh
A=./kdtree-vk.41
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/stanford-bunny.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C=""; for c in balanced balanced,trace=f64prefetch balanced,trace=ff balanced,trace=prefetch balanced,trace=f64prefetch; do C="$C --config $c"; done
run 110 $A bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
run 50 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/large.json s=$R/small.json | cut -c1-58,96-160
