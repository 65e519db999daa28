#!/bin/bash
# h100_s75.sh (for the fortieth session, about 420 s, BUDGET=480): issue 19's table at the code
# that ships (`.m`: fdca726, or what h100_s74.sh picked): every shared scene its own process,
# with the CPU reference and the driver's BVH (issue 19's Musts 1, 2, 4, 5; issue 18's ratios),
# then tests/gpu_build and tests/stress on the H100.
# Prepare: `SCENES="teapot suzanne CornellBox-Sphere CornellBox-Original stanford-bunny
# sponza_dabrovic dragon_vrip_res2 dragon_vrip" scripts/device/prepare.sh h100_s75.sh m=REV`, the
# .mtl files into .carry/scenes, tests/gpu_build and tests/stress (test-hooks,
# CARGO_TARGET_DIR=/work/tgt-hooks, at REV) stripped and xz'd into .carry/tests with the
# test-hooks kdtree-vk as .carry/tests/kdtree-vk.
# Predictions (fdca726): the teapot 0.46-0.47 ms, sponza 1.50-1.52, the dragon 4.88-4.92, the
# driver's rows within issue 19's rule; SAH ratios as the thirty-eighth session's (<= 1.0475), 0
# mismatches; every test passes.
BUDGET=${BUDGET:-480}; source .carry/common.sh
BIN=./kdtree-vk.m LIMX=7 SCENES="teapot suzanne CornellBox-Sphere CornellBox-Original stanford-bunny sponza_dabrovic \
  dragon_vrip_res2 dragon_vrip" all_scenes balanced
test_bins
run_tests 90 gpu_build stress
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/*.log; do echo "$(basename $f): $(grep -hE 'test result' $f | head -1)"; grep -hE "^test .*FAILED|panicked" $f | head -4; done
python3 rows.py all=$R/all.json | cut -c1-150
python3 -c "
import json
for r in json.load(open('$R/all.json')):
    print(r['scene'][:16], r['config'][:18], 'build', r['build_ms_median'], 'sah_ratio', r.get('sah_ratio'), 'mm', r['mismatches'], r.get('shadow_mismatches'), r.get('diffuse_mismatches'), 'clk', r.get('clock_ratio'))
"
