#!/bin/bash
# h100_s55c.sh (thirty-sixth session, the third run; about 280 s, BUDGET=300): run 2 found the
# dragon's rebuild at 5.71 ms (the thirty-third session's H100: 4.89-4.91). `.c0` = 9ed6e33 (the
# session's start) against `.n2` (ranked levels with a ranked emit/scatter variant of its own, so
# the other levels' kernel is the old one again), alternating processes on the dragon, res2 and
# sponza (`balanced` twice each, --no-anchors); then the small scenes with `.n2`; kernel-stats of both.
# Build: `scripts/device/prepare.sh h100_s55c.sh c0=9ed6e33 n2=HEAD` (SCENES: as h100_s55b.sh).
# Predictions: if the ranked code in the shared emit/scatter kernel (15 KB of shared memory, more
# registers) made run 2's dragon slow, `.n2` = `.c0` within 1% on the large scenes; if `.c0` is
# also at ~5.7 the cause came before this session (the thirty-fourth or thirty-fifth session's
# changes, measured there on an H200 only). The small scenes as run 2's `balanced` (the teapot 0.51).
BUDGET=${BUDGET:-300}; source .carry/common.sh
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
alternate c0 n2 60 large $L --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced
run 60 ./kdtree-vk.n2 bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors \
  --repeat 10 --verify-size 16 --config balanced --config balanced,no-split-ranks --config balanced \
  --json $R/small.json > $R/small.log 2>&1; echo "small rc=$?" >> $R/bench_rc.txt; save
for b in c0 n2; do run 30 ./kdtree-vk.$b kernel-stats > $R/kstats_$b.txt 2>&1; done; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py c0.1=$R/largec0.1.json n2.2=$R/largen2.2.json c0.3=$R/largec0.3.json n2.4=$R/largen2.4.json \
  small=$R/small.json | cut -c1-160
grep -iE "emit|split_tiny|build_split" $R/kstats_*.txt | head -12
