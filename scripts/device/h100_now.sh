#!/bin/bash
# Eleventh session (about 6 minutes): the f64 binary from before issue 16 (kdtree-vk.old, dda0808),
# the ninth session's (kdtree-vk.19, 1c0ab29) and the eleventh session's (kdtree-vk.21, f2da1f4: the
# traversal through KdView, the two-level scenes) on the dragon, sponza and res2 in two rounds
# (issue 16: build and trace within 3% of the old; issue 19: the build; issue 18: with the driver's
# BVH in round 1), then `verify` of two-level scenes of 1000 and 10000 instances (issue 20); one
# line a row last.
BUDGET=${BUDGET:-400}; source .carry/common.sh
run 40 ./kdtree-vk.21 bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 > /dev/null 2>&1
round() {
  for b in old 19 21; do
    bin=./kdtree-vk.$b; [ $b = old ] && bin=./kdtree-vk.old
    anchors=--no-anchors; [ $b = 21 ] && [ $1 = 1 ] && anchors=
    run 100 $bin bench $S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz --no-cpu $anchors \
      --repeat 10 --verify-size 32 --json $R/n_${b}_$1.json > $R/n_${b}_$1.md 2>&1; save
  done
}
# in order of need: round 1, the two-level scenes, round 2 (the noise between rounds)
round 1
run 60 ./kdtree-vk.21 verify instances:1000:10 --json > $R/inst1k.json 2>&1; save
run 90 ./kdtree-vk.21 verify instances:10000:10 --width 64 --height 64 --json > $R/inst10k.json 2>&1; save
round 2
cat $R/device.txt $R/skipped.txt 2>/dev/null
python3 - $R <<'PY'
import json, sys
r = sys.argv[1]
for rd in (1, 2):
    for b in ('old', '19', '21'):
        f = '%s/n_%s_%d.json' % (r, b, rd)
        try: rows = json.load(open(f))
        except Exception as e: print(f, 'missing'); continue
        for x in rows:
            print('%d %-4s %-10s %-18s build %7.3f | prim %6.3f shad %6.3f diff %6.3f | mm %d/%d/%d' % (rd, b,
                x['scene'][:10], x['config'][:18], x['build_ms_median'], x['trace_primary_ms'], x['trace_shadow_ms'],
                x.get('trace_diffuse_ms', 0), x['mismatches'], x.get('shadow_mismatches', 0), x.get('diffuse_mismatches', 0)))
for f in ('inst1k', 'inst10k'):
    try:
        v = json.load(open('%s/%s.json' % (r, f)))
        print(f, {k: v.get(k) for k in ('instances', 'instanced_triangles', 'rays', 'hits', 'mismatches', 'top_build_ms', 'trace_ms')})
    except Exception as e: print(f, 'missing', e, open('%s/%s.json' % (r, f)).read()[:300])
PY
