#!/bin/bash
# The thirty-second session's run (about 7 minutes, BUDGET=480). `.c0` = this session's working
# tree (main at db68e13 + the inline bins, knob `bin-inline`, off), `.b0` = 48b3ab6 (no clock
# warm-up). Build with `scripts/device/prepare.sh h100_s42.sh c0=HEAD b0=48b3ab6`.
# Predictions: (1) the clock warm-up: `.c0`'s dragon first series at its later series' time
# (4.6-4.7 ms on an H200, `clock_ratio` <= 1.02 in every row), `.c0 --no-clock-warmup` and `.b0`
# disturbed (first series 5.3-6.6). (2) `bin-inline` (large nodes of at most 8192 references
# binned by their split workgroup; no bin pass on a level without a larger node): the same trees;
# the teapot -3 to -6% (its 4-5 bin passes, 42 us phase-timestamped, go; the top levels' split
# +2-4 us each), suzanne within 2% (one bin level), the bunny and sponza -1 to -3%, the dragon and
# res2 within 1.5% (their bin passes end a few levels earlier); the `bin` phase of the teapot 0.
# (3) `margin=0` / `settle` on rebuilds and in `animate`: as h100_s41.sh's header.
BUDGET=${BUDGET:-480}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne"
sc=""; for s in $SC; do sc="$sc $S/$s.obj.gz"; done
nvidia-smi --query-gpu=timestamp,clocks.sm,clocks.mem,utilization.gpu,power.draw --format=csv -lms 100 > $R/smi.csv 2>&1 &
SMI=$!
c() { run 110 ./kdtree-vk.c0 bench $sc --no-cpu ${ANCH---no-anchors} --repeat 10 --verify-size 16 \
  --config balanced --config balanced,bin-inline --config balanced,phase-ts --config balanced,bin-inline,phase-ts \
  --config balanced --config balanced,bin-inline \
  --json $R/stc0.$1.json > $R/stc0.$1.log 2>&1; echo "c0.$1 rc=$? $(date +%T.%N)" >> $R/bench_rc.txt; save; }
ANCH="" c 1
# the first series without and with the warm-up: the dragon alone, each its own process
d() { run 40 ./kdtree-vk.$3 bench $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 16 $2 \
  --config balanced --config balanced --json $R/d$1.json > $R/d$1.log 2>&1
  echo "d$1 rc=$? $(date +%T.%N)" >> $R/bench_rc.txt; save; }
d cold --no-clock-warmup c0
d warm "" c0
d b0 "" b0
# knobs on the small scenes
run 60 ./kdtree-vk.c0 bench $S/teapot.obj.gz $S/suzanne.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 16 \
  --config balanced --config balanced,bin-inline --config balanced,margin=0 --config balanced,settle \
  --config balanced,bin-inline,settle --config balanced,big-subtree --config balanced,mid=128 \
  --config balanced,tiny=32 --config balanced --config balanced,bin-inline \
  --json $R/knobs.json > $R/knobs.log 2>&1; echo "knobs rc=$? $(date +%T.%N)" >> $R/bench_rc.txt; save
# margin=0 and settle on a deforming mesh (`animate --config`)
for cf in balanced balanced,margin=0 balanced,settle balanced,bin-inline balanced; do
  for m in dragon_vrip teapot; do
    run 40 ./kdtree-vk.c0 animate $S/$m.obj.gz --frames 100 --json --config $cf >> $R/anim.jsonl 2>> $R/anim.err
  done
done; save
# per-level phase times of the small scenes (stats: the build after 5 warm-ups)
for m in teapot suzanne; do for cf in balanced,phase-ts balanced,bin-inline,phase-ts; do
  run 20 ./kdtree-vk.c0 stats $S/$m.obj.gz --warmup 5 --config $cf > $R/stats_$m.$cf.txt 2>&1
done; done; save
c 2
kill $SMI 2>/dev/null
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py c0.1=$R/stc0.1.json c0.2=$R/stc0.2.json dcold=$R/dcold.json dwarm=$R/dwarm.json db0=$R/db0.json knobs=$R/knobs.json | grep -v phase-ts | cut -c1-100
python3 -c "
import json
for t in ['stc0.1', 'stc0.2']:
  try: rows = json.load(open('$R/' + t + '.json'))
  except Exception: continue
  for r in rows:
    if 'phase-ts' in r['config']: print('%-6s %-12s %-22s bounds %.3f bin %.3f split %.3f cls %.3f scat %.3f st %.3f lv %d' % (t, r['scene'][:12], r['config'], r['bounds_ms'], r['bin_ms'], r['split_ms'], r['classify_ms'], r['scatter_ms'], r['subtree_ms'], r['levels']))
"
python3 -c "
import json
for l in open('$R/anim.jsonl'):
  v = json.loads(l)
  print('anim %-12s %-18s build %7.3f (worst %7.3f) total %7.3f continued %d/%d' % (v['scene'].split('/')[-1][:12],
    v['config'], v['build_ms_median'], v['build_ms_worst'], v['total_ms_median'], v['continued_frames'], v['frames']))
" 2>&1 | head -10
grep -h "driver\|FAST_TRACE" $R/stc0.1.log | head -8
grep -h "build  \|level " $R/stats_teapot.*.txt | cut -c1-150
