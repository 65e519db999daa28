#!/bin/bash
# h100_s54.sh (written in the thirty-fifth session for the next device run; about 300 s,
# BUDGET=330): main as shipped on an H100 (the session's runs had only an H200). First the
# leaf boxes against `no-leaf-boxes` with the driver's rows on the three issue-18 scenes (the
# dragon, res2, sponza: their ratios with the boxes were measured only on the dragon), then the
# final table: every shared scene and the embedded one with the CPU reference and the driver
# (`all_scenes`), then `trace=culled` over the boxes on the three. Build:
# `scripts/device/prepare.sh h100_s54.sh n1=HEAD` (SCENES: all eight).
# Predictions (H200 runs of the thirty-fifth session): the dragon's traces with the boxes 1.57 /
# 1.95 / 1.57x the driver's FAST_TRACE rays; res2 about 1.39 / 1.86 / 1.63x, sponza 0.91 / 1.73 /
# 2.0x; builds +0.3-1% for them; the teapot 0.57-0.58 ms on the H100 (0.587-0.592 before the bounds).
BUDGET=${BUDGET:-330}; source .carry/common.sh
run 120 ./kdtree-vk.n1 bench $S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz --no-cpu \
  --repeat 10 --verify-size 16 --config balanced --config balanced,no-leaf-boxes --config balanced \
  --json $R/boxes.json > $R/boxes.log 2>&1; echo "boxes rc=$?" >> $R/bench_rc.txt; save
BIN=./kdtree-vk.n1 LIMX=8 SCENES="teapot suzanne CornellBox-Sphere CornellBox-Original stanford-bunny default" \
  all_scenes balanced
run 60 ./kdtree-vk.n1 bench $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz --no-cpu --no-anchors --repeat 10 \
  --verify-size 8 --config balanced --config balanced,trace=culled --config balanced --json $R/culled.json \
  > $R/culled.log 2>&1; echo "culled rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py boxes=$R/boxes.json all=$R/all.json culled=$R/culled.json | cut -c1-200
