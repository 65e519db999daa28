#!/bin/bash
# The twenty-ninth session's last run (about 2.5 minutes): `.a0` = main with the five split and
# counting-pass changes of `.9c` (h100_s38.sh; shipped at this commit), the six scenes with the
# driver's BVH in the same bench: `balanced` twice (the dragon's first series of a process has
# been disturbed by 0.5-2.6 ms since the twenty-third session, its later series steady) and
# `balanced,phase-ts` between them. A warm-up process first.
# Prediction (from `.9c`'s run on the H200): the dragon's later `balanced` series 4.8-4.9 ms,
# res2 2.0, sponza 1.57, the bunny 1.04, the teapot 0.61, suzanne 0.44-0.45; every scene within
# 3x of the driver's FAST_TRACE build.
BUDGET=${BUDGET:-150}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne"
sc=""; for s in $SC; do sc="$sc $S/$s.obj.gz"; done
run 15 ./kdtree-vk.a0 bench $S/dragon_vrip_res2.obj.gz --no-cpu --no-anchors --repeat 3 > /dev/null 2>&1
run 140 ./kdtree-vk.a0 bench $sc --no-cpu --repeat 10 --verify-size 16 --config balanced \
  --config balanced,phase-ts --config balanced --json $R/a0.json > $R/a0.md 2>&1
echo "a0 rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 - $R/a0.json <<'PY'
import json, sys
by = {}
for x in json.load(open(sys.argv[1])):
    by.setdefault(x['scene'][:16], []).append(x)
for s, rows in by.items():
    d = {r['config']: r for r in rows if r['config'].startswith('vk_')}
    ft = d.get('vk_as_fast_trace', {}).get('build_ms_median') or float('nan')
    fb = d.get('vk_as_fast_build', {}).get('build_ms_median') or float('nan')
    ours = ' '.join('%s %.3f (%.3f-%.3f) %.2fx' % (r['config'][-8:], r['build_ms_median'], r['build_ms_min'],
                    r['build_ms_max'], r['build_ms_median'] / ft) for r in rows if not r['config'].startswith('vk_'))
    mm = ' '.join('%d/%d/%d' % (r['mismatches'], r['shadow_mismatches'], r['diffuse_mismatches']) for r in rows)
    tr = ' '.join('%s %.3f/%.3f/%.3f' % (r['config'][-10:], r['trace_primary_ms'], r['trace_shadow_ms'], r['trace_diffuse_ms']) for r in rows)
    print('%-16s drv FT %.3f FB %.3f | %s | mm %s | %s' % (s, ft, fb, ours, mm, tr))
PY
