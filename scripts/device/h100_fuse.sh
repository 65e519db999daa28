#!/bin/bash
# Issue 19, tenth session (about 5 minutes): `kdtree-vk.20` (the level's end in its last
# emit/scatter workgroup, scans of any length in two passes) against `kdtree-vk.19` (the ninth
# session's builder), alternating twice on the small scenes, the dragon and sponza; `.20` with
# `three-pass-scans` (the level's end alone) and `subtree` (the subtree pass on every scene: the
# Cornell box's whole tree in one workgroup) beside, and the driver's BVH (fast build, fast trace)
# in the first round; one line a row last, the ratios to `.19` after it.
BUDGET=${BUDGET:-320}; source .carry/common.sh
run 60 ./kdtree-vk.20 bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 0 > /dev/null 2>&1  # warm the clocks
SC="$S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/sponza_dabrovic.obj.gz \
$S/dragon_vrip.obj.gz"
for round in 1 2; do
  anchors=--no-anchors; [ $round = 1 ] && anchors=
  run 100 ./kdtree-vk.19 bench $SC --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced \
    --config balanced,no-short-scan --json $R/f19_$round.json > /dev/null 2>&1; save
  run 100 ./kdtree-vk.20 bench $SC --no-cpu $anchors --repeat 10 --verify-size 16 --config balanced \
    --config balanced,three-pass-scans --config balanced,subtree --json $R/f20_$round.json > /dev/null 2>&1; save
done
cat $R/device.txt $R/skipped.txt 2>/dev/null
python3 - $R <<'PY'
import json, sys
r = sys.argv[1]
rows = []
for f in ['f19_1', 'f20_1', 'f19_2', 'f20_2']:
    try: got = json.load(open('%s/%s.json' % (r, f)))
    except Exception as e: print(f, 'missing'); continue
    for x in got: x['bin'] = f
    rows += got
for x in rows:
    print('%-6s %-10s %-26s build %7.3f fresh %7.3f retries %d | split %.3f cl %.3f scan %.3f emit %.3f | mm %d/%d/%d' % (
        x['bin'], x['scene'][:10], x['config'][:26], x['build_ms_median'], x.get('build_ms_fresh', 0),
        x.get('build_retries', 0), x.get('split_ms') or 0, x.get('classify_ms') or 0, x.get('scan_ms') or 0,
        x.get('scatter_ms') or 0, x['mismatches'], x.get('shadow_mismatches', 0), x.get('diffuse_mismatches', 0)))
# same-round ratios: .20 balanced / .19 balanced, .20 three-pass / .19 no-short-scan
for rd in '12':
    for a, b in [('balanced', 'balanced'), ('balanced,three-pass-scans', 'balanced,no-short-scan')]:
        for x in rows:
            if x['bin'] != 'f20_' + rd or x['config'] != a: continue
            y = next((y for y in rows if y['bin'] == 'f19_' + rd and y['config'] == b and y['scene'] == x['scene']), None)
            ft = next((y for y in rows if y['config'] == 'vk_as_fast_trace' and y['scene'] == x['scene']), None)
            if y: print('round %s %-10s %-26s %.3f / %.3f = %.3f%s' % (rd, x['scene'][:10], a, x['build_ms_median'],
                        y['build_ms_median'], x['build_ms_median'] / y['build_ms_median'],
                        ('  (%.2fx fast trace)' % (x['build_ms_median'] / ft['build_ms_median'])) if ft else ''))
PY
