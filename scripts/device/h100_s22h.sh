#!/bin/bash
# Twenty-first session, ninth run (about 4 minutes): 16189f7's test binaries on the device with
# the new defaults (leaves of up to 8, the subtree pass for every scene, the mid kernel at 256):
# the stress suite (issue 19's Must 4: green on lavapipe and on the H100), tests/gpu_build's
# builds against the CPU reference and between runs, tests/gpu (validation_layer_is_silent needs
# a layer the machine lacks), tests/robustness.
BUDGET=${BUDGET:-230}; source .carry/common.sh
run 70 ./stress.test --test-threads 4 > $R/tests_stress.txt 2>&1
echo "stress rc=$?" >> $R/bench_rc.txt; save
run 70 ./gpu_build.test --test-threads 1 gpu_trees two_gpu subtree > $R/tests_build.txt 2>&1
echo "gpu_build rc=$?" >> $R/bench_rc.txt; save
run 60 ./gpu.test --test-threads 2 > $R/tests_gpu.txt 2>&1
echo "gpu rc=$?" >> $R/bench_rc.txt; save
run 40 ./robustness.test --test-threads 2 > $R/tests_rob.txt 2>&1
echo "robustness rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -h "^test \|test result\|panicked" $R/tests*.txt | cut -c1-150
