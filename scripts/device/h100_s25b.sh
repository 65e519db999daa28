#!/bin/bash
# trace=steal with a burst limit: .53 (8 interior steps between meetings), .54 (3), against the
# shipped f64 kernel and trace=ff in one bench each
BUDGET=${BUDGET:-230}; source .carry/common.sh
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
C=""; for c in balanced balanced,trace=f64steal balanced,trace=ff balanced,trace=steal balanced; do C="$C --config $c"; done
for b in 53 54; do
run 100 ./kdtree-vk.$b bench $L --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/st$b.json > $R/st$b.md 2>&1
echo "st$b rc=$?" >> $R/bench_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py a=$R/st53.json b=$R/st54.json | cut -c1-18,25-50,104-175
