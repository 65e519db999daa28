#!/bin/bash
# h100_s52b.sh: h100_s52.sh cut to about 330 s (BUDGET=330) for the device time left after the
# thirty-fifth session's refused starts, most wanted first: the dragon with the driver's rows,
# the knobs process (`balanced,bounds` against `balanced`, `margin=0`, `margin=1`), the trace
# ablations (`f64smem`, `f64smem8`, `f64smem20`, `f64boxes`, `culled`) on the dragon, res2 and
# sponza, the trace kernels' registers, one `.c0` / `.n1` pair on the small scenes, and `stats`
# of the teapot. Build and predictions as h100_s52.sh's.
BUDGET=${BUDGET:-330}; source .carry/common.sh
SM="$S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/CornellBox-Original.obj.gz"
run 50 ./kdtree-vk.n1 bench $S/dragon_vrip.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
  --config balanced --json $R/dragon.json > $R/dragon.log 2>&1; echo "dragon rc=$?" >> $R/bench_rc.txt; save
run 40 ./kdtree-vk.n1 bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced,bounds \
  --config balanced --config balanced,bounds,margin=0 --config balanced,bounds,margin=1 --config balanced,bounds \
  --json $R/knobs.json > $R/knobs.log 2>&1; echo "knobs rc=$?" >> $R/bench_rc.txt; save
run 140 ./kdtree-vk.n1 bench $S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz --no-cpu \
  --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced,trace=f64smem \
  --config balanced,trace=f64smem8 --config balanced,trace=f64smem20 --config balanced,trace=f64boxes \
  --config balanced,trace=culled --config balanced \
  --json $R/smem.json > $R/smem.log 2>&1; echo "smem rc=$?" >> $R/bench_rc.txt; save
run 20 ./kdtree-vk.n1 kernel-stats 2>&1 | grep -E "^trace_(leaf|ff|f64|smem|boxes)" | cut -c1-90 \
  > $R/regs.txt
i=0
for b in c0 n1; do
  i=$((i + 1)); c=balanced; [ $b = n1 ] && c=balanced,bounds
  run 25 ./kdtree-vk.$b bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config $c \
    --config $c --json $R/alt$i.json > $R/alt$i.log 2>&1; echo "alt $b $c rc=$?" >> $R/bench_rc.txt; save
done
run 20 ./kdtree-vk.n1 stats $S/teapot.obj.gz --warmup 5 --config balanced,bounds,phase-ts > $R/stats_teapot.txt 2>&1
echo "stats rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py dragon=$R/dragon.json | cut -c1-150
python3 rows.py smem=$R/smem.json | cut -c1-210
cat $R/regs.txt
python3 rows.py knobs=$R/knobs.json a1c0=$R/alt1.json a2n1=$R/alt2.json | cut -c1-76
grep -E "build  |phases|level |empty" $R/stats_teapot.txt | cut -c1-150
