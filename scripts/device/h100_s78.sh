#!/bin/bash
# h100_s78.sh (fortieth session, about 100 s, BUDGET=150): issue 18, the node array loaded up
# front (`trace=f64pf`: the first invocations of the shipped f64 leaf-box kernel each load one
# 32-byte sector of the node records, so the long rays' chains find them in the L2), branch
# exp/trace-spec (`.s`). One process a scene, shipped / f64pf alternating twice, with the
# driver's rows: sponza, res2, the dragon, the teapot.
# Prepare: `SCENES="dragon_vrip dragon_vrip_res2 sponza_dabrovic teapot" scripts/device/prepare.sh
# h100_s78.sh s=exp/trace-spec`.
# Predictions: sponza's shadow and diffuse rays (a few long rays of 106-174 dependent loads, the
# tree cold after the previous kind's 100 MB) -10 to -30% if their loads wait on DRAM; the
# dragon and res2 (most of their rays traced, the records hot within microseconds) within 2%;
# the same hits (0 mismatches). Then sponza with KDTREE_TRACE_DENSE=dead (every secondary ray
# skipped: the sweep alone) and =1: if ours' dead sweep is near the driver's (0.05-0.07 ms), the
# ratio is the few long rays' critical path.
BUDGET=${BUDGET:-150}; source .carry/common.sh
C="--config balanced --config balanced,trace=f64pf --config balanced --config balanced,trace=f64pf"
for sc in sponza_dabrovic dragon_vrip_res2 dragon_vrip teapot; do
  lim=30; [ $sc = dragon_vrip ] && lim=45
  run $lim ./kdtree-vk.s bench $S/$sc.obj.gz --no-cpu --repeat 10 --verify-size 16 $C \
    --json $R/pf_$sc.json > $R/pf_$sc.md 2> $R/pf_$sc.err
  echo "$sc rc=$?" >> $R/bench_rc.txt; save
done
# the sweep's floor (every secondary ray skipped) and the dense order, ours and the driver's
for m in dead 1; do
  KDTREE_TRACE_DENSE=$m run 30 ./kdtree-vk.s bench $S/sponza_dabrovic.obj.gz --no-cpu --repeat 10 --verify-size 16 \
    --config balanced --json $R/dense_$m.json > $R/dense_$m.md 2> $R/dense_$m.err
  echo "dense $m rc=$?" >> $R/bench_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for sc in sponza_dabrovic dragon_vrip_res2 dragon_vrip teapot; do python3 rows.py $sc=$R/pf_$sc.json | cut -c1-150; done
python3 rows.py dead=$R/dense_dead.json dense=$R/dense_1.json | cut -c1-150
