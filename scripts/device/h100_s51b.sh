#!/bin/bash
# h100_s51.sh (now h100_s52.sh's body) cut to what fitted the device time left after many refused starts (never run: the
# last try found too little device time to start a machine; about 150 s, BUDGET=180): the dragon
# first with the driver's rows, one `.c0` and one `.n1` process on the four small scenes, the
# knobs beside `balanced,bounds` in one `.n1` process, `stats` of the teapot with phase
# timestamps, `animate` of the teapot. Build and predictions as h100_s52.sh's.
BUDGET=${BUDGET:-180}; source .carry/common.sh
SM="$S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/CornellBox-Original.obj.gz"
run 45 ./kdtree-vk.n1 bench $S/dragon_vrip.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
  --config balanced --json $R/dragon.json > $R/dragon.log 2>&1; echo "dragon rc=$?" >> $R/bench_rc.txt; save
for b in c0 n1; do
  c=balanced; [ $b = n1 ] && c=balanced,bounds
  run 25 ./kdtree-vk.$b bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config $c \
    --config $c --json $R/alt_$b.json > $R/alt_$b.log 2>&1; echo "alt $b rc=$?" >> $R/bench_rc.txt; save
done
run 40 ./kdtree-vk.n1 bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced,bounds \
  --config balanced --config balanced,bounds,margin=1 --config balanced,bounds \
  --json $R/knobs.json > $R/knobs.log 2>&1; echo "knobs rc=$?" >> $R/bench_rc.txt; save
run 20 ./kdtree-vk.n1 stats $S/teapot.obj.gz --warmup 5 --config balanced,bounds,phase-ts > $R/stats_teapot.txt 2>&1
echo "stats rc=$?" >> $R/bench_rc.txt; save
run 20 ./kdtree-vk.n1 animate $S/teapot.obj.gz --frames 100 --json --config balanced,bounds > $R/anim_teapot.json \
  2> $R/anim_teapot.err
echo "animate rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py dragon=$R/dragon.json | cut -c1-150
python3 rows.py c0=$R/alt_c0.json n1=$R/alt_n1.json knobs=$R/knobs.json | cut -c1-76
grep -E "build  |phases|level |empty" $R/stats_teapot.txt | cut -c1-150
python3 -c "
import json; v=json.load(open('$R/anim_teapot.json')); print('animate', v['build_ms_median'], v['build_ms_worst'],
  v['continued_frames'], v['redone_frames'], v['reallocated'])"
