#!/bin/bash
# h100_s68.sh (thirty-eighth session, about 90 s, BUDGET=150): the test binaries at 05b1ee9 on
# the H100 with every scene carried (run 4 carried no CornellBox-Original): tests/gpu_build (the
# workgroup-size test's fix) and tests/cli (the st-clock test through NVIDIA's
# VK_KHR_shader_clock).
# Prepare: `scripts/device/prepare.sh h100_s68.sh n=HEAD` (SCENES: all eight, the .mtl files),
# tests/gpu_build and tests/cli (test-hooks, CARGO_TARGET_DIR=/work/tgt-hooks) stripped and xz'd
# into .carry/tests, the test-hooks kdtree-vk as .carry/tests/kdtree-vk.
# Predictions: gpu_build 24 passed; cli 14 passed.
BUDGET=${BUDGET:-150}; source .carry/common.sh
test_bins
run_tests 70 gpu_build cli
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/*.log; do echo "$(basename $f): $(grep -hE 'test result' $f | head -1)"; grep -hE "^test .*FAILED|panicked" -A2 $f | head -12; done
