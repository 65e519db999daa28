#!/bin/bash
# The thirty-third session's sixth run (about 90 s, BUDGET=120): the last code (`.n3` = b470fa2)
# for the next session: the teapot's per-level phase times (`stats`, phase timestamps); the
# knobs beside `balanced` in one process (`no-fold`, `indirect-levels`, `margin=0`, `margin=1`)
# on the three small scenes over 0.4 ms; and the disturbed first series: two `bench` processes
# of the teapot one after the other, then one with KDTREE_PREWARM_MB=2048 (device memory
# written before the first scene).
# Build: `scripts/device/prepare.sh h100_s50.sh n3=HEAD` (SCENES: teapot suzanne CornellBox-Sphere).
# Predictions: `no-fold` +11-14 us, `indirect-levels` +40-50 us (run 3), `margin=0` -10 to -20
# us, `margin=1` half that; the first series of the second and third processes slow (1.0-1.1 ms
# against 0.59) unless the prewarm is what they lack.
BUDGET=${BUDGET:-120}; source .carry/common.sh
run 20 ./kdtree-vk.n3 stats $S/teapot.obj.gz --warmup 5 --config balanced,phase-ts > $R/stats_teapot.txt 2>&1
echo "stats rc=$?" >> $R/bench_rc.txt; save
run 40 ./kdtree-vk.n3 bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors \
  --repeat 10 --verify-size 8 --config balanced --config balanced,no-fold --config balanced,indirect-levels \
  --config balanced,margin=0 --config balanced,margin=1 --config balanced --json $R/knobs.json > $R/knobs.log 2>&1
echo "knobs rc=$?" >> $R/bench_rc.txt; save
for i in 1 2; do
  run 15 ./kdtree-vk.n3 bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced \
    --config balanced --json $R/first$i.json > /dev/null 2>&1; echo "first$i rc=$?" >> $R/bench_rc.txt
done
KDTREE_PREWARM_MB=2048 run 15 ./kdtree-vk.n3 bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 \
  --config balanced --config balanced --json $R/first3.json > /dev/null 2>&1; echo "first3 rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "phases|level |empty" $R/stats_teapot.txt | cut -c1-150
python3 rows.py knobs=$R/knobs.json f1=$R/first1.json f2=$R/first2.json f3prewarm=$R/first3.json | cut -c1-80
