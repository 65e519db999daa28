#!/bin/bash
# Short device run (about 90 s): the shipped defaults against `once` (the subtree pass builds each
# subtree once) on the dragon with the CPU reference and the driver's BVH, sponza and res2 with the
# defaults, then the whole-build GPU tests (which compare `once` trees node for node).
BUDGET=${BUDGET:-120}; source .carry/common.sh
run 60 ./kdtree-vk bench $S/dragon_vrip.obj.gz --config balanced --config balanced,once --repeat 10 --json $R/once_dragon.json > $R/once_dragon.md 2>&1; save
run 25 ./kdtree-vk bench $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz --config balanced --no-cpu --no-anchors --repeat 10 --verify-size 0 --json $R/once_small.json > $R/once_small.md 2>&1; save
run 30 ./tests/gpu_build --test-threads 4 > $R/test_gpu_build.txt 2>&1; echo "gpu_build rc=$?" >> $R/tests.txt; save
cat $R/device.txt $R/tests.txt $R/skipped.txt 2>/dev/null | tr '\n' ' '; echo
grep -h "^| [a-z]" $R/once_dragon.md $R/once_small.md | grep -v "^| scene" | cut -d'|' -f2-4,9,11,12,14,15,17
python3 -c "
import json
for r in json.load(open('$R/once_dragon.json')) + json.load(open('$R/once_small.json')):
    print(r['scene'][:12], r['config'], 'split %.3f classify %.3f scan %.3f scatter %.3f subtree %.3f' % (r.get('split_ms') or 0, r.get('classify_ms') or 0, r.get('scan_ms') or 0, r.get('scatter_ms') or 0, r.get('subtree_ms') or 0))
"
