#!/bin/bash
# Twenty-fifth session, run 2 (about 5 minutes): issue 19, what the subtree pass's counting pass
# waits on. Binaries (each its own process, the baseline first and last): `.60` = main with the
# subtree pass's own timestamps; `.61` = the root's load and the candidate planes' masks done twice
# and `.62` = the wide build done twice (diagnostics: each part's cost by difference; the same
# trees); `.63` / `.64` = the wide order's frontier at 32 / 64 nodes instead of 128 (10 KiB less
# shared memory a workgroup: more subtrees resident an SM). Prediction: if the counting pass is
# bound by how many subtrees an SM holds, `.63` takes 20-35% off it; the precompute is a small part
# (<25%) of a subtree's time, the wide build most of it.
BUDGET=${BUDGET:-420}; source .carry/common.sh
./kdtree-vk.60 kernel-stats > $R/kstats.txt 2>&1
for b in 60 61 62 63 64 60; do
  run 75 ./kdtree-vk.$b bench $S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz \
    $S/stanford-bunny.obj.gz $S/suzanne.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 16 \
    --config balanced --config balanced,phase-ts --json $R/st$b.json > /dev/null 2>&1
  echo "$b rc=$?" >> $R/bench_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -E "^build_subtree|^build_split" $R/kstats.txt | cut -c1-150
python3 - $R <<'PY'
import json, sys, os
R = sys.argv[1]
for i, b in enumerate(['60', '61', '62', '63', '64', '60']):
    try: rows = json.load(open('%s/st%s.json' % (R, b)))
    except Exception as e: print(b, 'missing'); continue
    by = {}
    for x in rows: by.setdefault(x['scene'][:10], {})[x['config']] = x
    for sc, c in by.items():
        a, p = c.get('balanced'), c.get('balanced,phase-ts')
        if not a or not p: continue
        print('%s %-10s build %6.3f | ts %6.3f split %5.3f sub %5.3f count %5.3f place %5.3f | nodes %d mm %d/%d/%d' % (b, sc, a['build_ms_median'], p['build_ms_median'], p['split_ms'], p['subtree_ms'], p['subtree_count_ms'], p['subtree_place_ms'], a.get('nodes') or 0, a['mismatches'], a['shadow_mismatches'], a['diffuse_mismatches']))
PY
