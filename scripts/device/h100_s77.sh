#!/bin/bash
# h100_s77.sh (fortieth session, about 240 s, BUDGET=300): issue 18, Aila and Laine's speculative
# traversal (`trace=f64spec`, the shipped f64 leaf-box loop with it; `trace=spec` the f64-free
# one, against `trace=boxes`), branch exp/trace-spec (`.s`). One process a scene, the configs
# interleaved (shipped, f64spec, boxes, spec, shipped, f64spec) with the driver's BVH rows:
# the dragon, res2 and sponza (issue 18's three), then the bunny and the teapot.
# Prepare: `SCENES="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot"
# scripts/device/prepare.sh h100_s77.sh s=0218831` (exp/trace-spec then).
# Then KDTREE_TRACE_DENSE=1 (the traced rays first in the secondary buffers) on sponza,
# kernel-stats, and the bunny and the teapot as above (in that order: the budget cuts the tail).
# Predictions (lane use: shadow 0.65, diffuse 0.40, primary 0.71 on the dragon): f64spec the
# diffuse rays -5 to -15%, shadow -3 to -10%, primary -0 to -5% (or slower where the votes and
# the set-aside leaf's registers cost more: 48 registers now); the same hits (0 mismatches).
# Dense: sponza's shadow and diffuse rays -20 to -50% (ours and the driver's) if the sparse
# buffer's cost is its late-starting long rays.
BUDGET=${BUDGET:-300}; source .carry/common.sh
C="--config balanced --config balanced,trace=f64spec --config balanced,trace=boxes --config balanced,trace=spec \
  --config balanced --config balanced,trace=f64spec"
for sc in dragon_vrip dragon_vrip_res2 sponza_dabrovic; do
  lim=40; [ $sc = dragon_vrip ] && lim=70
  run $lim ./kdtree-vk.s bench $S/$sc.obj.gz --no-cpu --repeat 10 --verify-size 16 $C \
    --json $R/spec_$sc.json > $R/spec_$sc.md 2> $R/spec_$sc.err
  echo "$sc rc=$?" >> $R/bench_rc.txt; save
done
# the diagnostic KDTREE_TRACE_DENSE=1: the secondary buffers' traced rays first (ours and the
# driver's alike): what the sparse buffers (sponza's 8k lit rays of 2M) cost each
export KDTREE_TRACE_DENSE=1
for sc in sponza_dabrovic; do
  run 40 ./kdtree-vk.s bench $S/$sc.obj.gz --no-cpu --repeat 10 --verify-size 16 \
    --config balanced --json $R/dense_$sc.json > $R/dense_$sc.md 2> $R/dense_$sc.err
  echo "dense $sc rc=$?" >> $R/bench_rc.txt; save
done
unset KDTREE_TRACE_DENSE
run 30 ./kdtree-vk.s kernel-stats --config balanced,trace=f64spec > $R/kstats.txt 2>&1; save
for sc in stanford-bunny teapot; do
  run 30 ./kdtree-vk.s bench $S/$sc.obj.gz --no-cpu --repeat 10 --verify-size 16 $C \
    --json $R/spec_$sc.json > $R/spec_$sc.md 2> $R/spec_$sc.err
  echo "$sc rc=$?" >> $R/bench_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -iE "trace_f64_boxes|trace_boxes" $R/kstats.txt | head -6
for sc in dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot; do python3 rows.py $sc=$R/spec_$sc.json | cut -c1-150; done
python3 rows.py dsp=$R/dense_sponza_dabrovic.json | cut -c1-150
