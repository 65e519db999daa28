#!/bin/bash
# trace=steal with fewer registers (.55: the task's words packed, the own ray read again at the end)
BUDGET=${BUDGET:-200}; source .carry/common.sh
./kdtree-vk.55 kernel-stats 2>&1 | grep -E "^trace_(leaf|ff|steal|f64_steal)" | cut -c1-60 > $R/regs.txt
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
C=""; for c in balanced balanced,trace=f64steal balanced,trace=ff balanced,trace=steal balanced; do C="$C --config $c"; done
run 100 ./kdtree-vk.55 bench $L --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/st55.json > $R/st55.md 2>&1
echo "st55 rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/regs.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py a=$R/st55.json | cut -c1-18,25-50,104-175
