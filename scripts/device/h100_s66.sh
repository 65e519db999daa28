#!/bin/bash
# h100_s66.sh (thirty-eighth session, about 60 s, BUDGET=150): where the subtree counting pass's
# 46-68 us go on the small scenes (the 34-triangle Cornell box's one root takes 46 us): `stats`
# with `st-clock` (70119ee: the SM's cycle counter at each stage of each counting workgroup, the
# most over them), fresh builds after 10 warm-ups, each small scene at its default (256 threads a
# subtree) and at swg=128, sponza at its default (128). On lavapipe the deepest subtree of every
# small scene has 12-13 frontier levels (the Cornell box's 34 triangles too).
# Prepare: `scripts/device/prepare.sh h100_s66.sh n=HEAD` (SCENES="teapot suzanne
# CornellBox-Sphere CornellBox-Original sponza_dabrovic", the .mtl files).
# Predictions: the build stage (the frontier levels) 70-85% of the counting workgroup's cycles,
# ~2.5-4 us a frontier level at 1.98 GHz; the root's load and masks 3-6 us; the keep and the fold
# 2-5 us each.
BUDGET=${BUDGET:-150}; source .carry/common.sh
export KDTREE_SHADER_CLOCK=1
for s in CornellBox-Original teapot suzanne CornellBox-Sphere; do
  for c in balanced,st-clock balanced,st-clock,swg=128; do
    run 30 ./kdtree-vk.n stats $S/$s.obj.gz --warmup 10 --config $c --json >> $R/clk.jsonl 2>> $R/clk.err
    echo "$s $c rc=$?" >> $R/bench_rc.txt
  done
done
run 40 ./kdtree-vk.n stats $S/sponza_dabrovic.obj.gz --warmup 10 --config balanced,st-clock --json >> $R/clk.jsonl 2>> $R/clk.err
echo "sponza rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null; tail -3 $R/clk.err
python3 -c "
import json
for l in open('$R/clk.jsonl'):
    v = json.loads(l); c = v['subtree_clock']; p = v['phases_ms']
    print('%-14s %-4s build %.3f count %.3f | n %4d root %6d masks %6d built %7d (%2d lv) kept %7d fold %7d (build %7d) %s' % (v['scene'].split('/')[-1][:14],
      '-', v['build_ms'], p['subtree_count_ms'], c[6], c[0], c[1], c[2], c[5], c[3], c[4], c[7], v['digest']))
"
