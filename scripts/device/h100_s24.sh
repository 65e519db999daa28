#!/bin/bash
# Twenty-third session's run (about 3 minutes): issue 19, the batched subtree pass for roots of up
# to 256 references (`big-subtree`, `kdtree-vk.44`) against the shipped 64 (light barriers now on
# in both), alternating twice, the small scenes with the driver's BVH (the 3x and 0.5 ms bars),
# the large ones without; then (KNOBS=1, the default) the tuning knobs around the new defaults
# on the small scenes. A: the binary (h100_s24b.sh runs `.45` without the knobs).
BUDGET=${BUDGET:-280}; source .carry/common.sh
A=${A:-./kdtree-vk.44}
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
SM="$S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz"
C=""; for c in balanced balanced,big-subtree balanced balanced,big-subtree; do C="$C --config $c"; done
run 70 $A bench $SM --no-cpu --repeat 10 --verify-size 16 $C --json $R/big_small.json > $R/big_small.md 2>&1
echo "big small rc=$?" >> $R/bench_rc.txt; save
run 60 $A bench $L --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/big_large.json > $R/big_large.md 2>&1
echo "big large rc=$?" >> $R/bench_rc.txt; save
if [ "${KNOBS:-1}" = 1 ]; then
C=""; for c in balanced,big-subtree balanced,big-subtree,swg=64 balanced,big-subtree,mid=128 balanced,big-subtree,tiny=32 balanced,big-subtree,twg=256 balanced,big-subtree; do C="$C --config $c"; done
run 50 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/knobs.json > $R/knobs.md 2>&1
echo "knobs rc=$?" >> $R/bench_rc.txt; save
fi
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py bs=$R/big_small.json bl=$R/big_large.json | cut -c1-110
[ "${KNOBS:-1}" = 1 ] && python3 rows.py kn=$R/knobs.json | cut -c1-110
