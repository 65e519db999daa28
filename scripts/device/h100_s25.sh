#!/bin/bash
# Twenty-fourth session's first run (about 4 minutes): issue 18, the lanes of a warp sharing their
# rays' work (`kdtree-vk.51`, `trace=f64steal` against the shipped f64 kernel, `trace=steal`
# against the f64-free `trace=ff`, in one bench, the shipped row first and last). The bench rows
# of run 10 put every trace at about 1 us a step of its longest ray (steps + tests), whatever the
# mean: a warp waits on its longest ray alone.
BUDGET=${BUDGET:-290}; source .carry/common.sh
A=./kdtree-vk.51
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz"
C=""; for c in balanced balanced,trace=f64steal balanced,trace=ff balanced,trace=steal balanced,trace=f64steal balanced; do C="$C --config $c"; done
run 130 $A bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/steal_large.json > $R/steal_large.md 2>&1
echo "steal large rc=$?" >> $R/bench_rc.txt; save
run 60 $A bench $SM default --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/steal_small.json > $R/steal_small.md 2>&1
echo "steal small rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/steal_large.json s=$R/steal_small.json | cut -c1-18,46-58,104-165
