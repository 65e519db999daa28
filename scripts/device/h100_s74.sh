#!/bin/bash
# h100_s74.sh (for the fortieth session, about 420 s, BUDGET=480): what the thirty-ninth session
# shipped without an H100 run, and the next steps beside it. `.m` fdca726 (main: the bucketed
# sweeps at 128 bins an axis in the group kernel, 64 in the mid kernel; each measured alone on the
# H200 in h100_s72.sh), `.n` 71a51d8 (before them), `.p` 14037df (branch exp/emit-preload: a
# ranked emit/scatter's loads before its node scan, the other levels' as before), `.g` main +
# exp/sb256.patch (256 bins in the group kernel: 38 KiB of shared memory, more than lavapipe
# allows: a GPU measurement only), `.q` main + exp/mid128.patch (128 in the mid kernel): the small
# scenes and sponza n m p g q twice, the dragon n m p g q, each its own process. Then
# h100_s75.sh (the table, the tests) with whichever ships.
# Prepare: `SCENES="teapot suzanne CornellBox-Sphere sponza_dabrovic dragon_vrip"
# scripts/device/prepare.sh h100_s74.sh m=fdca726 n=71a51d8 p=14037df g=fdca726+sb256
# q=fdca726+mid128`.
# Predictions (the H200's gains of h100_s72.sh added): `.m` the teapot -6 to -8% against `.n`
# (0.497 -> 0.46-0.47 ms), sponza -4 to -5%, the dragon -0.5 to -1%, suzanne and the Cornell
# sphere -0.5 to -1%; `.p` a further -1% on the small scenes and the dragon within 0.5% of `.m`
# (its levels' loads as before); `.g` and `.q` within 1% of `.m` (fewer keys a bin against twice
# the bins' own work); the same SAH everywhere.
BUDGET=${BUDGET:-480}; source .carry/common.sh
run 30 ./kdtree-vk.m bench $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 8 \
  --json $R/warm.json > /dev/null 2>&1; echo "warm rc=$?" >> $R/bench_rc.txt
for x in n m p g q n m p g q; do
  run 30 ./kdtree-vk.$x bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/sponza_dabrovic.obj.gz \
    --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --json $R/small_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
for x in n m p g q; do
  run 30 ./kdtree-vk.$x bench $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 16 \
    --config balanced --json $R/large_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null; tail -n 2 $R/bench.err
python3 -c "
import json, glob
for f in sorted(glob.glob('$R/small_*.json.*') + glob.glob('$R/large_*.json.*'), key=lambda p: int(p.split('.')[-1])):
    for r in json.load(open(f)):
        print(f.split('/')[-1][:7], '%-12s %.3f (%.3f-%.3f) split %.3f scat %.3f sah %.2f mm %d' % (r['scene'].split('/')[-1][:12], r['build_ms_median'], r['build_ms_min'], r['build_ms_max'], r['split_ms'], r['scatter_ms'], r['sah_cost'], r['mismatches']))
"
