#!/bin/bash
# Sixteenth session's last-minutes form of h100_s17.sh (about 2.5 minutes, for a device budget
# nearly spent), in order of need: the large scenes with the driver's BVH (one-row launch):
# shipped, trace=f64 (issue 16's 3% bar, KDTREE_F64=1) and st-deep (the dragon's subtree pass
# depth-first); the driver in rows of 4096 on the dragon (issue 18's driver rule); the small
# scenes with the subtree pass in both orders. One line a row last.
BUDGET=${BUDGET:-150}; source .carry/common.sh
export KDTREE_F64=1
B=./kdtree-vk.27
run 10 $B bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 2 --verify-size 0 > /dev/null 2>&1
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
run 75 $B bench $L --no-cpu --repeat 5 --warmup 1 --verify-size 8 --config balanced --config balanced,trace=f64 \
  --config balanced,st-deep --json $R/large.json > $R/large.md 2>&1; echo "large rc=$?" >> $R/bench_rc.txt; save
run 25 env KDTREE_RT_LAUNCH_WIDTH=4096 $B bench $S/dragon_vrip.obj.gz --no-cpu --repeat 5 --warmup 1 --verify-size 0 \
  --config balanced --json $R/rows4096.json > /dev/null 2>&1; echo "rows4096 rc=$?" >> $R/bench_rc.txt; save
run 35 $B bench $S/suzanne.obj.gz $S/teapot.obj.gz --no-cpu --no-anchors --repeat 5 --warmup 1 --verify-size 8 \
  --config balanced --config balanced,subtree --config balanced,subtree,st-deep --json $R/small.json > /dev/null 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/large.json r4096=$R/rows4096.json s=$R/small.json
