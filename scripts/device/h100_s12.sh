#!/bin/bash
# Twelfth session (about 6 minutes): first the two-level bench of issue 20 (10k instances of the
# shared meshes, ~128M instanced triangles, against the driver's TLAS + BLAS, the sample checked
# against the f64 brute force), then the f64 binary from before issue 16 (kdtree-vk.old, dda0808),
# the ninth session's (kdtree-vk.19, 1c0ab29) and this session's (kdtree-vk.22, 238a6a1) on the
# dragon, sponza and res2 in two rounds (issue 16: within 3% of the old; issue 19: the build, and
# kdtree-vk.22r, 743275d with the split kernels' sort all through shared memory as before 6f4b250;
# issue 18: the driver's BVH in round 1), with 238a6a1's stress and gpu test binaries between the
# rounds (issue 16: the f64-free path's suite on the device); one line a row last.
BUDGET=${BUDGET:-540}; source .carry/common.sh  # BUDGET: seconds of work, in order of need
run 15 ./kdtree-vk.22 bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 0 > /dev/null 2>&1
L=$S/suzanne.obj.gz,$S/teapot.obj.gz,$S/CornellBox-Sphere.obj.gz
L=$L,$L,$S/stanford-bunny.obj.gz
run 150 ./kdtree-vk.22 bench instances:10000:$L --no-cpu --repeat 10 --verify-size 128 \
  --json $R/inst10k.json > $R/inst10k.md 2> $R/inst10k.err; echo "inst rc=$?" >> $R/bench_rc.txt; save
round() {
  for b in 22 old 19 22r; do   # in order of need: a short budget cuts the last
    anchors=--no-anchors; [ $b = 22 ] && [ $1 = 1 ] && anchors=
    run 100 ./kdtree-vk.$b bench $S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz --no-cpu \
      $anchors --repeat 10 --verify-size 32 --json $R/n_${b}_$1.json > $R/n_${b}_$1.md 2>&1; save
  done
}
round 1
for n in stress gpu; do   # (when budget is left)
  run 120 tests/$n --test-threads 4 > $R/test_$n.txt 2>&1; echo "$n rc=$?" >> $R/tests_rc.txt; save
done
round 2
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt $R/tests_rc.txt 2>/dev/null; tail -3 $R/inst10k.err
grep -h "test result" $R/test_*.txt
python3 rows.py inst=$R/inst10k.json $(for rd in 1 2; do for b in old 19 22 22r; do echo "$rd-$b=$R/n_${b}_$rd.json"; done; done)
