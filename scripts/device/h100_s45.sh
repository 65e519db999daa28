#!/bin/bash
# The thirty-third session's first run (about 200 s, BUDGET=280): h100_s44.sh (the shipped
# defaults, inline bins at 4096, against `bin-pass` on the dragon, the teapot and suzanne, with
# the driver's rows), then the other shared scenes with the shipped defaults twice (the final
# table's rows for issues 18 and 19); then what a level's passes cost when empty: `.p1` (main +
# exp/padprobe.patch) with KDTREE_PAD=D,B (after each level pass D zero-group indirect
# dispatches, then B more each with a compute -> compute barrier) at 0,0 / 4,0 / 0,4 / 0,0, a
# process each, and `margin=0` / `margin=4` beside `balanced` (the empty levels a rebuild
# records). The SM clock sampled every 100 ms throughout.
# Build: `scripts/device/prepare.sh h100_s45.sh c0=HEAD p1=HEAD+padprobe` (all eight scenes).
# Predictions (H200 run 2 of the thirty-second session: -1.7% on the dragon, +1.3% the teapot,
# suzanne 0): on the H100 the dragon 4.90-4.96 ms, the teapot 0.63-0.66, suzanne 0.46-0.50;
# res2 2.00-2.06, sponza 1.58-1.62, the bunny 1.04-1.06, every scene 1.6-2.7x the driver's
# FAST_TRACE build; traces as run 1 (the dragon 1.60 / 2.08 / 1.69x). Empty passes: an empty
# level costs ~20 us on the teapot (margin=0 was -6% there); a zero-group indirect dispatch
# 1-3 us, one with its barrier 3-5 us (so 4,0 adds 4-12 us a pass, 0,4 12-20 us).
BUDGET=${BUDGET:-280}; source .carry/common.sh
nvidia-smi --query-gpu=timestamp,clocks.sm,clocks.mem,utilization.gpu --format=csv,noheader -lms 100 > $R/smi.txt 2>&1 &
smi=$!
run 80 ./kdtree-vk.c0 bench $S/dragon_vrip.obj.gz $S/teapot.obj.gz $S/suzanne.obj.gz --no-cpu --repeat 10 \
  --verify-size 16 --config balanced --config balanced --config balanced,bin-pass --config balanced \
  --config balanced,bin-pass --json $R/final.json > $R/final.log 2>&1; echo "final rc=$?" >> $R/bench_rc.txt; save
run 60 ./kdtree-vk.c0 bench $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz $S/stanford-bunny.obj.gz \
  $S/CornellBox-Sphere.obj.gz $S/CornellBox-Original.obj.gz default --no-cpu --repeat 10 --verify-size 16 \
  --config balanced --config balanced --json $R/rest.json > $R/rest.log 2>&1; echo "rest rc=$?" >> $R/bench_rc.txt; save
i=0
for p in 0,0 4,0 0,4 0,0; do
  i=$((i + 1))
  KDTREE_PAD=$p run 30 ./kdtree-vk.p1 bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/dragon_vrip.obj.gz --no-cpu \
    --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced --json $R/pad$i.json > $R/pad$i.log 2>&1
  echo "pad $p rc=$?" >> $R/bench_rc.txt; save
done
run 30 ./kdtree-vk.c0 bench $S/teapot.obj.gz $S/suzanne.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 \
  --config balanced --config balanced,margin=0 --config balanced,margin=4 --config balanced \
  --json $R/margin.json > $R/margin.log 2>&1; echo "margin rc=$?" >> $R/bench_rc.txt
kill $smi; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py final=$R/final.json rest=$R/rest.json | cut -c1-150
python3 rows.py pad00=$R/pad1.json pad40=$R/pad2.json pad04=$R/pad3.json pad00b=$R/pad4.json margin=$R/margin.json | cut -c1-76
