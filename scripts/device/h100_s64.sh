#!/bin/bash
# h100_s64.sh (thirty-eighth session, about 460 s, BUDGET=540): the final code (early roots; the
# subtree pass at 256 threads a subtree in scenes of at most 131,072 triangles, 128 above).
# (1) The threshold: one process, sponza (66k: 256) against swg=128, res2 (203k: 128) against
# swg=256, the teapot, suzanne and the Cornell sphere against swg=128, and `big-subtree` (roots of
# up to 256 references, a node at a time: 10-70% slower at 128 threads in the twenty-third
# session; at 256 threads?), each config twice. (2) The final table: every shared scene
# its own process, with the CPU reference and the driver's BVH (issue 19's Musts 1, 2, 4, 5;
# issue 18's ratios). (3) animate, 100 frames of the teapot. (4) tests/gpu_build, stress, embed,
# build_kernels on the H100.
# Prepare: `scripts/device/prepare.sh h100_s64.sh n=HEAD` (SCENES: all eight, the .mtl files),
# the test binaries stripped and xz'd into .carry/tests, examples/embed into .carry/examples,
# the test-hooks kdtree-vk as .carry/tests/kdtree-vk.
# Predictions: big-subtree slower still (+5 to +30% on the small scenes: its counting over a node's
# references is quadratic); sponza -0.5 to -2% at 256, res2 within +-1.5% either way; the teapot 0.485-0.495,
# suzanne 0.33-0.34, the Cornell sphere 0.40-0.41, the dragon 4.88-4.95 (unchanged code there);
# SAH ratios as in run 4 (<= 1.0475), 0 mismatches; animate 0 frames continued; every test passes.
BUDGET=${BUDGET:-540}; source .carry/common.sh
run 130 ./kdtree-vk.n bench $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/teapot.obj.gz $S/suzanne.obj.gz \
  $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --config balanced,swg=128 \
  --config balanced,swg=256 --config balanced,big-subtree --config balanced --config balanced,swg=128 \
  --config balanced,swg=256 --config balanced,big-subtree --json $R/w.json > $R/w.md 2> $R/w.err
echo "w rc=$?" >> $R/bench_rc.txt; save
BIN=./kdtree-vk.n LIMX=7 SCENES="teapot suzanne CornellBox-Sphere CornellBox-Original stanford-bunny sponza_dabrovic \
  dragon_vrip_res2 dragon_vrip" all_scenes balanced
run 30 ./kdtree-vk.n animate $S/teapot.obj.gz --frames 100 --json --config balanced >> $R/anim.jsonl 2>> $R/anim.err
echo "anim rc=$?" >> $R/bench_rc.txt; save
(cd tests && for f in *.xz; do unxz -f $f; done && chmod +x *); unxz -f examples/embed.xz; chmod +x examples/embed
# (the test binaries' kdtree-vk path is their build's target directory: here /work/tgt-hooks)
for d in /work/main/target /work/tgt-hooks; do
  mkdir -p $d/release/examples && cp tests/kdtree-vk $d/release/kdtree-vk && cp examples/embed $d/release/examples/embed
done
for t in gpu_build stress build_kernels; do
  run 90 ./tests/$t > $R/$t.log 2>&1; echo "$t rc=$?" >> $R/bench_rc.txt; save
done
run 60 ./tests/embed --skip hundred_animated > $R/embed.log 2>&1; echo "embed rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/*.log; do echo "$(basename $f): $(grep -hE 'test result' $f | head -1)"; grep -hE "^test .*FAILED|panicked" $f | head -4; done
python3 rows.py w=$R/w.json all=$R/all.json | cut -c1-150
python3 -c "
import json
for r in json.load(open('$R/all.json')):
    print(r['scene'][:16], r['config'][:18], 'sah_ratio', r.get('sah_ratio'), 'mm', r['mismatches'], r.get('shadow_mismatches'), r.get('diffuse_mismatches'), 'clk', r.get('clock_ratio'))
for l in open('$R/anim.jsonl'):
  v = json.loads(l)
  print('anim %-12s build %7.3f (worst %7.3f) total %7.3f continued %d/%d' % (v['scene'].split('/')[-1][:12],
    v['build_ms_median'], v['build_ms_worst'], v['total_ms_median'], v['continued_frames'], v['frames']))
"
