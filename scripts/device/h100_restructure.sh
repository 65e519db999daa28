#!/bin/bash
# Issues 14 and 15 on the H100 (about 6 minutes): the binary from before (kdtree-vk.old, dd519ef)
# and after (kdtree-vk), shipped defaults, alternating old/new twice on the dragon, sponza and res2
# (build and trace times, one bench call each), then the GPU test binaries in .carry/tests/.
BUDGET=${BUDGET:-540}; source .carry/common.sh
for round in 1 2; do
  for b in old new; do
    bin=./kdtree-vk; [ $b = old ] && bin=./kdtree-vk.old
    run 100 $bin bench $S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz \
      --no-cpu --no-anchors --repeat 10 --verify-size 64 --json $R/cmp_${b}_$round.json > $R/cmp_${b}_$round.md 2>&1
    echo "$b $round rc=$?" >> $R/cmp_rc.txt; save
  done
done
for t in tests/*; do
  n=$(basename $t); run 150 $t --test-threads 1 > $R/test_$n.txt 2>&1; echo "$n rc=$?" >> $R/tests_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/cmp_rc.txt $R/tests_rc.txt 2>/dev/null
grep -h "test result" $R/test_*.txt
python3 - $R <<'PY'
import json, sys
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
PY
