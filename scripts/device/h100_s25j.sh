#!/bin/bash
# Twenty-fourth session: the tuning knobs around the H100 row on the bonus-free trees
# (`kdtree-vk.58`: tiny=32, tiny=8, mwg=128, swg=64; the same trees) (about 3 minutes)
BUDGET=${BUDGET:-230}; source .carry/common.sh
A=./kdtree-vk.58
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
SM="$S/suzanne.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz"
VS=0 large_small knob 110 60 balanced balanced,tiny=32 balanced,tiny=8 balanced,mwg=128 balanced,swg=64 balanced
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/knob_large.json s=$R/knob_small.json | cut -c1-18,25-80
