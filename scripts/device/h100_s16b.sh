#!/bin/bash
# s16's short form (about 4 minutes, for a session's last device minutes): `.25` against its own
# ablations, each bench with the driver's BVH: the small scenes (shipped, twg=512, mid-count,
# reg-sort), the driver launched in rows of 4096 (KDTREE_RT_LAUNCH_WIDTH=4096) on sponza and the
# dragon, then sponza and the dragon (shipped, twg=512, mid-count, trace=f64 with KDTREE_F64=1),
# then `.old` (dda0808) on them.
BUDGET=${BUDGET:-230}; source .carry/common.sh
export KDTREE_F64=1
B=./kdtree-vk.25
run 10 $B bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 0 > /dev/null 2>&1
SM="$S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C=""; for c in balanced balanced,twg=512 balanced,mid-count balanced,reg-sort; do C="$C --config $c"; done
run 60 $B bench $SM --no-cpu --repeat 10 --verify-size 8 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz"
run 35 env KDTREE_RT_LAUNCH_WIDTH=4096 $B bench $L --no-cpu --repeat 5 --verify-size 8 --config balanced --json $R/rows4096.json > $R/rows4096.md 2>&1
echo "rows4096 rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,twg=512 balanced,mid-count balanced,trace=f64; do C="$C --config $c"; done
run 90 $B bench $L --no-cpu --repeat 10 --verify-size 8 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
run 35 ./kdtree-vk.old bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 --json $R/large_old.json > /dev/null 2>&1; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py s=$R/small.json r4096=$R/rows4096.json l=$R/large.json old=$R/large_old.json
