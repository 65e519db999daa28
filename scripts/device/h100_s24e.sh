#!/bin/bash
# Twenty-third session, fifth run (about 1 minute): the tuning knobs around the new defaults
# (light barriers on) on the large scenes, `kdtree-vk.46`, the shipped row first and last.
BUDGET=${BUDGET:-120}; source .carry/common.sh
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
C=""; for c in balanced balanced,tiny=32 balanced,mwg=128 balanced,wg=256 balanced,twg=256 balanced,swg=64 balanced; do C="$C --config $c"; done
run 100 ./kdtree-vk.46 bench $L --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/knobs_large.json > $R/knobs_large.md 2>&1
echo "knobs large rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py kl=$R/knobs_large.json | cut -c1-110
