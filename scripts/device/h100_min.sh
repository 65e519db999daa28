#!/bin/bash
# The least that answers each open issue once (about 4 minutes), for a session with little device
# time left: the dragon with the driver's BVH from `kdtree-vk.18` (issue 18: our three ray kinds
# against the driver's fast-trace times), `kdtree-vk.old` then `kdtree-vk` on the dragon (issue 16:
# build and trace within 3%), `kdtree-vk.19` then `kdtree-vk.20` (tenth session: fewer dispatches
# a level, the sort's short strides in registers) on the small scenes and the dragon, with
# `subtree` beside and the driver's BVH with `.20` (issue 19); one line a row last.
BUDGET=${BUDGET:-240}; source .carry/common.sh
run 40 ./kdtree-vk.18 bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 0 > /dev/null 2>&1
run 70 ./kdtree-vk.18 bench $S/dragon_vrip.obj.gz --no-cpu --repeat 10 --verify-size 32 --json $R/m18.json > /dev/null 2>&1
save
for b in old new; do
  bin=./kdtree-vk; [ $b = old ] && bin=./kdtree-vk.old
  run 40 $bin bench $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 32 --json $R/m16_$b.json \
    > /dev/null 2>&1; save
done
for b in 19 20; do
  anchors=--no-anchors; [ $b = 20 ] && anchors=
  run 70 ./kdtree-vk.$b bench $S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/teapot.obj.gz $S/dragon_vrip.obj.gz \
    --no-cpu $anchors --repeat 10 --verify-size 16 --config balanced --config balanced,subtree --json $R/m$b.json \
    > /dev/null 2>&1; save
done
cat $R/device.txt $R/skipped.txt 2>/dev/null
python3 - $R <<'PY'
import json, sys
r = sys.argv[1]
for f in ['m18', 'm16_old', 'm16_new', 'm19', 'm20']:
    try: rows = json.load(open('%s/%s.json' % (r, f)))
    except Exception as e: print(f, 'missing'); continue
    for x in rows:
        print('%-7s %-10s %-22s build %8.3f fresh %8.3f | prim %6.3f shad %6.3f diff %6.3f | mm %d/%d/%d tree %s' % (
            f, x['scene'][:10], x['config'][:22], x['build_ms_median'], x.get('build_ms_fresh', 0),
            x['trace_primary_ms'], x['trace_shadow_ms'], x.get('trace_diffuse_ms', 0), x['mismatches'],
            x.get('shadow_mismatches', 0), x.get('diffuse_mismatches', 0), x.get('tree_bytes')))
PY
