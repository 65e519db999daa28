#!/bin/bash
# h100_s73.sh (thirty-ninth session, about 160 s, BUDGET=200): run 2's (h100_s72.sh) gains
# together, `.x` (the bucketed sweeps at 128 bins an axis in the group kernel and 64 in the mid
# kernel, a ranked emit/scatter's loads before its node scan with the other levels' as before)
# against `.n` (main, 71a51d8): the small scenes n x n x n x, each its own process; the dragon
# and sponza n x. The same trees (SAH).
# Prepare: `SCENES="teapot suzanne CornellBox-Sphere dragon_vrip sponza_dabrovic"
# scripts/device/prepare.sh h100_s73.sh x=HEAD n=71a51d8` (the working tree as `.x`).
# Predictions (run 2's changes added): the teapot -7 to -8%, suzanne -1 to -2%, the Cornell
# sphere -1 to -2%, sponza -4 to -5%, the dragon -0.5 to -1% (no regression: its levels keep
# their loads).
BUDGET=${BUDGET:-200}; source .carry/common.sh
for x in n x n x n x; do
  run 25 ./kdtree-vk.$x bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz \
    --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --json $R/small_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
for x in n x; do
  run 35 ./kdtree-vk.$x bench $S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz \
    --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --json $R/large_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
cat $R/device.txt $R/skipped.txt 2>/dev/null; tail -n 2 $R/bench.err
python3 -c "
import json, glob
for f in sorted(glob.glob('$R/small_*.json.*') + glob.glob('$R/large_*.json.*'), key=lambda p: int(p.split('.')[-1])):
    for r in json.load(open(f)):
        print(f.split('/')[-1][:7], '%-12s %.3f (%.3f-%.3f) split %.3f scat %.3f sah %.2f mm %d' % (r['scene'].split('/')[-1][:12], r['build_ms_median'], r['build_ms_min'], r['build_ms_max'], r['split_ms'], r['scatter_ms'], r['sah_cost'], r['mismatches']))
"
