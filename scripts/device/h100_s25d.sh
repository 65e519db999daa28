#!/bin/bash
# Twenty-fourth session: a stack entry one 16-byte word (`kdtree-vk.56`, `trace=f64packed` against
# the shipped f64 kernel, `trace=packed` against `trace=ff`, in one bench, the shipped row first and
# last), the large scenes then the small ones (about 3 minutes)
BUDGET=${BUDGET:-230}; source .carry/common.sh
A=./kdtree-vk.56
$A kernel-stats 2>&1 | grep -E "^trace_(leaf|ff|packed|f64_packed)" | cut -c1-60 > $R/regs.txt
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
SM="$S/suzanne.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz"
large_small pk 110 80 balanced balanced,trace=f64packed balanced,trace=ff balanced,trace=packed balanced,trace=f64packed balanced
cat $R/device.txt $R/regs.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/pk_large.json s=$R/pk_small.json | cut -c1-18,25-50,104-175
