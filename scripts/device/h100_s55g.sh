#!/bin/bash
# h100_s55g.sh (thirty-sixth session, the seventh run; about 230 s, BUDGET=260): `.n6` = run 6's
# `.n5` with the ranked levels from the first level the last tree had no bin-pass node on (the
# bin passes' margin levels ranked too: the teapot's levels 2-3) and the ranked group kernel's
# first 8 chunks of sides loaded together. The small scenes with the driver's rows, `balanced`
# and `no-split-ranks` alternating (one process); then the dragon with the driver's rows,
# `balanced` twice (the second series counts). Build: `scripts/device/prepare.sh h100_s55g.sh
# n6=HEAD` (SCENES: dragon_vrip teapot suzanne CornellBox-Sphere).
# Predictions (run 6: the teapot 0.506-0.508, suzanne 0.361-0.363, the Cornell sphere 0.443):
# the teapot 0.48-0.50 (two levels more ranked at ~6 us, the loads of its larger nodes' chunks
# together), suzanne 0.35-0.36, the sphere 0.43-0.44; the same trees; the dragon unchanged
# (4.93-4.94, no ranked level).
BUDGET=${BUDGET:-260}; source .carry/common.sh
run 80 ./kdtree-vk.n6 bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz --no-cpu \
  --repeat 10 --verify-size 16 --config balanced --config balanced,no-split-ranks --config balanced \
  --config balanced,no-split-ranks --json $R/small.json > $R/small.log 2>&1; echo "small rc=$?" >> $R/bench_rc.txt; save
run 110 ./kdtree-vk.n6 bench $S/dragon_vrip.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
  --config balanced --json $R/dragon.json > $R/dragon.log 2>&1; echo "dragon rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py small=$R/small.json dragon=$R/dragon.json | cut -c1-150
python3 -c "
import json
for f in ['small', 'dragon']:
    for x in json.load(open('$R/' + f + '.json')):
        print(x['scene'][:12], x['config'][:24], 'ranked', x.get('ranked_levels'), 'retries', x.get('build_retries'), 'sah', x.get('sah_cost'))
"
