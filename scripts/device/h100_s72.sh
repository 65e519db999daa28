#!/bin/bash
# h100_s72.sh (thirty-ninth session, about 300 s, BUDGET=300): four binaries. Against `.n`
# (HEAD): `.b` the group kernel's bucketed sweep at 128
# bins an axis (exp/sb128.patch, 64 on main), `.c` the mid kernel's at 64 (exp/mid64.patch, 32),
# `.p` a ranked level's emit/scatter issuing its node's or reference's loads (the record, the
# triangle's bounds, the ranks) and the state's counters before its node scan instead of after
# it (exp/preload.patch). The same trees (the digests, SAH). (1) `bench` of the small scenes,
# n b c p twice, each its own process; (2) `stats --rebuild` of the teapot with each: the
# levels' split and scatter times; (3) the dragon and sponza, n b c p.
# Prepare: `SCENES="teapot suzanne CornellBox-Sphere dragon_vrip sponza_dabrovic dragon_vrip_res2
# stanford-bunny" scripts/device/prepare.sh h100_s72.sh n=HEAD b=HEAD+sb128 c=HEAD+mid64
# p=HEAD+preload`.
# Predictions: `.b` the group kernel's levels (the teapot's 2-6, 25-34 us each with timestamps)
# -10 to -30%, the teapot -2 to -4%, the dragon -1 to -3%; `.c` the mid kernel's levels -5 to
# -15%, the teapot -1 to -2%; `.p` each ranked level's scatter -1 to -1.5 us (one or two round
# trips to memory hidden behind the node scan's), the teapot -2 to -3%, the large scenes
# unchanged (no ranked level).
BUDGET=${BUDGET:-300}; source .carry/common.sh
run 30 ./kdtree-vk.n bench $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 8 \
  --json $R/warm.json > /dev/null 2>&1; echo "warm rc=$?" >> $R/bench_rc.txt
for x in n b c p n b c p; do
  run 25 ./kdtree-vk.$x bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz \
    --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --json $R/small_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
for x in n b c p; do
  run 20 ./kdtree-vk.$x stats $S/teapot.obj.gz --warmup 10 --rebuild > $R/rebuild_$x.txt 2>&1; echo "rebuild $x rc=$?" >> $R/bench_rc.txt
done; save
for x in n b c p; do
  run 35 ./kdtree-vk.$x bench $S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz \
    --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --json $R/large_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null; tail -n 2 $R/bench.err
for x in n b c p; do echo "$x: $(grep -h digest $R/rebuild_$x.txt | cut -c1-30) $(grep -h '^build' $R/rebuild_$x.txt)"
  grep -h "level " $R/rebuild_$x.txt | awk '{printf "%s/%s ", $(NF-7), $(NF-1)} END {print ""}'; done
python3 -c "
import json, glob
for f in sorted(glob.glob('$R/small_*.json.*') + glob.glob('$R/large_*.json.*'), key=lambda p: int(p.split('.')[-1])):
    for r in json.load(open(f)):
        print(f.split('/')[-1][:7], '%-12s %.3f (%.3f-%.3f) split %.3f sub %.3f sah %.2f mm %d' % (r['scene'].split('/')[-1][:12], r['build_ms_median'], r['build_ms_min'], r['build_ms_max'], r['split_ms'], r['subtree_ms'], r['sah_cost'], r['mismatches']))
"
