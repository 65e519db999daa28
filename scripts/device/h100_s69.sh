#!/bin/bash
# h100_s69.sh (thirty-eighth session, about 90 s, BUDGET=120): branch exp/sweep-bsearch (bc1c40f)
# against main (38adc74): the subtree sweep finding a candidate's frontier node by bisection
# instead of a linear walk over the frontier's prefixes (one dependent shared load a node). The
# same trees (the digests). (1) `stats` with `st-clock`, the binaries alternating, the teapot and
# suzanne: the sweep step's cycles. (2) `bench` of the small scenes, .o .b .o .b, each its own
# process.
# Prepare: `scripts/device/prepare.sh h100_s69.sh o=38adc74 b=HEAD` (on the branch; SCENES="teapot
# suzanne CornellBox-Sphere CornellBox-Original").
# Predictions: the sweep step -10 to -30% of its cycles (33.6k on the teapot, H200), the counting
# pass -2 to -6 us, the builds -0.5 to -1%; the same digests.
BUDGET=${BUDGET:-120}; source .carry/common.sh
for i in 1 2; do for x in o b; do for s in teapot suzanne CornellBox-Sphere; do
  run 20 ./kdtree-vk.$x stats $S/$s.obj.gz --warmup 5 --config balanced,st-clock --json | sed "s/^{/{\"bin\":\"$x\",/" >> $R/clk.jsonl 2>> $R/clk.err
done; done; done; save
for x in o b o b; do
  run 25 ./kdtree-vk.$x bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors \
    --repeat 10 --verify-size 16 --config balanced --json $R/bench_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
cat $R/device.txt $R/skipped.txt 2>/dev/null; tail -2 $R/clk.err $R/bench.err
python3 -c "
import json, glob
for l in open('$R/clk.jsonl'):
    v = json.loads(l); c = v['subtree_clock']
    print(v['bin'], '%-12s built %6d sweep %6d offer %6d dec %6d writes %6d count %.3f %s' % (v['scene'].split('/')[-1][:12], c[2], c[8], c[9], c[10], c[11], v['phases_ms']['subtree_count_ms'], v['digest']))
for f in sorted(glob.glob('$R/bench_*.json.*'), key=lambda p: int(p.split('.')[-1])):
    for r in json.load(open(f)):
        print(f.split('/')[-1][6:7], '%-12s %.3f (%.3f-%.3f) sub %.3f mm %d' % (r['scene'].split('/')[-1][:12], r['build_ms_median'], r['build_ms_min'], r['build_ms_max'], r['subtree_ms'], r['mismatches']))
"
