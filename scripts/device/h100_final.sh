#!/bin/bash
# final H100 run: full bench of every shared scene with anchors and plot, ablations,
# procedural scaling, the starting binary in the same run. A short table is printed last.
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
export KDTREE_SCENES=$PWD/.carry/scenes KDTREE_REQUIRE_GPU=1
cd .carry; S=scenes
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm --format=csv,noheader > $OUT/tests.txt
timeout 40 ./kdtree-vk stats $S/dragon_vrip.obj.gz --warmup 20 > $OUT/stats_dragon.txt 2>&1
ALL="$S/CornellBox-Original.obj.gz $S/CornellBox-Sphere.obj.gz $S/suzanne.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/dragon_vrip.obj.gz default"
timeout 170 ./kdtree-vk bench $ALL --config balanced --config quality --repeat 10 --json $OUT/all.json --plot $OUT/all.png > $OUT/all.md 2>/dev/null
AB="--config balanced --config balanced,tiny=8 --config balanced,tiny=32 --config balanced,no-small-path --config balanced,no-zero-skip --config balanced,no-empty-cut --config balanced,no-shadow-skip --config balanced,no-any-hit --config fast"
timeout 90 ./kdtree-vk bench $S/sponza_dabrovic.obj.gz $S/dragon_vrip.obj.gz $AB --no-anchors --repeat 10 --verify-size 32 --json $OUT/abl.json > /dev/null 2>&1
timeout 45 ./kdtree-vk bench terrain:100000 terrain:1000000 terrain:4000000 terrain:10000000 --no-cpu --no-anchors --repeat 3 --verify-size 32 > $OUT/terrain.md 2>&1
(echo "== the session's starting binary (9b9b412), same run"; timeout 35 ./kdtree-vk.old bench $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 0 2>&1 | tail -4) >> $OUT/terrain.md
cat $OUT/tests.txt; grep -E "build |phases" $OUT/stats_dragon.txt
python3 - $OUT <<'PY'
import json, sys
o = sys.argv[1]
for f in ['all.json', 'abl.json']:
    for r in json.load(open(o + '/' + f)):
        if f == 'all.json' and r['scene'] not in ('dragon_vrip.obj.gz', 'sponza_dabrovic.obj.gz', 'dragon_vrip_res2.obj.gz'): continue
        print('%-5s %-18s %-24s %9.3f split %6.3f sah %-6s prim %.3f sh %.3f mm %d tti %.2f' % (f[:3], r['scene'][:18], r['config'], r['build_ms_median'], r['split_ms'], ('%.4f' % r['sah_ratio']) if r['sah_ratio'] is not None else '-', r['trace_primary_ms'], r['trace_shadow_ms'], r['mismatches'], r['time_to_image_ms']))
PY
tail -12 $OUT/terrain.md | cut -c1-110
