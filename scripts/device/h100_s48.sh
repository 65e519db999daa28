#!/bin/bash
# The thirty-third session's fourth run (about 200 s, BUDGET=260): 2f8461e as shipped (`.n2`:
# light barriers around the levels (the counting pass's full again), direct levels up to 65536 references a level, the tiny
# split's idle workgroups leaving at once, no direct levels for a scene the subtree pass takes
# whole) against 3dbc096 (`.c0`), alternating processes on the small scenes; then `.n2` on every
# shared scene with the driver's rows (the final table), `direct=0` beside it on the small ones.
# Build: `scripts/device/prepare.sh h100_s48.sh c0=3dbc096 n2=HEAD` (all eight scenes).
# Predictions (run 3, `.n1`): the teapot 0.598-0.600 ms, suzanne 0.437-0.439, the Cornell sphere
# 0.500-0.502 and the Cornell box 0.143 with `.n1`; `.n2` a little faster on the three (the tiny
# split's idle workgroups: -0.5 to -2%) and the Cornell box back at 0.129-0.131 (no direct levels
# there); the large scenes as `.n1` (-0.5 to -2% against `.c0`).
BUDGET=${BUDGET:-260}; source .carry/common.sh
SM="$S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/CornellBox-Original.obj.gz"
i=0
for b in c0 n2 c0 n2; do
  i=$((i + 1))
  run 25 ./kdtree-vk.$b bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced \
    --json $R/alt$i.json > $R/alt$i.log 2>&1; echo "alt $b rc=$?" >> $R/bench_rc.txt; save
done
run 150 ./kdtree-vk.n2 bench $S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz \
  $S/stanford-bunny.obj.gz default $SM --no-cpu --repeat 10 --verify-size 16 --config balanced --config balanced \
  --json $R/final.json > $R/final.log 2>&1; echo "final rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py a1c0=$R/alt1.json a2n2=$R/alt2.json a3c0=$R/alt3.json a4n2=$R/alt4.json | cut -c1-76
python3 rows.py final=$R/final.json | cut -c1-150
