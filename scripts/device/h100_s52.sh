#!/bin/bash
# h100_s52.sh: the thirty-fourth session's h100_s51.sh (its header below; the script removed, this
# one has all of it) with a trace block after the dragon: the stack's first 12, 8 or 20 entries
# in shared memory (`trace=f64smem`, `f64smem8`, `f64smem20`; the f64 kernel ships on GH100) and
# the leaf boxes (`trace=f64boxes`) against the shipped kernel, on the dragon, res2 and sponza in
# one process (about 100 s more; BUDGET=480).
# Prediction: the private stack's entries interleave lanes by index, so a warp's lanes at
# different depths touch different lines; shared memory's column a lane takes 32 banks at any
# depths: shadow and diffuse rays (15-40 pushes a ray) -3 to -12%, primary -0 to -5%; or slower
# where the shared arrays take the L1's room (6, 9 or 15 KiB a workgroup of 64: at 42 warps an SM,
# 126, 189 or 315 KiB, the last capping the SM at 30 warps).
# And `trace=f64boxes`: each leaf's box of its triangles (leaf_boxes.comp, untimed), tested
# before the leaf's triangles: lavapipe's counts (480x270) cut the tests 38-55% (res2 shadow
# 27.1 -> 16.6, diffuse 25.6 -> 15.8, sponza shadow 16.5 -> 7.4) for one box test a leaf, but
# lavapipe traced 5-16% slower with it (a box test there costs about what a triangle's does).
# Prediction (H100): -5 to -15% on shadow and diffuse rays if the triangle's loads and precise
# arithmetic cost more than the box's; within +-5% otherwise. And `trace=culled`: the shipped kernel
# over copies of the tree and its leaf triangles without the triangles that cannot touch their
# leaf's cell (leaf_parents.comp, leaf_cull.comp; untimed): lavapipe's tests -10 to -14% on res2,
# -18% on sponza's shadow rays, no box test; prediction -2 to -6% where the tests are a third of
# a ray's iterations (res2, the dragon), sponza's shadow rays -5 to -8%.
# (h100_s51.sh's header:) For the next device run (written in the thirty-fourth session, never
# run: every start was refused; about 300 s, BUDGET=360): `.n1` = main with the knob `bounds` (the direct levels'
# dispatches bounded by the last tree's widest level: `Capacities::bounds`, `Tuning::direct_bounds`,
# off in the shipped rows until measured) against `.c0` = 4011b96 (the thirty-third session's
# main: capacity-sized direct dispatches) and against `.n1`'s `balanced` (the same as `.c0`).
# The dragon first with the driver's rows (the rule, and Must 1 on the new code), then `.c0` /
# `.n1` alternating on the four small scenes, the knobs beside `balanced` in one `.n1` process,
# the direct levels for the bunny, sponza and res2 with bounds (`direct=1000000`), and `animate`
# of the teapot and suzanne (frames redone where a level outgrew its bounds), and `stats` of the
# teapot with phase timestamps (the per-level profile the last session's cold run lacked);
# `animate` with `margin=1` too (how many frames continue with one spare level, against two).
# Build: `scripts/device/prepare.sh h100_s52.sh c0=4011b96 n1=HEAD` (SCENES: all eight). If the
# `bounds` rows win, ship `direct_bounds: true` in the H100 row (tuning.rs).
# Predictions (run 6 of the thirty-third session: an empty direct level 15-19 us against 10-12
# indirect, so about 5-7 us of a level's cost is its ~1,250 idle workgroups; bounds leave ~280):
# the teapot 0.587 -> 0.51-0.54 ms, suzanne 0.428 -> 0.37-0.40, the Cornell sphere 0.488 ->
# 0.43-0.46, the Cornell box unchanged (not direct: 0.122); `balanced` = `.c0`; `margin=0` now
# saves 15-25 us (not 31-38); the dragon, res2, sponza, the bunny unchanged (not direct: their
# bounds hold more than 65536 references); `direct=1000000` on those within -3% to +5%;
# animate: a few of 100 frames redone at most, the median build as `bench`'s rebuild.
BUDGET=${BUDGET:-480}; source .carry/common.sh
SM="$S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/CornellBox-Original.obj.gz"
run 50 ./kdtree-vk.n1 bench $S/dragon_vrip.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
  --config balanced --json $R/dragon.json > $R/dragon.log 2>&1; echo "dragon rc=$?" >> $R/bench_rc.txt; save
run 140 ./kdtree-vk.n1 bench $S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz --no-cpu \
  --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced,trace=f64smem \
  --config balanced,trace=f64smem8 --config balanced,trace=f64smem20 --config balanced,trace=f64boxes \
  --config balanced,trace=culled --config balanced \
  --json $R/smem.json > $R/smem.log 2>&1; echo "smem rc=$?" >> $R/bench_rc.txt; save
run 20 ./kdtree-vk.n1 kernel-stats 2>&1 | grep -E "^trace_(leaf|ff|f64|smem|boxes)" | cut -c1-90 \
  > $R/regs.txt
i=0
for b in c0 n1 c0 n1; do
  i=$((i + 1)); c=balanced; [ $b = n1 ] && c=balanced,bounds
  run 25 ./kdtree-vk.$b bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config $c \
    --config $c --json $R/alt$i.json > $R/alt$i.log 2>&1; echo "alt $b $c rc=$?" >> $R/bench_rc.txt; save
done
run 40 ./kdtree-vk.n1 bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced,bounds \
  --config balanced --config balanced,bounds,margin=0 --config balanced,bounds,margin=1 --config balanced,bounds \
  --json $R/knobs.json > $R/knobs.log 2>&1; echo "knobs rc=$?" >> $R/bench_rc.txt; save
run 20 ./kdtree-vk.n1 stats $S/teapot.obj.gz --warmup 5 --config balanced,bounds,phase-ts > $R/stats_teapot.txt 2>&1
echo "stats rc=$?" >> $R/bench_rc.txt; save
for sc in teapot suzanne; do
  for c in balanced,bounds balanced balanced,bounds,margin=1; do
    run 30 ./kdtree-vk.n1 animate $S/$sc.obj.gz --frames 100 --json --config $c > $R/anim_${sc}_$c.json \
      2> $R/anim_${sc}_$c.err
    echo "animate $sc $c rc=$?" >> $R/bench_rc.txt
  done
done; save
run 70 ./kdtree-vk.n1 bench $S/stanford-bunny.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz --no-cpu \
  --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced,bounds,direct=1000000 --config balanced \
  --json $R/large.json > $R/large.log 2>&1; echo "large rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py dragon=$R/dragon.json | cut -c1-150
python3 rows.py smem=$R/smem.json | cut -c1-210
cat $R/regs.txt
python3 rows.py a1c0=$R/alt1.json a2n1=$R/alt2.json a3c0=$R/alt3.json a4n1=$R/alt4.json knobs=$R/knobs.json \
  large=$R/large.json | cut -c1-76
for f in $R/anim_*.json; do python3 -c "
import json,sys; v=json.load(open('$f')); print('$f'.split('/')[-1], v['build_ms_median'], v['build_ms_worst'],
  v['continued_frames'], v['redone_frames'], v['reallocated'])"; done
grep -E "build  |phases|level |empty" $R/stats_teapot.txt | cut -c1-150
