#!/bin/bash
# h100_s74.sh (for the fortieth session, about 560 s, BUDGET=600): what the thirty-ninth session
# shipped without an H100 run, and issue 19's table. (1) `.m` fdca726 (main: the bucketed sweeps
# at 128 bins an axis in the group kernel, 64 in the mid kernel; measured each alone on the H200
# in h100_s72.sh), `.n` 71a51d8 (before them), `.p` 14037df (branch exp/emit-preload: a ranked
# emit/scatter's loads before its node scan, the other levels' as before): the small scenes and
# sponza n m p twice, the dragon n m p, each its own process. (2) The final table with `.m`:
# every shared scene its own process, with the CPU reference and the driver's BVH (issue 19's
# Musts 1, 2, 4, 5; issue 18's ratios). (3) tests/gpu_build and tests/stress on the H100.
# Prepare: `SCENES="teapot suzanne CornellBox-Sphere CornellBox-Original stanford-bunny
# sponza_dabrovic dragon_vrip_res2 dragon_vrip" scripts/device/prepare.sh h100_s74.sh m=fdca726
# n=71a51d8 p=14037df`, the .mtl files into .carry/scenes, tests/gpu_build and tests/stress
# (test-hooks, CARGO_TARGET_DIR=/work/tgt-hooks, at fdca726) stripped and xz'd into .carry/tests
# with the test-hooks kdtree-vk as .carry/tests/kdtree-vk.
# Predictions (the H200's gains of h100_s72.sh added): `.m` the teapot -6 to -8% against `.n`
# (0.497 -> 0.46-0.47 ms), sponza -4 to -5%, the dragon -0.5 to -1%, suzanne and the Cornell
# sphere -0.5 to -1%; `.p` a further -1% on the small scenes and the dragon within 0.5% of `.m`
# (its levels' loads as before); the same SAH everywhere; every test passes.
BUDGET=${BUDGET:-600}; source .carry/common.sh
run 30 ./kdtree-vk.m bench $S/CornellBox-Sphere.obj.gz --no-cpu --no-anchors --repeat 3 --verify-size 8 \
  --json $R/warm.json > /dev/null 2>&1; echo "warm rc=$?" >> $R/bench_rc.txt
for x in n m p n m p; do
  run 30 ./kdtree-vk.$x bench $S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/sponza_dabrovic.obj.gz \
    --no-cpu --no-anchors --repeat 10 --verify-size 16 --config balanced --json $R/small_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
for x in n m p; do
  run 30 ./kdtree-vk.$x bench $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 16 \
    --config balanced --json $R/large_$x.json.$SECONDS > /dev/null 2>> $R/bench.err
done; save
BIN=./kdtree-vk.m LIMX=7 SCENES="teapot suzanne CornellBox-Sphere CornellBox-Original stanford-bunny sponza_dabrovic \
  dragon_vrip_res2 dragon_vrip" all_scenes balanced
(cd tests && for f in *.xz; do unxz -f $f; done && chmod +x *)
for d in /work/main/target /work/tgt-hooks; do mkdir -p $d/release && cp tests/kdtree-vk $d/release/kdtree-vk; done
for t in gpu_build stress; do
  run 90 ./tests/$t > $R/$t.log 2>&1; echo "$t rc=$?" >> $R/bench_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null; tail -n 2 $R/bench.err
for f in $R/*.log; do echo "$(basename $f): $(grep -hE 'test result' $f | head -1)"; grep -hE "^test .*FAILED|panicked" $f | head -4; done
python3 rows.py all=$R/all.json | cut -c1-150
python3 -c "
import json, glob
for f in sorted(glob.glob('$R/small_*.json.*') + glob.glob('$R/large_*.json.*'), key=lambda p: int(p.split('.')[-1])):
    for r in json.load(open(f)):
        print(f.split('/')[-1][:7], '%-12s %.3f (%.3f-%.3f) split %.3f scat %.3f sah %.2f mm %d' % (r['scene'].split('/')[-1][:12], r['build_ms_median'], r['build_ms_min'], r['build_ms_max'], r['split_ms'], r['scatter_ms'], r['sah_cost'], r['mismatches']))
for r in json.load(open('$R/all.json')):
    print(r['scene'][:16], r['config'][:18], 'build', r['build_ms_median'], 'sah_ratio', r.get('sah_ratio'), 'mm', r['mismatches'], r.get('shadow_mismatches'), r.get('diffuse_mismatches'))
"
