#!/bin/bash
# Device run of the fifth performance session, third part (results in $OUT/r, tarred to
# $OUT/run.tar.gz after every step, a short table printed last): the subtree pass's workgroup size
# (swg=) on the best configuration so far (B) and B without the subtree pass, on the three large
# scenes in one bench; the fastest dragon configuration (BEST) with the driver's BVH anchors and
# the CPU reference on every shared scene (merged and plotted); per-level stats; the GPU tests.
BUDGET=${BUDGET:-300}; source .carry/common.sh
BIG="$S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/dragon_vrip.obj.gz"
A=balanced,mid=256,wg=512,mwg=128
B=$A,subtree,lookback=nodes
CF="$A,lookback=nodes $B $B,swg=64 $B,swg=128"
NEW=""; for c in $CF; do NEW="$NEW --config $c"; done
run 70 ./kdtree-vk bench $BIG --no-cpu --no-anchors --repeat 10 --verify-size 0 $NEW --json $R/new.json > $R/new.md 2>&1; save
BEST=$(python3 -c "
import json
rows = [r for r in json.load(open('$R/new.json')) if r['scene'] == 'dragon_vrip.obj.gz']
print(min(rows, key=lambda r: r['build_ms_median'])['config'])" 2>/dev/null || echo $B)
echo "$BEST" > $R/best.txt
for sc in dragon_vrip sponza_dabrovic dragon_vrip_res2 stanford-bunny teapot suzanne CornellBox-Original CornellBox-Sphere default; do
  p=$S/$sc.obj.gz; [ $sc = default ] && p=default
  lim=25; case $sc in sponza*|*res2) lim=40;; dragon_vrip) lim=70;; esac
  run $lim ./kdtree-vk bench $p --config $BEST --config quality --config fast --repeat 10 --json $R/all_$sc.json > $R/all_$sc.md 2>/dev/null
  echo "$sc rc=$?" >> $R/bench_rc.txt; save
done
python3 -c "
import json, glob
rows = []
for f in sorted(glob.glob('$R/all_*.json')): rows += json.load(open(f))
json.dump(rows, open('$R/all.json', 'w'), indent=1)
"
./kdtree-vk plot $R/all.json --out $OUT/all.png > /dev/null 2>&1
run 40 ./tests/gpu_build --test-threads 4 > $R/test_gpu_build.txt 2>&1; echo "gpu_build rc=$?" >> $R/tests.txt; save
run 20 ./tests/build_kernels --test-threads 4 > $R/test_build_kernels.txt 2>&1; echo "build_kernels rc=$?" >> $R/tests.txt; save
run 30 ./kdtree-vk stats $S/dragon_vrip.obj.gz --warmup 20 --config $BEST > $R/stats_dragon_best.txt 2>&1; save
cat $R/device.txt $R/best.txt $R/tests.txt $R/bench_rc.txt $R/skipped.txt 2>/dev/null | tr '\n' ' '; echo; grep -E "build |phases|empty" $R/stats_dragon*.txt
python3 - $R <<'PY'
import json, sys
o = sys.argv[1]
for f in ['new.json', 'all.json']:
    try: rows = json.load(open(o + '/' + f))
    except Exception as e: print(f, 'missing', e); continue
    for r in rows:
        if f == 'all.json' and r['scene'] not in ('dragon_vrip.obj.gz', 'sponza_dabrovic.obj.gz', 'dragon_vrip_res2.obj.gz'): continue
        sr = r.get('sah_ratio'); sr = ('%.4f' % sr) if isinstance(sr, float) else '-'
        print('%-3s %-10s %-34s %8.3f sp %6.3f cl %5.3f sc %5.3f sub %5.3f sah %-6s prim %.3f sh %.3f mm %d tti %.2f' % (f[:3], r['scene'][:10], r['config'].replace('balanced,mid=256,wg=512,mwg=128', 'A')[:34], r['build_ms_median'], r.get('split_ms') or 0, r.get('classify_ms') or 0, r.get('scan_ms') or 0, r.get('subtree_ms') or 0, sr, r['trace_primary_ms'], r['trace_shadow_ms'], r['mismatches'], r['time_to_image_ms']))
PY
