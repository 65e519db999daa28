#!/bin/bash
# h100_s55d.sh (thirty-sixth session, the fourth run; about 280 s, BUDGET=300): run 3 found the
# ranked levels' split kernels at 68 registers (the group kernel; 47 without the ranks: one
# workgroup of 512 an SM instead of two) and the dragon's split phase 30% slower (4.95-4.98 ->
# 5.33-5.39 ms). `.c0` = 9ed6e33 (the session's start) against `.n3` (the ranks reading the node's
# range again instead of keeping its record live across the sweep), alternating processes on the
# dragon, res2 and sponza (`balanced` twice each, --no-anchors); then the small scenes with `.n3`;
# kernel-stats of both. Build: `scripts/device/prepare.sh h100_s55d.sh c0=9ed6e33 n3=HEAD`
# (SCENES: as h100_s55c.sh).
# Predictions: the group kernel back at 47-50 registers, the mid kernel at 46-48; the large
# scenes within 1% of `.c0`; the small scenes as run 3 (the teapot 0.50-0.51).
BUDGET=${BUDGET:-300}; source .carry/common.sh
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
alternate c0 n3 60 large $L --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced
run 60 ./kdtree-vk.n3 bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors \
  --repeat 10 --verify-size 16 --config balanced --config balanced,no-split-ranks --config balanced \
  --json $R/small.json > $R/small.log 2>&1; echo "small rc=$?" >> $R/bench_rc.txt; save
for b in c0 n3; do run 30 ./kdtree-vk.$b kernel-stats > $R/kstats_$b.txt 2>&1; done; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py c0.1=$R/largec0.1.json n3.2=$R/largen3.2.json c0.3=$R/largec0.3.json n3.4=$R/largen3.4.json \
  small=$R/small.json | cut -c1-160
grep -iE "emit|split_tiny|build_split" $R/kstats_*.txt | head -12
