#!/bin/bash
# h100_s63.sh (thirty-eighth session, about 300 s, BUDGET=480): h100_s62 measured early roots at
# -1.5% on the teapot (0.503-0.510 against late-roots' 0.511-0.513): a roots-only level costs
# ~7 us in a build without phase timestamps. Two more of the teapot's fixed costs, as knobs in one
# binary (ede2013 + exp/swg256.patch: the subtree pass built for 64, 128 and 256 threads):
# (1) swg=256: the subtree counting pass takes 60-78 us on every small scene (the 34-triangle
# Cornell box's one root too): one workgroup's latency, which more threads a subtree shorten;
# (2) rank-binned: the teapot's two top levels (bin-pass nodes of 6320 and ~3200 references)
# ranked too, no classify pass; (3) late-roots again. Two processes, each every config, the small
# scenes, the bunny and the dragon. Then tests/gpu_build (sponza carried this time).
# Prepare: `scripts/device/prepare.sh h100_s63.sh w=HEAD+swg256` (SCENES="teapot suzanne
# CornellBox-Sphere CornellBox-Original stanford-bunny dragon_vrip sponza_dabrovic", the .mtl
# files), tests/gpu_build stripped and xz'd into .carry/tests.
# Predictions: swg=256 the counting pass -15 to -30% on the small scenes (the teapot -10 to -20
# us), the dragon slower (+3 to +10%: 128 was its best); rank-binned the teapot -5 to -20 us (two
# classify passes of ~15 us against the split workgroup's loop over 6320 references), the other
# scenes unchanged (suzanne has no bin pass; the large scenes rank no level); gpu_build passes.
BUDGET=${BUDGET:-480}; source .carry/common.sh
for i in 1 2; do
  run 110 ./kdtree-vk.w bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz \
    $S/CornellBox-Original.obj.gz $S/stanford-bunny.obj.gz $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 \
    --verify-size 16 --config balanced --config balanced,swg=256 --config balanced,rank-binned \
    --config balanced,swg=256,rank-binned --config balanced,late-roots --config balanced \
    --json $R/k$i.json > $R/k$i.md 2> $R/k$i.err
  echo "k$i rc=$?" >> $R/bench_rc.txt; save
done
(cd tests && for f in *.xz; do unxz -f $f; done && chmod +x *)
run 90 ./tests/gpu_build > $R/gpu_build.log 2>&1; echo "gpu_build rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/*.log; do echo "$(basename $f): $(grep -hE 'test result' $f | head -1)"; grep -hE "^test .*FAILED|panicked" $f | head -4; done
python3 rows.py k1=$R/k1.json k2=$R/k2.json | cut -c1-112
