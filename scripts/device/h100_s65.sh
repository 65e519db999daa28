#!/bin/bash
# h100_s65.sh (thirty-eighth session, about 300 s, BUDGET=330): run 3 (h100_s64) put sponza
# 1.5-2% slower at 256 threads a subtree than at 128 (the bunny 0.7% faster in run 2), so the
# small scenes' size now stops at 32,768 triangles (SUBTREE_SMALL_SCENE); and the workgroup-size
# test's defect (a bad subtree_wg hidden by the small scenes' size) fixed, both sizes checked.
# (1) One process, the three small scenes with ranked levels, each config twice: `balanced`,
# `bin-pass` (the teapot's nodes of 1025-2106 references binned by the bin pass, many workgroups,
# instead of their split workgroup: its levels 1-2's critical path), `mid=128` (nodes of 129-256
# references to the group kernel's 512 threads), `margin=1` (for scale). (2) sponza and the
# bunny (the scenes the threshold moved), then the teapot, each its own process with the CPU
# reference and the driver. (3) tests/gpu_build on the H100.
# Prepare: `scripts/device/prepare.sh h100_s65.sh n=HEAD` (SCENES="teapot suzanne
# CornellBox-Sphere sponza_dabrovic stanford-bunny", the .mtl files), tests/gpu_build (test-hooks)
# stripped and xz'd into .carry/tests, the test-hooks kdtree-vk as .carry/tests/kdtree-vk.
# Predictions: sponza back to 1.59-1.60 ms (swg=128 in run 3), the bunny +0.5% (1.03-1.04);
# `bin-pass` the teapot -1 to +3% (a bin pass more on two levels against one workgroup's loop over
# 2,000 references), suzanne and the sphere unchanged (no such node); `mid=128` within 1%;
# gpu_build 24 passed.
BUDGET=${BUDGET:-330}; source .carry/common.sh
run 70 ./kdtree-vk.n bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors \
  --repeat 10 --verify-size 16 --config balanced --config balanced,bin-pass --config balanced,mid=128 \
  --config balanced,margin=1 --config balanced --config balanced,bin-pass --config balanced,mid=128 \
  --config balanced,margin=1 --json $R/k.json > $R/k.md 2> $R/k.err
echo "k rc=$?" >> $R/bench_rc.txt; save
BIN=./kdtree-vk.n LIMX=7 SCENES="sponza_dabrovic stanford-bunny teapot" all_scenes balanced
test_bins
run_tests 90 gpu_build
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/*.log; do echo "$(basename $f): $(grep -hE 'test result' $f | head -1)"; grep -hE "^test .*FAILED|panicked" $f | head -4; done
python3 rows.py k=$R/k.json all=$R/all.json | cut -c1-150
python3 -c "
import json
for r in json.load(open('$R/all.json')):
    print(r['scene'][:16], r['config'][:18], 'sah_ratio', r.get('sah_ratio'), 'mm', r['mismatches'], r.get('shadow_mismatches'), r.get('diffuse_mismatches'), 'clk', r.get('clock_ratio'))
"
