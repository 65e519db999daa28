#!/bin/bash
# Twenty-first session, thirteenth run (about a minute): compute -> compute barriers within a
# level (`kdtree-vk.42`, `light-barriers`, off) against the shipped compute -> indirect ones,
# alternating twice in one bench per scene set (run 12 put a dependent pass's floor at ~10 us).
BUDGET=${BUDGET:-100}; source .carry/common.sh
A=./kdtree-vk.42
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C=""; for c in balanced balanced,light-barriers balanced balanced,light-barriers; do C="$C --config $c"; done
run 30 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
run 60 $A bench $L --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py s=$R/small.json l=$R/large.json | cut -c1-110
