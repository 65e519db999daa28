#!/bin/bash
# Ready, not yet run (the thirty-second session's device budget ran out; about 60 s, BUDGET=90):
# the shipped defaults (inline bins at 4096) on the H100 against the defaults before them
# (`bin-pass`), with the driver's rows, the dragon and the small scenes. `.c0` = this session's main. Build with
# `scripts/device/prepare.sh h100_s44.sh c0=HEAD`.
# Predictions (H200 run 2: -1.7% on the dragon, +1.3% the teapot, suzanne 0): on the H100 the
# dragon 4.90-4.96 ms (5.006-5.054 before, run 1), the teapot 0.63-0.66, suzanne 0.46-0.50.
BUDGET=${BUDGET:-90}; source .carry/common.sh
run 80 ./kdtree-vk.c0 bench $S/dragon_vrip.obj.gz $S/teapot.obj.gz $S/suzanne.obj.gz --no-cpu --repeat 10 \
  --verify-size 16 --config balanced --config balanced --config balanced,bin-pass --config balanced \
  --config balanced,bin-pass --json $R/final.json > $R/final.log 2>&1; echo "final rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py final=$R/final.json | cut -c1-150
