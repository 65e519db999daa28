#!/bin/bash
# Issue 18's trace speed on the H100 (about 5 minutes): `kdtree-vk.18` (the like-for-like ray
# workload: primary, shadow and diffuse ray buffers traced by every configuration and by the
# driver's PREFER_FAST_BUILD / PREFER_FAST_TRACE BVH) on the dragon, sponza and res2 at 1920x1080:
# the shipped trace kernel (over the leaf-ordered triangles) and its ablations (trace=refs: through
# refs -> indices -> vertices; trace=norefine: no float-float hit distance;
# trace=hwdiv: the hardware's division for the shear constants; trace=ifif: the if-if loop) and an SAH intersection cost of 20
# instead of pbrt's 80 (isect=20: another tree), each row with its traversal
# profile (steps, leaves, tests per ray); before the dragon, `kdtree-vk.18a` (the same workload with
# the restoring division only, 6abaac3) as the baseline of kd_div_rn's fast path; a table of ours
# against the driver's fast-trace rows last.
BUDGET=${BUDGET:-560}; source .carry/common.sh
BIN=${BIN:-./kdtree-vk.18}
run 60 $BIN bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 0 > /dev/null 2>&1  # warm the clocks
run 30 $BIN kernel-stats > $R/kernel_stats.txt 2>&1  # registers and spills of the trace kernels
for sc in dragon_vrip sponza_dabrovic dragon_vrip_res2; do
  [ -x ./kdtree-vk.18a ] && [ $sc = dragon_vrip ] && run 60 ./kdtree-vk.18a bench $S/$sc.obj.gz --no-cpu --no-anchors --repeat 10 \
    --json $R/trace_a_$sc.json > /dev/null 2>&1
  run 150 $BIN bench $S/$sc.obj.gz --no-cpu --repeat 10 --config balanced --config balanced,trace=refs \
    --config balanced,trace=norefine \
    --config balanced,trace=hwdiv --config balanced,trace=ifif --config balanced,isect=20 --json $R/trace_$sc.json > $R/trace_$sc.md 2>$R/trace_$sc.err
  echo "$sc rc=$?" >> $R/trace_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/trace_rc.txt $R/kernel_stats.txt 2>/dev/null
python3 - $R <<'PY'
import json, sys, glob
r = sys.argv[1]
for f in sorted(glob.glob(r + '/trace_[a-z]*.json')):
    if '/trace_a_' in f: continue
    rows = json.load(open(f))
    try:
        base = json.load(open(f.replace('/trace_', '/trace_a_')))
        for x in base: x['config'] = 'restoring-div (6abaac3)'
        rows = base + rows
    except Exception: pass
    ft = next((x for x in rows if x['config'] == 'vk_as_fast_trace'), None)
    for x in rows:
        ratio = lambda k: ('%5.2fx' % (x[k] / ft[k])) if ft and ft[k] else '  -  '
        print('%-10s %-26s build %7.3f | prim %6.3f %s | shad %6.3f %s | diff %6.3f %s | mm %d/%d/%d of %d'
              % (x['scene'][:10], x['config'][:26], x['build_ms_median'], x['trace_primary_ms'], ratio('trace_primary_ms'),
                 x['trace_shadow_ms'], ratio('trace_shadow_ms'), x['trace_diffuse_ms'], ratio('trace_diffuse_ms'),
                 x['mismatches'], x['shadow_mismatches'], x['diffuse_mismatches'], x['rays_checked']))
        if x.get('primary_steps'):
            print('           steps/leaves/tests per ray: prim %.1f/%.1f/%.1f shad %.1f/%.1f/%.1f diff %.1f/%.1f/%.1f stack %d'
                  % tuple([x[k + '_' + m] for k in ('primary', 'shadow', 'diffuse') for m in ('steps', 'leaves', 'tests')]
                          + [x['deepest_stack']]))
PY
