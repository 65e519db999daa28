#!/bin/bash
# h100_s79.sh (forty-second session; about 300 s, BUDGET=400): issue 18, whether the trace's
# long warps run their lanes in lockstep or one after another, and maximal reconvergence.
# The forty-second session's first run (H200) put the span of every trace in its last warps
# (the dragon's primary rays: 99% of the warps done by 241 us of 503; sponza's: one warp from 13
# to 178 us after the rest ended by 60), and those warps' SM cycles divided by lavapipe's
# counts of the same rays (the same tree) come to 100-200 cycles per iteration *summed over the
# warp's lanes* (sponza's longest primary warp 324,232 cycles / 1,617 = 200; the dragon's
# 914,093 / 5,836 = 157), as if a diverged warp ran its lanes one after another.
# Binary `.r` = branch exp/reconv: `trace=f64mr` / `trace=mr` are the shipped f64 and f64-free
# boxes kernels, the same SPIR-V plus SPV_KHR_maximal_reconvergence's execution mode
# (KDTREE_MAX_RECONV=1 enables the extension), which obliges the compiler to reconverge the
# lanes at every structured merge; the same hits (the bench checks each against the f64 brute
# force). trace_clock.py now sorts the warps by sum / longest of their rays' iterations: in
# lockstep the cycles per longest-ray iteration stay flat across the buckets, one after another
# they grow with the ratio and the cycles per summed iteration stay flat.
# Prepare: `SCENES="dragon_vrip dragon_vrip_res2 sponza_dabrovic teapot" scripts/device/prepare.sh
# h100_s79.sh r=exp/reconv`.
# Predictions: if the lanes run one after another, f64mr -20 to -50% on every kind of the three
# scenes (the tails the most: sponza's primary span 178 -> under 100 us), and its clock's
# buckets flat per longest-ray iteration; if the lanes already reconverge, f64mr within 2% of
# the shipped kernel and the shipped clock's buckets already flat (the tails are then their
# longest rays' chains, and the summed-iteration figures a coincidence of two warps).
BUDGET=${BUDGET:-400}; source .carry/common.sh
# (a probe: whether the patched kernels make pipelines at all, before the long processes)
KDTREE_MAX_RECONV=1 run 30 ./kdtree-vk.r bench $S/teapot.obj.gz --no-cpu --no-anchors --repeat 1 --verify-size 16 \
  --width 640 --height 360 --config balanced,trace=f64mr --config balanced,trace=mr --json $R/probe.json \
  > $R/probe.md 2> $R/probe.err
echo "probe rc=$?" >> $R/bench_rc.txt; save
C="--config balanced --config balanced,trace=f64mr --config balanced,trace=boxes --config balanced,trace=mr"
for sc in sponza_dabrovic dragon_vrip_res2 dragon_vrip; do
  lim=40; [ $sc = dragon_vrip ] && lim=60
  KDTREE_MAX_RECONV=1 run $lim ./kdtree-vk.r bench $S/$sc.obj.gz --no-cpu --repeat 10 --verify-size 16 $C $C \
    --json $R/mr_$sc.json > $R/mr_$sc.md 2> $R/mr_$sc.err
  echo "$sc rc=$?" >> $R/bench_rc.txt; save
done
KDTREE_MAX_RECONV=1 run 30 ./kdtree-vk.r kernel-stats > $R/kstats.txt 2>&1; save
# the timelines: the shipped kernel's, then the maximally reconverging one's
for sc in sponza_dabrovic dragon_vrip; do
  for m in ship mr; do
    mkdir -p /tmp/dump_$sc
    e=""; [ $m = mr ] && e="KDTREE_MAX_RECONV=1"
    env $e KDTREE_SHADER_CLOCK=1 KDTREE_PROFILE_DUMP=/tmp/dump_$sc timeout $(left 40) ./kdtree-vk.r bench $S/$sc.obj.gz \
      --no-cpu --no-anchors --repeat 1 --verify-size 16 --config balanced --json $R/clock_${sc}_$m.json \
      > $R/clock_${sc}_$m.md 2> $R/clock_${sc}_$m.err
    echo "clock $sc $m rc=$?" >> $R/bench_rc.txt
    run 30 python3 trace_clock.py /tmp/dump_$sc > $R/clock_${sc}_$m.txt 2>&1; rm -rf /tmp/dump_$sc; save
  done
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null; tail -2 $R/probe.err
for sc in sponza_dabrovic dragon_vrip_res2 dragon_vrip; do python3 rows.py $sc=$R/mr_$sc.json | cut -c1-200; done
grep -E "^trace_f64_boxes|^trace_boxes" $R/kstats.txt | cut -c1-120
for f in $R/clock_*_*.txt; do echo "== $f"; grep -E "^[A-Z]|span|bucket|^    \[|longest warp" $f | cut -c1-170; done
