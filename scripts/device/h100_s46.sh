#!/bin/bash
# The thirty-third session's second run (about 60 s, BUDGET=100): what a compute -> indirect
# barrier costs against a compute -> compute one. `.p1` = main + exp/padprobe.patch with
# KDTREE_PAD=D,B,C (after each level pass D zero-group indirect dispatches, B more each with a
# compute -> compute barrier, C more each with a compute -> indirect barrier) at 0,0,0 / 0,4,0 /
# 0,0,4 / 0,0,0, a process each; `.c0` with `indirect-barriers` (every barrier of a level
# compute -> indirect) against `balanced`, alternating in one process.
# Build: `scripts/device/prepare.sh h100_s46.sh c0=HEAD p1=HEAD+padprobe` (SCENES: the teapot,
# suzanne, CornellBox-Sphere).
# Predictions: run 1 put a zero dispatch with a compute -> compute barrier at ~1.4 us and an
# empty level at 10-18 us; if the difference is the level's one compute -> indirect barrier
# (and the indirect fetch after it), 0,0,4 adds 4-10 us a pad (the teapot +0.25-0.6 ms), and
# `indirect-barriers` costs 2-4 us a barrier it converts (the teapot +0.1-0.2 ms). If 0,0,4
# adds about what 0,4,0 does, the barrier kind is not where an empty level's time goes.
BUDGET=${BUDGET:-100}; source .carry/common.sh
i=0
for p in 0,0,0 0,4,0 0,0,4 0,0,0; do
  i=$((i + 1))
  KDTREE_PAD=$p run 20 ./kdtree-vk.p1 bench $S/teapot.obj.gz $S/suzanne.obj.gz --no-cpu --no-anchors --repeat 10 \
    --verify-size 8 --config balanced --config balanced --json $R/pad$i.json > $R/pad$i.log 2>&1
  echo "pad $p rc=$?" >> $R/bench_rc.txt; save
done
run 40 ./kdtree-vk.c0 bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors \
  --repeat 10 --verify-size 8 --config balanced --config balanced,indirect-barriers --config balanced \
  --config balanced,indirect-barriers --json $R/ib.json > $R/ib.log 2>&1; echo "ib rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py p000=$R/pad1.json p040=$R/pad2.json p004=$R/pad3.json p000b=$R/pad4.json ib=$R/ib.json | cut -c1-76
