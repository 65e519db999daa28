#!/bin/bash
# Issue 16's f64-free path on the H100 (about 7 minutes): the binary from before (kdtree-vk.old,
# dda0808: f64 zero-area test, f64 shear division, f64 hit refinement) and after (kdtree-vk: no f64),
# shipped defaults, alternating old/new twice on the dragon, sponza and res2 (build and trace times,
# mismatches against the f64 brute force), the trees of every shared scene from both (stats --json)
# and verify (256x256 rays against the f64 brute force) from both, then the GPU test binaries in
# .carry/tests/ (the stress suite among them).
BUDGET=${BUDGET:-560}; source .carry/common.sh
run 60 ./kdtree-vk bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 > /dev/null 2>&1  # warm the clocks
cmp() {  # one round: old, then new
  for b in old new; do
    bin=./kdtree-vk; [ $b = old ] && bin=./kdtree-vk.old
    run 110 $bin bench $S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz \
      --no-cpu --no-anchors --repeat 10 --json $R/cmp_${b}_$1.json > $R/cmp_${b}_$1.md 2>&1
    echo "$b $1 rc=$?" >> $R/cmp_rc.txt; save
  done
}
tests() {  # the test binaries named, in order
  for n in "$@"; do
    run 150 tests/$n --test-threads 1 > $R/test_$n.txt 2>&1; echo "$n rc=$?" >> $R/tests_rc.txt; save
  done
}
# in order of need, so a short budget cuts the least needed: round 1, the trees and verify of every
# scene, the stress suite, round 2, the other GPU tests
cmp 1
for p in $S/*.obj.gz default; do
  n=$(basename $p .obj.gz)
  for b in old new; do
    bin=./kdtree-vk; [ $b = old ] && bin=./kdtree-vk.old
    run 30 $bin stats $p --json > $R/stats_${b}_$n.json 2>/dev/null
    run 60 $bin verify $p --json > $R/verify_${b}_$n.json 2>/dev/null; echo "$n $b verify rc=$?" >> $R/verify_rc.txt
  done
  save
done
tests stress
cmp 2
tests gpu gpu_build build_kernels robustness
cat $R/device.txt $R/skipped.txt $R/cmp_rc.txt $R/verify_rc.txt $R/tests_rc.txt 2>/dev/null
grep -h "test result" $R/test_*.txt
python3 - $R <<'PY'
import json, sys, glob, os
r = sys.argv[1]
def load(b, k):
    try: return {x['scene'][:12]: x for x in json.load(open(f'{r}/cmp_{b}_{k}.json'))}
    except Exception as e: return {}
for k in (1, 2):
    o, n = load('old', k), load('new', k)
    for s in sorted(n):
        if s not in o: continue
        a, b = o[s], n[s]
        f = lambda key: '%7.3f %7.3f %.3f' % (a[key], b[key], b[key] / a[key])
        print(k, s, 'build', f('build_ms_median'), '| prim', f('trace_primary_ms'), '| shadow', f('trace_shadow_ms'),
              '| mm', a['mismatches'], b['mismatches'], '| sah', '%.4f %.4f' % (a['sah_cost'], b['sah_cost']))
keys = ('nodes', 'leaves', 'empty_leaves', 'max_depth', 'leaf_refs', 'sah_cost')
for f in sorted(glob.glob(r + '/stats_new_*.json')):
    n = os.path.basename(f)[10:-5]
    try:
        a, b = json.load(open(r + '/stats_old_' + n + '.json')), json.load(open(f))
        vo, vn = [json.load(open(r + '/verify_' + m + '_' + n + '.json')) for m in ('old', 'new')]
        print('tree', n[:14], 'same' if all(a[k] == b[k] for k in keys) else 'DIFFERENT', b['digest'],
              b['nodes'], b['leaf_refs'], '| verify old', vo.get('mismatches'), 'new', vn.get('mismatches'),
              'of', vn.get('rays'))
    except Exception as e: print('tree', n, 'missing', e)
PY
