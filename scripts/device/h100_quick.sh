#!/bin/bash
# Short device run (about 2 minutes, for a session with little device time left): the builder
# variants and the session-start binary on the dragon and res2 in one `bench` each, then the
# dragon's per-level stats. Results in $OUT/r (tarred to $OUT/run.tar.gz after every step).
BUDGET=${BUDGET:-150}; source .carry/common.sh
SC="$S/dragon_vrip_res2.obj.gz $S/dragon_vrip.obj.gz"
NEW="--config balanced --config balanced,mid=256 --config balanced,lookback --config balanced,subtree --config balanced,subtree,mid=256 --config balanced,subtree,mid=256,lookback"
run 60 ./kdtree-vk bench $SC --no-cpu --no-anchors --repeat 10 --verify-size 32 $NEW --json $R/new.json > $R/new.md 2>&1; save
run 30 ./kdtree-vk.head bench $SC --no-cpu --no-anchors --repeat 10 --verify-size 32 --json $R/head.json > $R/head.md 2>&1; save
run 40 ./kdtree-vk stats $S/dragon_vrip.obj.gz --warmup 20 --config balanced,subtree,mid=256,lookback > $R/stats.txt 2>&1; save
cat $R/device.txt $R/skipped.txt 2>/dev/null
python3 - $R <<'PY'
import json, sys
for f in ['head.json', 'new.json']:
    try: rows = json.load(open(sys.argv[1] + '/' + f))
    except Exception as e: print(f, 'missing', e); continue
    for r in rows:
        print('%-5s %-10s %-34s build %8.3f split %6.3f classify %6.3f scan %6.3f scatter %6.3f sub %6.3f sah %.4f prim %.3f sh %.3f mm %d' % (f[:4], r['scene'][:10], r['config'][:34], r['build_ms_median'], r.get('split_ms') or 0, r.get('classify_ms') or 0, r.get('scan_ms') or 0, r.get('scatter_ms') or 0, r.get('subtree_ms') or 0, r['sah_cost'], r['trace_primary_ms'], r['trace_shadow_ms'], r['mismatches']))
PY
grep -E "build |phases|empty" $R/stats.txt
