#!/bin/bash
# h100_s76.sh (fortieth session, about 240 s, BUDGET=300): issue 19's Must 3 at the code that
# ships (`.m`, 89679b0: the group kernel's 128 bins since the last terrain run, f8075c4 in the
# thirty-seventh session): terrain:1M then 10M in one process (one clock probe for both), the
# 30M terrain built and verified in another; the embedded default scene with the driver.
# Prepare: h100_s75.sh's .carry (prepare.sh h100_s76.sh m=HEAD is enough: no scenes needed).
# Predictions: 1M ~4.3 ms, 10M ~39-40 ms (under 4.3 ms per million: Must 3 holds), the 30M
# terrain ~120 ms with 0 mismatches; every clock_ratio <= 1.02.
BUDGET=${BUDGET:-300}; source .carry/common.sh
T="--no-cpu --no-anchors --repeat 5 --verify-size 16 --width 960 --height 540"
run 100 ./kdtree-vk.m bench terrain:1000000 terrain:10000000 $T --json $R/ta.json > $R/ta.md 2> $R/ta.err
echo "ta rc=$?" >> $R/bench_rc.txt; save
run 140 ./kdtree-vk.m bench terrain:30000000 --no-cpu --no-anchors --repeat 3 --warmup 1 --verify-size 8 \
  --width 960 --height 540 --json $R/t30.json > $R/t30.md 2> $R/t30.err
echo "t30 rc=$?" >> $R/bench_rc.txt; save
run 40 ./kdtree-vk.m bench default --repeat 10 --json $R/def.json > $R/def.md 2> $R/def.err
echo "default rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py ta=$R/ta.json t30=$R/t30.json def=$R/def.json | cut -c1-150
python3 -c "
import json
for f in ('ta', 't30', 'def'):
    for r in json.load(open('$R/' + f + '.json')):
        print(f, r['scene'][:16], r['config'][:18], 'tris', r.get('triangles'), 'build', r['build_ms_median'], 'mm', r['mismatches'], r.get('shadow_mismatches'), r.get('diffuse_mismatches'), 'clk', r.get('clock_ratio'), 'peak', r.get('peak_gpu_bytes'))
"
