#!/bin/bash
# h100_s60.sh (thirty-seventh session, about 250 s, BUDGET=400): data for issue 19's next step at
# the final code (f8075c4 + docs). h100_s59 put the dragon at 5.005 ms and the teapot at 0.505,
# on the bars of Must 1 and 2. (1) How their medians spread: two processes, `balanced` twice in
# each, and `balanced,margin=1` between (one margin level instead of two: an empty recorded level
# costs 21-23 us, the thirty-sixth session). (2) What margin=1 costs a deforming mesh: `animate`
# (100 frames) of the teapot and the dragon with each margin (frames continued, worst frame).
# Prepare: `scripts/device/prepare.sh h100_s60.sh n=HEAD` (SCENES="teapot suzanne
# CornellBox-Sphere dragon_vrip").
# Predictions: `balanced` the dragon 4.93-5.02, the teapot 0.49-0.51; margin=1 the teapot -20 to
# -23 us (0.47-0.49), suzanne and the sphere likewise, the dragon -0.4%; animate with margin=1:
# 0-5 of 100 frames continued on the teapot, more on the dragon, medians -1 to -4%.
BUDGET=${BUDGET:-400}; source .carry/common.sh
for i in 1 2; do
  run 70 ./kdtree-vk.n bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/dragon_vrip.obj.gz \
    --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --config balanced,margin=1 \
    --config balanced --json $R/m$i.json > $R/m$i.md 2> $R/m$i.err; echo "m$i rc=$?" >> $R/bench_rc.txt; save
done
for cf in balanced balanced,margin=1; do
  for m in teapot dragon_vrip; do
    run 40 ./kdtree-vk.n animate $S/$m.obj.gz --frames 100 --json --config $cf >> $R/anim.jsonl 2>> $R/anim.err
    echo "anim $m $cf rc=$?" >> $R/bench_rc.txt
  done
done; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py m1=$R/m1.json m2=$R/m2.json | cut -c1-110
python3 -c "
import json
for l in open('$R/anim.jsonl'):
  v = json.loads(l)
  print('anim %-12s %-18s build %7.3f (worst %7.3f) total %7.3f continued %d/%d' % (v['scene'].split('/')[-1][:12],
    v['config'], v['build_ms_median'], v['build_ms_worst'], v['total_ms_median'], v['continued_frames'], v['frames']))
" 2>&1 | head -10
