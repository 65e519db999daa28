#!/bin/bash
# The thirty-first session's second run, not yet run (about 7 minutes, BUDGET=480): the shipped
# changes, the clock warm-up, margin=0 on deforming meshes. `.c0` = this session's main (st-fuse:
# the subtree counting pass's level prefix fused into the previous level's decisions;
# `first-guess` on; bench's clock warm-up before each series and `clock_ratio` in each row;
# `animate --config`); `.b0` = 48b3ab6 (the thirtieth session's main, no clock
# warm-up). Build both with `scripts/device/prepare.sh h100_s41.sh c0=HEAD b0=48b3ab6`.
# Predictions: `.c0`'s dragon first series at its later series' time (4.6-4.7 ms on the H200,
# `clock_ratio` <= 1.02 in every row) where `.b0`'s is 5.3-6.6; `.c0 --no-clock-warmup` (the
# dragon alone) disturbed again (its first series 5.3-6.6, the SM clock ~1600 MHz during it);
# rebuilds: `.c0` the dragon -2 to -3% against `.b0` (st-fuse), the others within 2%; fresh
# builds (`build_ms_fresh`) the teapot and suzanne -15 to -20%. The knob sweep on the teapot and
# suzanne (no prediction beyond the earlier sessions': each within 5% of `balanced`, big-subtree
# slower). `animate --config balanced,margin=0` against `balanced` (d19343e or later as `.c0`):
# the dragon's and the teapot's frames that pause (margin 0: a few of the 100; margin 2: none)
# and their builds' median (margin 0 within 1% on the dragon, -3 to -9% on the teapot, its
# worst frame up by a continuation's host wait, 0.05-0.2 ms); `balanced,settle` (no margin once
# two trees in a row used the same levels): in the bench as `margin=0` (the teapot -3 to -9%), in
# `animate` between the two.
BUDGET=${BUDGET:-480}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne"
sc=""; for s in $SC; do sc="$sc $S/$s.obj.gz"; done
nvidia-smi --query-gpu=timestamp,clocks.sm,clocks.mem,utilization.gpu,power.draw --format=csv -lms 100 > $R/smi.csv 2>&1 &
SMI=$!
b() { run 100 ./kdtree-vk.$1 bench $sc --no-cpu ${ANCH---no-anchors} --repeat 10 --verify-size 16 \
  --config balanced --config balanced,phase-ts --config balanced \
  --json $R/st$1.$2.json > $R/st$1.$2.log 2>&1; echo "$1 rc=$? $(date +%T.%N)" >> $R/bench_rc.txt; save; }
ANCH="" b c0 1
b b0 2
# the first series without and with the warm-up: the dragon alone, each its own process
d() { run 40 ./kdtree-vk.c0 bench $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 16 $2 \
  --config balanced --config balanced --json $R/d$1.json > $R/d$1.log 2>&1
  echo "d$1 rc=$? $(date +%T.%N)" >> $R/bench_rc.txt; save; }
d cold --no-clock-warmup
d warm
# knobs on the small scenes
run 60 ./kdtree-vk.c0 bench $S/teapot.obj.gz $S/suzanne.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 16 \
  --config balanced --config balanced,margin=0 --config balanced,tiny=32 --config balanced,mid=128 \
  --config balanced,swg=64 --config balanced,twg=256 --config balanced,wg=256 --config balanced,big-subtree \
  --config balanced,two-pass-refs --config balanced,mwg=128 --config balanced,settle --config balanced \
  --json $R/knobs.json > $R/knobs.log 2>&1; echo "knobs rc=$? $(date +%T.%N)" >> $R/bench_rc.txt; save
# margin=0 on a deforming mesh (`animate --config`): the frames that pause and continue, and
# what the build costs with and without the spare levels
for c in balanced balanced,margin=0 balanced,settle balanced balanced,margin=0 balanced,settle; do
  for m in dragon_vrip teapot; do
    run 40 ./kdtree-vk.c0 animate $S/$m.obj.gz --frames 100 --json --config $c >> $R/anim.jsonl 2>> $R/anim.err
  done
done; save
b c0 3
b b0 4
kill $SMI 2>/dev/null
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py c0.1=$R/stc0.1.json b0.2=$R/stb0.2.json c0.3=$R/stc0.3.json b0.4=$R/stb0.4.json dcold=$R/dcold.json dwarm=$R/dwarm.json knobs=$R/knobs.json | grep -v phase-ts | cut -c1-120
python3 -c "
import json
for t in ['stc0.1', 'stb0.2', 'stc0.3', 'stb0.4']:
  try: rows = json.load(open('$R/' + t + '.json'))
  except Exception: continue
  for r in rows:
    if r['config'] == 'balanced': print('%-7s %-16s fresh %7.3f rebuilds %7.3f' % (t, r['scene'][:16], r['build_ms_fresh'], r['build_ms_median']))
"
python3 -c "
import json
for l in open('$R/anim.jsonl'):
  v = json.loads(l)
  print('anim %-12s %-18s build %7.3f (worst %7.3f) total %7.3f continued %d/%d' % (v['scene'].split('/')[-1][:12],
    v['config'], v['build_ms_median'], v['build_ms_worst'], v['total_ms_median'], v['continued_frames'], v['frames']))
" 2>&1 | head -8
awk -F', ' 'NR > 1 && NR % 5 == 0 { print $1, $2, $4 }' $R/smi.csv | cut -c12- | head -80 | paste - - - - | head -20
