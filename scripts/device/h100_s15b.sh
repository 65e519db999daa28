#!/bin/bash
# s15's short form (about 4 minutes, for a session's last device minutes): `.24` alone, each bench
# against its own ablations (same binary, ratios): the small scenes (shipped, twg=64, reg-sort,
# both; with the driver's BVH), then sponza and res2 (shipped, reg-sort, twg=64, trace=f64 with
# KDTREE_F64=1, and the driver's BVH), then the dragon (shipped, reg-sort, trace=f64).
BUDGET=${BUDGET:-250}; source .carry/common.sh
export KDTREE_F64=1
SM="$S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C=""; for c in balanced balanced,twg=64 balanced,reg-sort balanced,twg=64,reg-sort; do C="$C --config $c"; done
run 80 ./kdtree-vk.24 bench $SM --no-cpu --repeat 10 --verify-size 8 $C --json $R/small_24.json > $R/small_24.md 2>&1
echo "small24 rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,reg-sort balanced,twg=64 balanced,trace=f64; do C="$C --config $c"; done
run 90 ./kdtree-vk.24 bench $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz --no-cpu --repeat 15 --verify-size 8 $C \
  --json $R/large_24.json > $R/large_24.md 2>&1; echo "large24 rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,reg-sort balanced,trace=f64; do C="$C --config $c"; done
run 70 ./kdtree-vk.24 bench $S/dragon_vrip.obj.gz --no-cpu --repeat 15 --verify-size 8 $C \
  --json $R/dragon_24.json > $R/dragon_24.md 2>&1; echo "dragon24 rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py s24=$R/small_24.json l24=$R/large_24.json d24=$R/dragon_24.json
