#!/bin/bash
# Seventeenth session, minimal form (about 1.5 minutes): issue 16's 3% bar alone: `kdtree-vk.28`
# shipped against trace=f64 (the f64 arithmetic of before issue 16, KDTREE_F64=1) on the dragon,
# sponza and res2, the same rays, one bench; then, with what is left, the small scenes shipped
# against one-pass-refs and node-scan-after.
BUDGET=${BUDGET:-100}; source .carry/common.sh  # BUDGET: seconds of work, in order of need
export KDTREE_F64=1
B=${B:-./kdtree-vk.31}
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
run 80 $B bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced,trace=f64 --config balanced,trace=popload \
  --json $R/f64.json > $R/f64.md 2>&1
echo "f64 rc=$?" >> $R/bench_rc.txt; save
SM="$S/suzanne.obj.gz $S/teapot.obj.gz"
run 40 $B bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced,one-pass-refs \
  --config balanced,node-scan-after --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py f64=$R/f64.json s=$R/small.json
