#!/bin/bash
# h100_s55b.sh (thirty-sixth session, the second run; about 300 s, BUDGET=330): on the small
# scenes with the driver's rows, one process, alternating: `balanced` as shipped (ranked levels,
# the margin levels indirect), `balanced,margin-direct` (ranked, the margin levels direct, as run 1
# of this session measured), `balanced,no-split-ranks,margin-direct` (the code before this
# session); then the three issue-18 scenes with the driver's rows, `balanced` twice (the second
# series counts: a process's first is disturbed), for issue 18's table and issue 19's Must 1.
# Build: `scripts/device/prepare.sh h100_s55b.sh n1=HEAD` (SCENES: dragon_vrip dragon_vrip_res2
# sponza_dabrovic teapot suzanne CornellBox-Sphere CornellBox-Original).
# Predictions (run 1, H100): the teapot's `margin-direct` 0.512 (its two empty margin levels
# about 23 us each) -> 0.48-0.49 with the margin indirect (each about 7 us: zero-workgroup
# dispatches, a compute -> indirect barrier), suzanne 0.367 -> 0.34-0.35, the Cornell sphere
# 0.448 -> 0.42-0.43, the Cornell box unchanged (not direct); the same trees; the large scenes
# unchanged (not direct, no ranked level).
BUDGET=${BUDGET:-330}; source .carry/common.sh
run 120 ./kdtree-vk.n1 bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz \
  $S/CornellBox-Original.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
  --config balanced,margin-direct --config balanced,no-split-ranks,margin-direct --config balanced \
  --config balanced,margin-direct --config balanced,no-split-ranks,margin-direct \
  --json $R/small.json > $R/small.log 2>&1; echo "small rc=$?" >> $R/bench_rc.txt; save
run 190 ./kdtree-vk.n1 bench $S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz --no-cpu \
  --repeat 10 --verify-size 16 --config balanced --config balanced \
  --json $R/large.json > $R/large.log 2>&1; echo "large rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py small=$R/small.json large=$R/large.json | cut -c1-200
python3 -c "
import json
for f in ['small', 'large']:
    try: rows = json.load(open('$R/' + f + '.json'))
    except Exception as e: print(f, e); continue
    for x in rows: print(x['scene'][:14], x['config'][:36], 'ranked', x.get('ranked_levels'), 'levels', x.get('levels'), 'retries', x.get('build_retries'), 'sah', x.get('sah_cost'))
"
