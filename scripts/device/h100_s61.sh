#!/bin/bash
# h100_s61.sh (thirty-seventh session, about 80 s, BUDGET=200): where the teapot's 0.50 ms goes at
# the final code, for issue 19's next step: `stats` per level with phase timestamps (a fresh
# build after 20 warm-ups; a `bench` of the Cornell sphere first so that the GPU is at its clocks)
# of the teapot and suzanne, and the dragon's after 10.
# Prepare: as h100_s60.sh (its .carry). Prediction: every level with nodes 25-40 us (split
# 10-30, emit/scatter 10-14), an empty level ~14 us with phase timestamps.
BUDGET=${BUDGET:-200}; source .carry/common.sh
run 40 ./kdtree-vk.n bench $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 \
  --json $R/warm.json > /dev/null 2>&1; echo "warm rc=$?" >> $R/bench_rc.txt
for m in teapot suzanne; do
  run 30 ./kdtree-vk.n stats $S/$m.obj.gz --warmup 20 --config balanced,phase-ts > $R/stats_$m.txt 2>&1
  echo "stats $m rc=$?" >> $R/bench_rc.txt
done
run 40 ./kdtree-vk.n stats $S/dragon_vrip.obj.gz --warmup 10 --config balanced,phase-ts > $R/stats_dragon.txt 2>&1
echo "stats dragon rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/bench_rc.txt
cat $R/stats_teapot.txt $R/stats_suzanne.txt | grep -v "^scene\|^device\|digest" | cut -c1-170
grep -E "build|phases|levels|empty" $R/stats_dragon.txt | cut -c1-170
