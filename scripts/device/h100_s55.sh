#!/bin/bash
# h100_s55.sh (thirty-sixth session; about 250 s, BUDGET=280): ranked levels (`split_ranks`: the
# levels without a bin pass run no classify pass; the split kernels rank their nodes' references
# and emit/scatter scans the level's nodes) against `no-split-ranks`, alternating in one process,
# on the small scenes with the driver's rows, then the dragon as shipped with the driver's rows
# (issue 18's and 19's rule and 19's Must 1), then `stats` of the teapot with phase timestamps.
# Build: `scripts/device/prepare.sh h100_s55.sh n1=HEAD` (SCENES: dragon_vrip teapot suzanne
# CornellBox-Sphere CornellBox-Original).
# Predictions (H200 figures of the thirty-fifth session; an H100 about 3-5% slower on these): the
# teapot's rebuild 0.557-0.562 -> 0.48-0.51 ms (11 ranked levels of 15 recorded, 5-7 us each),
# suzanne 0.405 -> 0.34-0.37, the Cornell sphere 0.467 -> 0.40-0.43, the Cornell box 0.115 -> 0.10-0.11;
# the same trees (SAH, nodes), 0 mismatches, no re-run; the dragon unchanged (no ranked level).
BUDGET=${BUDGET:-280}; source .carry/common.sh
run 110 ./kdtree-vk.n1 bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz \
  $S/CornellBox-Original.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
  --config balanced,no-split-ranks --config balanced --config balanced,no-split-ranks --config balanced,margin=1 \
  --json $R/small.json > $R/small.log 2>&1; echo "small rc=$?" >> $R/bench_rc.txt; save
run 90 ./kdtree-vk.n1 bench $S/dragon_vrip.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
  --json $R/dragon.json > $R/dragon.log 2>&1; echo "dragon rc=$?" >> $R/bench_rc.txt; save
for c in balanced,phase-ts balanced,phase-ts,no-split-ranks; do
  run 20 ./kdtree-vk.n1 stats $S/teapot.obj.gz --config $c >> $R/stats.txt 2>&1; done; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py small=$R/small.json dragon=$R/dragon.json | cut -c1-200
python3 -c "
import json
for f in ['small', 'dragon']:
    try: rows = json.load(open('$R/' + f + '.json'))
    except Exception as e: print(f, e); continue
    for x in rows: print(x['scene'][:14], x['config'][:28], 'ranked', x.get('ranked_levels'), 'levels', x.get('levels'), 'retries', x.get('build_retries'), 'sah', x.get('sah_cost'), 'prim/shad/diff', x.get('trace_primary_ms'), x.get('trace_shadow_ms'), x.get('trace_diffuse_ms'))
"
grep -E "build|digest|levels" $R/stats.txt | head -12
