#!/bin/bash
# h100_s53.sh (about 150 s, BUDGET=170): the leaf boxes as shipped (`Tuning::leaf_boxes`, made in
# the build's leaf-triangle submission, timed with the build) against `no-leaf-boxes`, in one
# process each: the dragon with the driver's rows, then res2, sponza and the teapot (with
# `trace=culled` over the boxes too). Build: `scripts/device/prepare.sh h100_s53.sh n1=HEAD`.
# Prediction (the thirty-fifth session's runs 1-2, `trace=f64boxes` untimed, H200): shadow and
# diffuse rays -4.5 / -6.5% (the dragon), -3% (res2), -9 to -10% (sponza); the build +0.01-0.03 ms
# (one pass over the nodes beside the leaf triangles' over the references).
BUDGET=${BUDGET:-170}; source .carry/common.sh
run 60 ./kdtree-vk.n1 bench $S/dragon_vrip.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
  --config balanced,no-leaf-boxes --config balanced --json $R/dragon.json > $R/dragon.log 2>&1
echo "dragon rc=$?" >> $R/bench_rc.txt; save
run 90 ./kdtree-vk.n1 bench $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz $S/teapot.obj.gz --no-cpu \
  --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced,no-leaf-boxes \
  --config balanced,trace=culled --config balanced --json $R/three.json > $R/three.log 2>&1
echo "three rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py dragon=$R/dragon.json three=$R/three.json | cut -c1-200
