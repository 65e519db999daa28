#!/bin/bash
# Twenty-first session, fifth run (about 5 minutes): the final table with `kdtree-vk.39` (the
# subtree pass for every scene, leaves of up to 8 references in every preset and in the CPU
# reference): every shared scene and the embedded one with the CPU reference (the SAH ratio) and
# the driver's BVH; then the session's start (`kdtree-vk.37`, aa64357's defaults) over the same
# scenes in one bench, for the before-and-after ratios.
BUDGET=${BUDGET:-330}; source .carry/common.sh
BIN=./kdtree-vk.39 all_scenes balanced
P=""; for sc in dragon_vrip sponza_dabrovic dragon_vrip_res2 stanford-bunny teapot suzanne CornellBox-Original CornellBox-Sphere; do P="$P $S/$sc.obj.gz"; done
run 90 ./kdtree-vk.37 bench $P default --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --json $R/old.json > $R/old.md 2>&1
echo "old rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py a=$R/all.json o=$R/old.json
python3 - $R/all.json <<'PY'
import json, sys
for x in json.load(open(sys.argv[1])):
    s = x.get('sah_ratio'); s = '%.4f' % s if isinstance(s, float) else '-'
    print('%-16s %-18s build %7.3f sah %s steps %5.1f/%5.1f/%5.1f tests %5.1f/%5.1f/%5.1f tree %.1f peak %.1f MiB' % (
        x['scene'].replace('.obj.gz', '')[:16], x['config'][:18], x['build_ms_median'], s,
        x.get('primary_steps') or 0, x.get('shadow_steps') or 0, x.get('diffuse_steps') or 0,
        x.get('primary_tests') or 0, x.get('shadow_tests') or 0, x.get('diffuse_tests') or 0,
        (x.get('tree_bytes') or 0) / 2**20, x['gpu_memory_bytes'] / 2**20))
PY
