#!/bin/bash
# Issue 19's baseline on the H100 (about 8 minutes): `kdtree-vk.19` (capacities that hold the
# shared scenes, re-runs counted, tree and peak bytes, the driver's compacted BVH size) on every
# shared scene with the CPU reference (SAH ratio) and the driver's BVH (fast build, fast trace),
# the shipped defaults beside `no-short-scan` (every scan in three passes), `coarse-ts` (no
# per-pass timestamps: what the 5 a level cost) and
# `subtree` (the subtree pass on every scene; rebuilds record only the levels the tree used); then
# the scaling terrains at 1M and 10M triangles (with BIG=1, a 30M-triangle terrain built and
# verified too: about 4 more minutes); a table of build ms against the driver's FAST_TRACE build last.
BUDGET=${BUDGET:-560}; source .carry/common.sh
BIN=${BIN:-./kdtree-vk.19}
run 60 $BIN bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 0 > /dev/null 2>&1  # warm the clocks
# the small scenes first (issue 19's 0.5 ms at 10k triangles), then the dragon (its 5 ms): a
# short budget cuts the mid-sized ones
SCENES="CornellBox-Original suzanne CornellBox-Sphere teapot dragon_vrip sponza_dabrovic dragon_vrip_res2 stanford-bunny \
default" LIMX=15 all_scenes balanced balanced,no-short-scan balanced,coarse-ts balanced,subtree
for t in 1000000 10000000; do
  run 60 $BIN bench terrain:$t --no-cpu --no-anchors --repeat 5 --verify-size 16 --json $R/terrain_$t.json \
    > $R/terrain_$t.md 2>&1; echo "terrain $t rc=$?" >> $R/bench_rc.txt; save
done
[ -n "$BIG" ] && run 300 $BIN bench terrain:30000000 --no-cpu --no-anchors --repeat 1 --warmup 0 --verify-size 8 \
  --json $R/terrain_30000000.json > $R/terrain_30000000.md 2>&1 && echo "terrain 30M rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 - $R <<'PY'
import json, sys, glob
r = sys.argv[1]
rows = []
for f in sorted(glob.glob(r + '/all_*.json')) + sorted(glob.glob(r + '/terrain_*.json')):
    try: rows += json.load(open(f))
    except Exception as e: print(f, e)
mib = lambda b: ('%7.1f' % (b / 2**20)) if isinstance(b, (int, float)) else '      -'
for x in rows:
    ft = next((y for y in rows if y['scene'] == x['scene'] and y['config'] == 'vk_as_fast_trace'), None)
    ratio = ('%5.2fx' % (x['build_ms_median'] / ft['build_ms_median'])) if ft else '  -  '
    sr = x.get('sah_ratio'); sr = ('%.4f' % sr) if isinstance(sr, float) else '   -  '
    print('%-12s %8d %-18s build %8.3f (fresh %8.3f) %s sah %s retries %d tree %s peak %s MiB mm %d/%d/%d' % (
        x['scene'][:12], x['triangles'], x['config'][:18], x['build_ms_median'], x.get('build_ms_fresh', 0), ratio, sr,
        x.get('build_retries', 0),
        mib(x.get('tree_bytes')), mib(x.get('gpu_memory_bytes')), x['mismatches'], x['shadow_mismatches'],
        x['diffuse_mismatches']))
PY
