#!/bin/bash
# Thirteenth session (about 7 minutes): the twelfth session's list with this session's binary
# (kdtree-vk.23: the subtree pass for scenes of at most 64 triangles too, issue 19) in front:
# 1. issue 20's two-level bench (10k instances of the shared meshes, ~128M instanced triangles,
#    against the driver's TLAS + BLAS, the sample checked against the f64 brute force);
# 2. the four small scenes and the dragon with .23 and .22 (238a6a1) and the driver's BVH
#    (issue 19 Must 2: scenes of at most 10k triangles <= 0.5 ms; the run-5 rule on the dragon);
# 3. `stats` of suzanne and the teapot with .23 (per-level phases: where a small scene's level goes);
# 4. the dragon, sponza and res2 with .23 (with the driver's BVH: issue 18), .old (dda0808:
#    issue 16's 3% bar), .19 (1c0ab29) and .22r (743275d with the split sort all through shared
#    memory: issue 19's suspect);
# 5. 238a6a1's stress and gpu test binaries (issue 16 on the device); 6. terrains of 1M, 10M and
#    30M triangles (issue 19's scaling Must); 7. round 4 again (noise).
# One line a row last.
BUDGET=${BUDGET:-540}; source .carry/common.sh  # BUDGET: seconds of work, in order of need
run 15 ./kdtree-vk.23 bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 0 > /dev/null 2>&1
L=$S/suzanne.obj.gz,$S/teapot.obj.gz,$S/CornellBox-Sphere.obj.gz
L=$L,$L,$S/stanford-bunny.obj.gz
run 150 ./kdtree-vk.23 bench instances:10000:$L --no-cpu --repeat 10 --verify-size 128 \
  --json $R/inst10k.json > $R/inst10k.md 2> $R/inst10k.err; echo "inst rc=$?" >> $R/bench_rc.txt; save
SMALL="$S/CornellBox-Original.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/dragon_vrip.obj.gz"
for b in 23 22; do
  anchors=--no-anchors; [ $b = 23 ] && anchors=
  run 90 ./kdtree-vk.$b bench $SMALL --no-cpu $anchors --repeat 10 --verify-size 32 \
    --json $R/s_${b}_1.json > $R/s_${b}_1.md 2>&1; save
done
for sc in suzanne teapot; do run 20 ./kdtree-vk.23 stats $S/$sc.obj.gz --warmup 10 > $R/stats_$sc.txt 2>&1; done; save
round() {
  for b in 23 old 19 22r; do   # in order of need: a short budget cuts the last
    anchors=--no-anchors; [ $b = 23 ] && [ $1 = 1 ] && anchors=
    run 100 ./kdtree-vk.$b bench $S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz --no-cpu \
      $anchors --repeat 10 --verify-size 32 --json $R/n_${b}_$1.json > $R/n_${b}_$1.md 2>&1; save
  done
}
round 1
for n in stress gpu; do   # (when budget is left)
  run 120 tests/$n --test-threads 4 > $R/test_$n.txt 2>&1; echo "$n rc=$?" >> $R/tests_rc.txt; save
done
# (one mode: the device is always made without shaderFloat64, ROBUSTNESS.md issue 16)
# issue 19 Must 3: ms per million triangles at 1M and 10M, and a 30M-triangle terrain built and verified
run 120 ./kdtree-vk.23 bench terrain:1000000 terrain:10000000 --no-cpu --no-anchors --repeat 5 --verify-size 16 \
  --width 960 --height 540 --json $R/t_10m.json > $R/t_10m.md 2>&1; echo "t10m rc=$?" >> $R/bench_rc.txt; save
run 150 ./kdtree-vk.23 bench terrain:30000000 --no-cpu --no-anchors --repeat 3 --verify-size 8 \
  --width 960 --height 540 --json $R/t_30m.json > $R/t_30m.md 2>&1; echo "t30m rc=$?" >> $R/bench_rc.txt; save
round 2
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt $R/tests_rc.txt 2>/dev/null; tail -3 $R/inst10k.err
grep -h "test result" $R/test_*.txt
grep -h "^build\|phases" $R/stats_*.txt
python3 rows.py inst=$R/inst10k.json "s-23=$R/s_23_1.json" "s-22=$R/s_22_1.json" "t-10m=$R/t_10m.json" \
  "t-30m=$R/t_30m.json" $(for rd in 1 2; do for b in old 19 23 22r; do echo "$rd-$b=$R/n_${b}_$rd.json"; done; done)
