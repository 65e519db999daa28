#!/bin/bash
# diagnostic (not committed as code): trace time against a cap on each ray's steps (kdtree-vk.52:
# trace=norefine/hwdiv/ifif/stacked replaced by the f64-free kernel with KD_MAX_STEPS 16/32/64/128)
BUDGET=${BUDGET:-200}; source .carry/common.sh
A=./kdtree-vk.52
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/stanford-bunny.obj.gz"
C=""; for c in balanced,trace=ff balanced,trace=norefine balanced,trace=hwdiv balanced,trace=ifif balanced,trace=stacked balanced,trace=ff; do C="$C --config $c"; done
run 150 $A bench $L --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/cap.json > $R/cap.md 2>&1
echo "cap rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py c=$R/cap.json | cut -c1-18,25-50,104-175
