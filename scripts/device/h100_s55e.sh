#!/bin/bash
# h100_s55e.sh (thirty-sixth session, the fifth run; about 280 s, BUDGET=300): runs 3 and 4
# found the split kernels with the rank pass at 68 registers (the group kernel; 47 without: one
# workgroup of 512 an SM instead of two) and the dragon 8-11% slower. `.n4` records variants of
# their own (`_ranked`) for ranked levels alone, the other levels the plain kernels. `.c0` =
# 9ed6e33 (the session's start) against `.n4`, alternating processes on the dragon, res2 and sponza
# (`balanced` twice each, --no-anchors); then the small scenes with `.n4`; kernel-stats of both.
# Build: `scripts/device/prepare.sh h100_s55e.sh c0=9ed6e33 n4=HEAD` (SCENES: as h100_s55c.sh).
# Predictions: the plain kernels' registers as `.c0`'s (47 / 46 / 127); the large scenes within 1%
# of `.c0` (no ranked level there); the small scenes as run 3 (the teapot 0.50-0.51 ms).
BUDGET=${BUDGET:-300}; source .carry/common.sh
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
alternate c0 n4 60 large $L --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced
run 60 ./kdtree-vk.n4 bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors \
  --repeat 10 --verify-size 16 --config balanced --config balanced,no-split-ranks --config balanced \
  --json $R/small.json > $R/small.log 2>&1; echo "small rc=$?" >> $R/bench_rc.txt; save
for b in c0 n4; do run 30 ./kdtree-vk.$b kernel-stats > $R/kstats_$b.txt 2>&1; done; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python4 rows.py c0.1=$R/largec0.1.json n4.2=$R/largen4.2.json c0.3=$R/largec0.3.json n4.4=$R/largen4.4.json \
  small=$R/small.json | cut -c1-160
grep -iE "emit|split_tiny|build_split" $R/kstats_*.txt | head -12
