#!/bin/bash
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
cd .carry; S=scenes
timeout 60 ./kdtree-vk stats $S/dragon_vrip.obj.gz --warmup 20 > $OUT/stats_dragon.txt 2>&1
timeout 200 ./kdtree-vk bench $S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz --no-cpu --no-anchors --config balanced --config balanced,tiny=8 --config balanced,tiny=24 --config balanced,tiny=32 --config balanced,no-small-path --config quality --repeat 10 --verify-size 32 --json $OUT/b.json > $OUT/b.md 2>&1
timeout 60 ./kdtree-vk.old bench $S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 0 > $OUT/old.md 2>&1
grep -E "build |phases" $OUT/stats_dragon.txt; cut -c1-12,40-58,84-200 $OUT/stats_dragon.txt | tail -35 | cut -c1-110
python3 -c "
import json
for r in json.load(open('$OUT/b.json')): print('%-22s %-24s %7.3f split %6.3f sah %.4f mm %d' % (r['scene'][:22], r['config'], r['build_ms_median'], r['split_ms'], r['sah_ratio'] if r['sah_ratio']==r['sah_ratio'] else 0, r['mismatches']))
"
tail -4 $OUT/old.md | cut -c1-80
