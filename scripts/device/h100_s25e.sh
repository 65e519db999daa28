#!/bin/bash
# Twenty-fourth session: the SAH's empty-side bonus (`kdtree-vk.57`, `bonus=0, 0.2, 0.8` and
# `no-empty-cut` against pbrt's 0.5, other trees: build and trace) on the issue-18 scenes, the
# bunny and the teapot (about 3 minutes)
BUDGET=${BUDGET:-230}; source .carry/common.sh
A=./kdtree-vk.57
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
SM="$S/teapot.obj.gz $S/stanford-bunny.obj.gz"
large_small bonus 130 60 balanced balanced,bonus=0 balanced,bonus=0.2 balanced,bonus=0.8 balanced,no-empty-cut balanced
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/bonus_large.json s=$R/bonus_small.json | cut -c1-18,25-68,104-175
