#!/bin/bash
# Twenty-fourth session: issue 19's Must 3 again on the bonus-free trees (`kdtree-vk.58`): ms per
# million triangles at 1M and 10M, and a 30M-triangle terrain built and verified (about 4 minutes)
BUDGET=${BUDGET:-240}; source .carry/common.sh
A=./kdtree-vk.58
run 100 $A bench terrain:1000000 terrain:10000000 --no-cpu --no-anchors --repeat 5 --verify-size 16 \
  --width 960 --height 540 --json $R/t_10m.json > $R/t_10m.md 2>&1; echo "t10m rc=$?" >> $R/bench_rc.txt; save
run 140 $A bench terrain:30000000 --no-cpu --no-anchors --repeat 3 --warmup 1 --verify-size 8 \
  --width 960 --height 540 --json $R/t_30m.json > $R/t_30m.md 2>&1; echo "t30m rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py a=$R/t_10m.json b=$R/t_30m.json | cut -c1-18,25-80,104-190
python3 -c "
import json
for f in ['$R/t_10m.json', '$R/t_30m.json']:
  try: rows = json.load(open(f))
  except Exception as e: print(f, e); continue
  for r in rows: print(r['scene'], r['triangles'], '%.3f ms, %.2f ms per million' % (r['build_ms_median'], r['build_ms_median'] / r['triangles'] * 1e6), 'tree %.0f MiB peak %.0f MiB' % ((r.get('tree_bytes') or 0) / 2**20, r['gpu_memory_bytes'] / 2**20), 'mm', r['mismatches'], r['shadow_mismatches'], r['diffuse_mismatches'], 'of', r['rays_checked'], 'retries', r['build_retries'])
"
