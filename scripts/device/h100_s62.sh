#!/bin/bash
# h100_s62.sh (thirty-eighth session, about 420 s, BUDGET=540): early roots (Tuning::early_roots):
# a ranked level's emit puts its children that are subtree roots on the subtree list at once, so
# the last level (every scene's holds subtree roots alone) is not run; the same tree.
# (1) Two processes, each `balanced`, `balanced,late-roots` (the level as before), `balanced`:
# the small scenes and the dragon. (2) tests/gpu_build, stress, build_kernels and embed on the
# H100 (subgroups of 32). (3) `animate` 100 frames of the teapot and the dragon (continued frames).
# Prepare: `scripts/device/prepare.sh h100_s62.sh n=HEAD` (SCENES="teapot suzanne CornellBox-Sphere
# CornellBox-Original dragon_vrip stanford-bunny", the .mtl files), then the test binaries
# stripped and xz'd into .carry/tests, examples/embed into .carry/examples, the test-hooks
# kdtree-vk as .carry/tests/kdtree-vk.
# Predictions: the teapot -20 to -25 us (0.50 -> 0.48), suzanne and the Cornell sphere -5 to -7%
# (their last levels are roots alone and ranked: one level of ~15-25 us less), CornellBox-Original
# (one level, none ranked) and the dragon (no ranked level) unchanged; the same SAH; every test
# passes but the validation-layer ones; animate: no more continued frames than before (0).
BUDGET=${BUDGET:-540}; source .carry/common.sh
for i in 1 2; do
  run 80 ./kdtree-vk.n bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz \
    $S/CornellBox-Original.obj.gz $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 16 \
    --config balanced --config balanced,late-roots --config balanced --json $R/m$i.json > $R/m$i.md 2> $R/m$i.err
  echo "m$i rc=$?" >> $R/bench_rc.txt; save
done
(cd tests && for f in *.xz; do unxz -f $f; done && chmod +x *); unxz -f examples/embed.xz; chmod +x examples/embed
mkdir -p /work/main/target/release/examples && cp tests/kdtree-vk /work/main/target/release/kdtree-vk
cp examples/embed /work/main/target/release/examples/embed
for t in gpu_build stress build_kernels; do
  run 120 ./tests/$t > $R/$t.log 2>&1; echo "$t rc=$?" >> $R/bench_rc.txt; save
done
run 60 ./tests/embed --skip hundred_animated > $R/embed.log 2>&1; echo "embed rc=$?" >> $R/bench_rc.txt; save
for m in teapot dragon_vrip; do
  run 40 ./kdtree-vk.n animate $S/$m.obj.gz --frames 100 --json --config balanced >> $R/anim.jsonl 2>> $R/anim.err
  echo "anim $m rc=$?" >> $R/bench_rc.txt
done; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/*.log; do echo "$(basename $f): $(grep -hE 'test result' $f | head -1)"; grep -hE "^test .*FAILED|panicked" $f | head -4; done
python3 rows.py m1=$R/m1.json m2=$R/m2.json | cut -c1-120
python3 -c "
import json
for l in open('$R/anim.jsonl'):
  v = json.loads(l)
  print('anim %-12s build %7.3f (worst %7.3f) total %7.3f continued %d/%d' % (v['scene'].split('/')[-1][:12],
    v['build_ms_median'], v['build_ms_worst'], v['total_ms_median'], v['continued_frames'], v['frames']))
" 2>&1 | head -6
