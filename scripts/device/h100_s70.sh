#!/bin/bash
# h100_s70.sh (thirty-ninth session, about 250 s, BUDGET=300): the subtree counting pass's level
# tail in subgroup 0 (a level of at most a subgroup's nodes decided, scanned and written by one
# subgroup: one barrier a level fewer) and its planes' masks unrolled, `.n` (the working tree)
# against `.o` (main, 8e23471). The same trees (the digests).
# (1) `stats` with `st-clock`, the binaries alternating: the stages' cycles. (2) `stats --rebuild`
# (phase timestamps) of the teapot and suzanne: where a ranked rebuild's time goes, level by
# level. (3) `bench` of the small scenes, .o .n .o .n, each its own process; the dragon and sponza
# .o .n. (4) tests/gpu_build's subtree, workgroup-size and ranked tests and tests/cli's st-clock
# test on the H100 (subgroups of 32: every level takes the subgroup path there).
# Prepare: `SCENES="teapot suzanne CornellBox-Sphere CornellBox-Original dragon_vrip sponza_dabrovic
# stanford-bunny" scripts/device/prepare.sh h100_s70.sh n=HEAD o=8e23471`, the .mtl files into
# .carry/scenes, tests/gpu_build and tests/cli (test-hooks, CARGO_TARGET_DIR=/work/tgt-hooks)
# stripped and xz'd into .carry/tests with the test-hooks kdtree-vk as .carry/tests/kdtree-vk.
# Predictions: masks -30 to -50% of their cycles (~9k on the teapot), the decisions' and writes'
# steps together -10 to -25% (44.7k); the counting pass -4 to -8 us on the small scenes, their
# builds -1 to -2%; the dragon and sponza within 1% (or faster: fewer barriers a subtree level);
# the tests pass.
BUDGET=${BUDGET:-300}; source .carry/common.sh
run 30 ./kdtree-vk.n bench $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 \
  --json $R/warm.json > /dev/null 2>&1; echo "warm rc=$?" >> $R/bench_rc.txt
for i in 1 2; do for x in o n; do for s in teapot suzanne CornellBox-Sphere; do
  run 20 ./kdtree-vk.$x stats $S/$s.obj.gz --warmup 5 --config balanced,st-clock --json | sed "s/^{/{\"bin\":\"$x\",/" >> $R/clk.jsonl 2>> $R/clk.err
done; done; done; save
for s in teapot suzanne; do
  run 20 ./kdtree-vk.n stats $S/$s.obj.gz --warmup 10 --rebuild > $R/rebuild_$s.txt 2>&1; echo "rebuild $s rc=$?" >> $R/bench_rc.txt
done; save
for x in o n o n; do
  run 25 ./kdtree-vk.$x bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/CornellBox-Original.obj.gz \
    --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --json $R/bench_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
for x in o n; do
  run 40 ./kdtree-vk.$x bench $S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz --no-cpu --no-anchors --repeat 10 \
    --verify-size 16 --config balanced --json $R/large_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
test_bins
run 60 ./tests/gpu_build subtree workgroup_sizes ranked > $R/gpu_build.log 2>&1; echo "gpu_build rc=$?" >> $R/bench_rc.txt
run 30 ./tests/cli stage_clock > $R/cli.log 2>&1; echo "cli rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null; tail -2 $R/clk.err $R/bench.err
for f in $R/*.log; do echo "$(basename $f): $(grep -hE 'test result' $f | head -1)"; grep -hE "^test .*FAILED|panicked" -A2 $f | head -12; done
grep -hE "^build|phases|^  empty|level " $R/rebuild_teapot.txt | cut -c1-200
python3 -c "
import json, glob
for l in open('$R/clk.jsonl'):
    v = json.loads(l); c = v['subtree_clock']
    print(v['bin'], '%-12s load %5d masks %6d built %6d (%d) kept %6d fold %6d sweep %6d offer %6d dec %6d writes %6d count %.3f %s' % (v['scene'].split('/')[-1][:12], c[0], c[1], c[2], c[5], c[3], c[4], c[8], c[9], c[10], c[11], v['phases_ms']['subtree_count_ms'], v['digest']))
for f in sorted(glob.glob('$R/bench_*.json.*') + glob.glob('$R/large_*.json.*'), key=lambda p: int(p.split('.')[-1])):
    for r in json.load(open(f)):
        print(f.split('/')[-1][:7], '%-12s %.3f (%.3f-%.3f) sub %.3f sah %.4f mm %d' % (r['scene'].split('/')[-1][:12], r['build_ms_median'], r['build_ms_min'], r['build_ms_max'], r['subtree_ms'], r['sah_ratio'] or 0, r['mismatches']))
"
