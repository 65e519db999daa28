#!/bin/bash
# Twenty-fourth session: the tuning knobs around the H100 row on the bonus-free trees
# (`kdtree-vk.58`: tiny=32, tiny=8, mwg=128, swg=64; the same trees) (about 3 minutes)
BUDGET=${BUDGET:-230}; source .carry/common.sh
A=./kdtree-vk.58
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
SM="$S/suzanne.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz"
C=""; for c in balanced balanced,tiny=32 balanced,tiny=8 balanced,mwg=128 balanced,swg=64 balanced; do C="$C --config $c"; done
run 110 $A bench $L --no-cpu --no-anchors --repeat 10 --verify-size 0 $C --json $R/knob_large.json > $R/knob_large.md 2>&1
echo "knob large rc=$?" >> $R/bench_rc.txt; save
run 60 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 0 $C --json $R/knob_small.json > $R/knob_small.md 2>&1
echo "knob small rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/knob_large.json s=$R/knob_small.json | cut -c1-18,25-80
