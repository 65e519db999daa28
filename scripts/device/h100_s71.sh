#!/bin/bash
# h100_s71.sh (thirty-ninth session, about 230 s, BUDGET=280): the bucketed sweep's bins per axis,
# `.b` the group kernel's 64 -> 128 (scripts/device/exp/sb128.patch), `.c` the mid kernel's 32 ->
# 64 (mid64.patch), against `.n` (HEAD). The same counts, so the same trees (the digests, SAH).
# (1) `bench` of the small scenes, n b c n b c, each its own process; (2) the dragon, sponza, res2
# and the bunny, n b c; (3) `stats --rebuild` of the teapot with each: the levels' split times.
# Prepare: `SCENES="teapot suzanne CornellBox-Sphere dragon_vrip sponza_dabrovic dragon_vrip_res2
# stanford-bunny" scripts/device/prepare.sh h100_s71.sh n=HEAD b=HEAD+sb128 c=HEAD+mid64`.
# Predictions: `.b` the group kernel's levels (the teapot's 2-6, 25-34 us each with timestamps)
# -10 to -30% (fewer keys a bin to compare), the teapot -2 to -4%, the dragon -1 to -3%; `.c`
# the mid kernel's levels -5 to -15%, the teapot -1 to -2%.
BUDGET=${BUDGET:-280}; source .carry/common.sh
run 30 ./kdtree-vk.n bench $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 \
  --json $R/warm.json > /dev/null 2>&1; echo "warm rc=$?" >> $R/bench_rc.txt
for x in n b c n b c; do
  run 25 ./kdtree-vk.$x bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz \
    --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --json $R/small_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
for x in n b c; do
  run 45 ./kdtree-vk.$x bench $S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/stanford-bunny.obj.gz \
    --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --json $R/large_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
for x in n b c; do
  run 20 ./kdtree-vk.$x stats $S/teapot.obj.gz --warmup 10 --rebuild > $R/rebuild_$x.txt 2>&1; echo "rebuild $x rc=$?" >> $R/bench_rc.txt
done; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null; tail -n 2 $R/bench.err
for x in n b c; do echo "$x: $(grep -h digest $R/rebuild_$x.txt | cut -c1-30) $(grep -h '^build' $R/rebuild_$x.txt)"
  grep -h "level " $R/rebuild_$x.txt | awk '{printf "%s ", $(NF-7)} END {print ""}'; done
python3 -c "
import json, glob
for f in sorted(glob.glob('$R/small_*.json.*') + glob.glob('$R/large_*.json.*'), key=lambda p: int(p.split('.')[-1])):
    for r in json.load(open(f)):
        print(f.split('/')[-1][:7], '%-12s %.3f (%.3f-%.3f) split %.3f sub %.3f sah %.2f mm %d' % (r['scene'].split('/')[-1][:12], r['build_ms_median'], r['build_ms_min'], r['build_ms_max'], r['split_ms'], r['subtree_ms'], r['sah_cost'], r['mismatches']))
"
