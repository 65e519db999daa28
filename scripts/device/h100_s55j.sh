#!/bin/bash
# h100_s55j.sh (thirty-sixth session; about 150 s, BUDGET=170): the final code's tests/gpu_build
# (the ranked levels, the fused preparation, every build variant against its reference tree) and
# tests/stress on the H100 (subgroups of 32 where lavapipe has 8). Carries the stripped test
# binaries (`cargo test --release --features test-hooks --no-run --test stress --test gpu_build`,
# strip, xz into .carry/tests/) and the scenes the tests read (teapot, suzanne, the bunny, the
# Cornell boxes with their .mtl). Prediction: every test passes, as on lavapipe.
BUDGET=${BUDGET:-170}; source .carry/common.sh
(cd tests && unxz -f gpu_build.xz stress.xz && chmod +x gpu_build stress)
run 90 ./tests/gpu_build > $R/gpu_build.log 2>&1; echo "gpu_build rc=$?" >> $R/bench_rc.txt; save
run 80 ./tests/stress > $R/stress.log 2>&1; echo "stress rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -hE "test result|FAILED|panicked" $R/gpu_build.log $R/stress.log | head -20
