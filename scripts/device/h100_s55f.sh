#!/bin/bash
# h100_s55f.sh (thirty-sixth session, the sixth run; about 200 s, BUDGET=220): `.n5` = the ranked
# variants of run 5 with the rank pass taking the node's record from the sweep again (run 5's
# `.n4` read its range from memory: the teapot 0.502-0.508 in run 3 against 0.523-0.524), against
# `.c0` = 9ed6e33: the small scenes with the driver's rows, `.n5`'s `balanced` and
# `no-split-ranks` alternating; then the dragon `balanced` twice with each binary.
# Build: `scripts/device/prepare.sh h100_s55f.sh c0=9ed6e33 n5=HEAD` (SCENES: as h100_s55c.sh).
# Predictions: the teapot 0.50-0.51 ms, suzanne 0.36-0.37, the Cornell sphere 0.44-0.45; the
# dragon as `.c0` within 1%.
BUDGET=${BUDGET:-220}; source .carry/common.sh
run 80 ./kdtree-vk.n5 bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz --no-cpu \
  --repeat 10 --verify-size 16 --config balanced --config balanced,no-split-ranks --config balanced \
  --config balanced,no-split-ranks --json $R/small.json > $R/small.log 2>&1; echo "small rc=$?" >> $R/bench_rc.txt; save
alternate c0 n5 40 dragon $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 \
  --config balanced --config balanced
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py small=$R/small.json c0.1=$R/dragonc0.1.json n5.2=$R/dragonn5.2.json c0.3=$R/dragonc0.3.json \
  n5.4=$R/dragonn5.4.json | cut -c1-150
