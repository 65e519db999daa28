#!/bin/bash
# h100_s55h.sh (thirty-sixth session, the eighth run; about 200 s, BUDGET=230): `.n7` = run 7's
# `.n6` with the preparation fused into the valid triangles' scan (`prep_scan`: one dispatch where
# build_prep, the scan's pass 1 and pass 3 took three). The small scenes with the driver's rows,
# `balanced` and `prep-passes` alternating (one process); then the dragon with the driver's rows,
# `balanced` and `prep-passes` twice each. Build: `scripts/device/prepare.sh h100_s55h.sh n7=HEAD`
# (SCENES: dragon_vrip teapot suzanne CornellBox-Sphere).
# Predictions (run 7: the teapot 0.505, suzanne 0.356-0.357, the Cornell sphere 0.435-0.437, the
# dragon 5.001): two dispatches and barriers fewer, 4-8 us on every scene: the teapot 0.497-0.501,
# suzanne 0.35, the sphere 0.43; the dragon within 1% (its 851 blocks of 1024 triangles prepared
# four a thread where build_prep took one).
BUDGET=${BUDGET:-230}; source .carry/common.sh
run 80 ./kdtree-vk.n7 bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz --no-cpu \
  --repeat 10 --verify-size 16 --config balanced --config balanced,prep-passes --config balanced \
  --config balanced,prep-passes --json $R/small.json > $R/small.log 2>&1; echo "small rc=$?" >> $R/bench_rc.txt; save
run 120 ./kdtree-vk.n7 bench $S/dragon_vrip.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
  --config balanced,prep-passes --config balanced --config balanced,prep-passes \
  --json $R/dragon.json > $R/dragon.log 2>&1; echo "dragon rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py small=$R/small.json dragon=$R/dragon.json | cut -c1-150
