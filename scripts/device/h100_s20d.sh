#!/bin/bash
# Nineteenth session, final run (about 5.5 minutes): the shipped defaults of `kdtree-vk.35`
# (8cc3b4e) on every shared scene with the CPU reference and the driver's BVH (the final table),
# beside trace=ff and the f64-free kernel at 128 and 256 threads a workgroup; `.32` (f5c24a1, the
# session's start) on every scene; tests of 8cc3b4e on the device: tests/gpu's bench workload
# (every trace variant's hits), tests/gpu_build (trees, subtree pass, scans, timestamps) and the
# stress suite.
BUDGET=${BUDGET:-330}; source .carry/common.sh
EXTRA="--verify-size 32" BIN=./kdtree-vk.35 LIMX=7 all_scenes balanced balanced,trace=ff balanced,trace=wg128 balanced,trace=wg256
L=""; for sc in dragon_vrip sponza_dabrovic dragon_vrip_res2 stanford-bunny teapot suzanne CornellBox-Original CornellBox-Sphere; do L="$L $S/$sc.obj.gz"; done
run 70 ./kdtree-vk.32 bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --json $R/old.json > $R/old.md 2>&1
echo "old rc=$?" >> $R/bench_rc.txt; save
run 40 ./gpu.test --test-threads 1 the_bench_workload > $R/tests_gpu.txt 2>&1
echo "gpu.test rc=$?" >> $R/bench_rc.txt; save
run 60 ./gpu_build.test --test-threads 1 gpu_trees subtree_pass one_pass coarse two_gpu > $R/tests_build.txt 2>&1
echo "gpu_build.test rc=$?" >> $R/bench_rc.txt; save
run 30 ./stress.test --test-threads 2 > $R/tests_stress.txt 2>&1
echo "stress rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -h "^test \|test result" $R/tests*.txt
python3 rows.py all=$R/all.json old=$R/old.json
