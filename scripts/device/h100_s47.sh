#!/bin/bash
# The thirty-third session's third run (about 200 s, BUDGET=260): light barriers outside the
# levels and directly dispatched levels. `.c0` = 3dbc096 (the session's start), `.n1` = this
# session's main: barriers compute -> compute wherever no fresh indirect arguments follow (the
# passes before the levels, the subtree pass's count and scan, the header's), and, for builds
# of at most `direct_levels_max` (65536) references a level, the level passes dispatched with
# the workgroups their capacities allow, so that only the last level's barrier is
# compute -> indirect (`indirect-levels`: off; `direct=N`: the threshold).
# Build: `scripts/device/prepare.sh h100_s47.sh c0=3dbc096 n1=HEAD` (all eight scenes).
# Predictions (run 2: a compute -> indirect barrier 4.6 us, a compute -> compute one 1.5): the
# light barriers -15 to -25 us on every scene (about 8 barriers); the direct levels another
# -2 to -3 us a level on the teapot, suzanne and the Cornell scenes (15, 12, 13 levels with the
# margin) less what their idle workgroups cost (up to ~750 of 256 threads a pass on the
# teapot's mid list): the teapot 0.655 -> 0.59-0.62, the Cornell sphere 0.54 -> 0.48-0.51,
# suzanne 0.49 -> 0.43-0.46; the dragon -0.3 to -0.5%.
BUDGET=${BUDGET:-260}; source .carry/common.sh
SM6="$S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/CornellBox-Original.obj.gz $S/stanford-bunny.obj.gz $S/sponza_dabrovic.obj.gz"
i=0
for b in c0 n1 c0 n1; do
  i=$((i + 1))
  run 35 ./kdtree-vk.$b bench $SM6 --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced \
    --json $R/alt$i.json > $R/alt$i.log 2>&1; echo "alt $b rc=$?" >> $R/bench_rc.txt; save
done
run 70 ./kdtree-vk.n1 bench $SM6 $S/dragon_vrip_res2.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 \
  --config balanced --config balanced,indirect-levels --config balanced,direct=16777216 --config balanced \
  --json $R/knobs.json > $R/knobs.log 2>&1; echo "knobs rc=$?" >> $R/bench_rc.txt; save
for b in c0 n1; do
  run 40 ./kdtree-vk.$b bench $S/dragon_vrip.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
    --config balanced --json $R/dragon_$b.json > $R/dragon_$b.log 2>&1; echo "dragon $b rc=$?" >> $R/bench_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py a1c0=$R/alt1.json a2n1=$R/alt2.json a3c0=$R/alt3.json a4n1=$R/alt4.json | cut -c1-76
python3 rows.py knobs=$R/knobs.json dc0=$R/dragon_c0.json dn1=$R/dragon_n1.json | cut -c1-90
