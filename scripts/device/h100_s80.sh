#!/bin/bash
# h100_s80.sh (forty-third session; about 250 s, BUDGET=420): issue 18, a two-pass trace against
# the tails. The forty-second session's timelines put every trace's span in its last warps (the
# dragon's primary rays: 99% of the warps done by 241 us of 503) and its buckets showed a lone
# long ray costs ~1,000-1,300 SM cycles an iteration, its lanes in lockstep: the span is the
# longest rays' chains of dependent loads (lavapipe: the dragon's longest primary ray 468
# iterations, p99.9 138, p99 77). Binary `.x` = branch exp/split: `trace=f64split` is the shipped
# f64 boxes kernel with a budget of 64 interior steps + triangle tests a ray; a ray past it
# writes its closest hit so far and is queued, and pass 2 traces the rest of each queued ray as
# 8 stretches from the root by 8 lanes at once, keeping the closest hit (the same hits: the bench
# checks each against the f64 brute force). `f64split32`: budget 32; `f64split16`: 16 lanes;
# `split`: the f64-free boxes kernel so split. stderr: how many rays each pass queued.
# Prepare: `SCENES="dragon_vrip dragon_vrip_res2 sponza_dabrovic teapot" scripts/device/prepare.sh
# h100_s80.sh x=exp/split`.
# Predictions: f64split dragon primary ~355 us (shipped ~500: the tail from ~300 us to ~100-150),
# shadow/diffuse -20 to -30%, res2 alike, sponza primary -30% (its one 120 us warp); f64split32
# no better than f64split (more rays pay pass 2's descents); f64split16 between; the bulk
# (99% of warps) within 5% of the shipped kernel's.
BUDGET=${BUDGET:-420}; source .carry/common.sh
run 30 ./kdtree-vk.x bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 1 --verify-size 16 \
  --width 640 --height 360 --config balanced,trace=f64split --config balanced,trace=split --json $R/probe.json \
  > $R/probe.md 2> $R/probe.err
echo "probe rc=$?" >> $R/bench_rc.txt; save
C="--config balanced --config balanced,trace=f64split --config balanced,trace=f64split32 \
  --config balanced,trace=f64split16 --config balanced,trace=boxes --config balanced,trace=split \
  --config balanced --config balanced,trace=f64split"
for sc in sponza_dabrovic dragon_vrip_res2 dragon_vrip; do
  lim=60; [ $sc = dragon_vrip ] && lim=90
  run $lim ./kdtree-vk.x bench $S/$sc.obj.gz --no-cpu --repeat 10 --verify-size 16 $C \
    --json $R/sp_$sc.json > $R/sp_$sc.md 2> $R/sp_$sc.err
  echo "$sc rc=$?" >> $R/bench_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null; tail -2 $R/probe.err
for sc in sponza_dabrovic dragon_vrip_res2 dragon_vrip; do python3 rows.py $sc=$R/sp_$sc.json | cut -c1-200; done
grep -h "rays queued" $R/sp_*.err | sort | uniq -c | head -30
