#!/bin/bash
# The thirty-second session's second run (about 4 minutes, BUDGET=330). `.c0` = this session's
# main with the inline bins' threshold a push constant (`bin-inline=N`) and the node bounds
# reduced by subgroup before their shared atomics (bin pass and inline bins). Build with
# `scripts/device/prepare.sh h100_s43.sh c0=HEAD`.
# Predictions (H100 run 10 of this session, h100_s42.sh: `bin-inline` at 8192 the dragon -1.0%,
# res2 -1.3%, sponza +0.5%, the bunny 0, the teapot +5% (its root's 6320 references binned by one
# workgroup: 40 us where the bin pass and the split took 19), suzanne 0): with the bounds by
# subgroup, the bin pass itself -5 to -15% on the large scenes (256 lanes on six words before) and
# the teapot's inline root 40 -> 20-25 us; the best threshold 4096 or 8192 on the dragon and res2
# (-1 to -2%), 2048 or off on the teapot; `settle` (no margin on a static scene's rebuilds) -1 to
# -5% on the small scenes, within 1% on the large.
BUDGET=${BUDGET:-330}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne"
sc=""; for s in $SC; do sc="$sc $S/$s.obj.gz"; done
CF="balanced balanced,bin-inline=2048 balanced,bin-inline=4096 balanced,bin-inline=8192 balanced,bin-inline=16384 \
 balanced,settle balanced,bin-inline=4096,settle balanced,bin-inline=8192,settle"
c() { local cf=""; for x in $2; do cf="$cf --config $x"; done
  run 130 ./kdtree-vk.c0 bench $sc --no-cpu ${ANCH---no-anchors} --repeat 10 --verify-size 16 $cf \
  --json $R/stc0.$1.json > $R/stc0.$1.log 2>&1; echo "c0.$1 rc=$? $(date +%T.%N)" >> $R/bench_rc.txt; save; }
ANCH="" c 1 "$CF balanced,phase-ts balanced,bin-inline=4096,phase-ts"
c 2 "$(echo $CF | tr ' ' '\n' | tac | tr '\n' ' ')"
for cf in balanced,bin-inline=4096,phase-ts balanced,bin-inline=8192,phase-ts; do
  run 20 ./kdtree-vk.c0 stats $S/teapot.obj.gz --warmup 5 --config $cf > $R/stats_teapot_$(echo $cf | tr ',=' '__').txt 2>&1
done; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py c0.1=$R/stc0.1.json c0.2=$R/stc0.2.json | cut -c1-100
python3 -c "
import json
for t in ['stc0.1']:
  try: rows = json.load(open('$R/' + t + '.json'))
  except Exception: continue
  for r in rows:
    if 'phase-ts' in r['config']: print('%-6s %-12s %-22s bounds %.3f bin %.3f split %.3f cls %.3f scat %.3f st %.3f lv %d' % (t, r['scene'][:12], r['config'], r['bounds_ms'], r['bin_ms'], r['split_ms'], r['classify_ms'], r['scatter_ms'], r['subtree_ms'], r['levels']))
"
grep -h "level  [0-4]:" $R/stats_teapot_*.txt | cut -c90-200
