#!/bin/bash
# The least for a session with about three device minutes left: this session's binary (with the
# driver's BVH) and the f64 binary from before issue 16 on the dragon (issues 16 and 18), then
# `verify` of 1000 instances (issue 20); one line a row last.
BUDGET=${BUDGET:-170}; source .carry/common.sh
run 25 ./kdtree-vk.21 bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 0 > /dev/null 2>&1
run 60 ./kdtree-vk.21 bench $S/dragon_vrip.obj.gz --no-cpu --repeat 10 --verify-size 32 --json $R/t21.json > /dev/null 2>&1; save
run 45 ./kdtree-vk.old bench $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 32 --json $R/told.json > /dev/null 2>&1; save
run 40 ./kdtree-vk.21 verify instances:1000:10 --json > $R/inst1k.json 2>&1; save
cat $R/device.txt $R/skipped.txt 2>/dev/null
python3 - $R <<'PY'
import json, sys
r = sys.argv[1]
for f in ('t21', 'told'):
    try: rows = json.load(open('%s/%s.json' % (r, f)))
    except Exception as e: print(f, 'missing'); continue
    for x in rows:
        print('%-4s %-18s build %7.3f | prim %6.3f shad %6.3f diff %6.3f | mm %d/%d/%d' % (f, x['config'][:18],
            x['build_ms_median'], x['trace_primary_ms'], x['trace_shadow_ms'], x.get('trace_diffuse_ms', 0),
            x['mismatches'], x.get('shadow_mismatches', 0), x.get('diffuse_mismatches', 0)))
try: print(open('%s/inst1k.json' % r).read()[:400])
except Exception as e: print('inst1k missing', e)
PY
