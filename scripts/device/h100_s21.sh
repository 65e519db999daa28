#!/bin/bash
# Twentieth session (about 2 minutes): `kdtree-vk.37` (HEAD) with the treelet node order
# (`treelets`) against the levels' order (shipped), alternating in one bench per scene set; the
# driver's rows beside the large scenes (the rule of issues 18 and 19); tests/gpu_build's treelet
# test (the GPU order against its CPU twin) on the device.
BUDGET=${BUDGET:-170}; source .carry/common.sh
A=./kdtree-vk.37
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/stanford-bunny.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz"
C="--config balanced --config balanced,treelets --config balanced,level-order --config balanced,treelets,swg=64"
run 100 $A bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
run 30 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
run 40 ./gpu_build.test --test-threads 1 treelet > $R/tests_build.txt 2>&1
echo "gpu_build.test rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -h "^test \|test result" $R/tests*.txt
python3 rows.py l=$R/large.json s=$R/small.json
