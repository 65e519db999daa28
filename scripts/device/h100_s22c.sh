#!/bin/bash
# Twenty-first session, third run (about 5 minutes): the final table with `kdtree-vk.38` (leaves of
# up to 8 references in every preset and in the CPU reference): every shared scene and the
# embedded one with the CPU reference (the SAH ratio), the driver's BVH, the shipped `balanced`
# and pbrt's leaves of one (`balanced,leaf=1`, the defaults before) in one bench per scene.
BUDGET=${BUDGET:-330}; source .carry/common.sh
BIN=./kdtree-vk.38 all_scenes balanced balanced,leaf=1
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py a=$R/all.json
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
