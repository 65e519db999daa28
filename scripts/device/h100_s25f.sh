#!/bin/bash
# Twenty-fourth session: around bonus=0 (`kdtree-vk.57`): `bonus=0.05`, and with bonus=0 the
# intersection cost at 40 and 160 (pbrt's 80), on every shared scene but the Cornell box (about 4
# minutes)
BUDGET=${BUDGET:-260}; source .carry/common.sh
A=./kdtree-vk.57
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz"
large_small b2 130 80 balanced balanced,bonus=0 balanced,bonus=0.05 balanced,bonus=0,isect=40 balanced,bonus=0,isect=160 balanced,bonus=0
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/b2_large.json s=$R/b2_small.json | cut -c1-18,25-68,104-175
