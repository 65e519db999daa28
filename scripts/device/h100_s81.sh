#!/bin/bash
# h100_s81.sh (forty-third session; about 90 s, BUDGET=150): issue 18, the two-pass trace at larger
# budgets. h100_s80 (H200) found it slower at budgets 32 and 64: 2-5% of the dragons' rays pass
# 64 iterations and pass 2 gives each 8 descents from the root, a throughput-bound launch of its
# own. At 128-256 only the extreme rays should queue (lavapipe, the dragon: p99.9 of a primary ray
# 138 iterations, longest 468), so pass 2 is a few thousand rays, one short wave, and pass 1 ends
# with the bulk plus at most budget iterations of its last warps. stderr now times pass 1 alone
# (`pass 1 X of Y ms`), which also shows what pass 2 costs when (nearly) empty. `f64split128l4` /
# `l16`: budget 128 with 4 / 16 lanes a queued ray (fewer descents against shorter stretches).
# KDTREE_SPLIT_CHECK=1: every ray's hit against the one-pass kernel's (stderr `split check`).
# Since h100_s80, pass 2 is an indirect dispatch of the groups pass 1 asked for (h100_s80 ran a
# fixed grid of 4096 workgroups, 262,144 invocations, whatever the queue: on lavapipe that grid
# alone cost more than sponza's whole trace, so part of h100_s80's sponza rows may be it).
# Binary `.x` = branch exp/split 2e0c221 (3 timestamps, the indirect dispatch). Prepare:
# `SCENES="dragon_vrip dragon_vrip_res2 sponza_dabrovic" scripts/device/prepare.sh h100_s81.sh
# x=exp/split`.
# Predictions: the dragon's primary rays at budget 128 about 0.35-0.40 ms (shipped 0.507),
# shadow / diffuse -10 to -25%; 192 and 256 between 128 and the shipped kernel; sponza's primary
# -10 to -30% (h100_s80's +25% at budget 64, 36 rays queued, then the fixed grid's); an empty
# pass 2 (budget 256 on sponza) under 5 us.
BUDGET=${BUDGET:-150}; source .carry/common.sh
C="--config balanced --config balanced,trace=f64split128 --config balanced,trace=f64split128l4 \
  --config balanced,trace=f64split128l16 --config balanced,trace=f64split192 \
  --config balanced,trace=f64split256 --config balanced,trace=f64split --config balanced"
for sc in dragon_vrip sponza_dabrovic dragon_vrip_res2; do
  lim=45; [ $sc = dragon_vrip ] && lim=60
  KDTREE_SPLIT_CHECK=1 run $lim ./kdtree-vk.x bench $S/$sc.obj.gz --no-cpu --repeat 10 --verify-size 16 $C \
    --json $R/sb_$sc.json > $R/sb_$sc.md 2> $R/sb_$sc.err
  echo "$sc rc=$?" >> $R/bench_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for sc in dragon_vrip sponza_dabrovic dragon_vrip_res2; do python3 rows.py $sc=$R/sb_$sc.json | cut -c1-200; done
for sc in dragon_vrip sponza_dabrovic dragon_vrip_res2; do
  echo "== $sc"; grep -h "rays queued\|split check" $R/sb_$sc.err | sort -u
  # the median of pass 1 and of both passes, per variant and kind
  grep -h "pass 1" $R/sb_$sc.err | awk '{k=$2" "$3; a[k]=a[k]" "$6; b[k]=b[k]" "$8} END {for (k in a) print k, a[k], "|", b[k]}' \
    | python3 -c "
import sys,statistics as st
for l in sys.stdin:
    k,rest=l.split(':',1)[0],l.split(':',1)[1]
    a,b=rest.split('|'); a=[float(x) for x in a.split()]; b=[float(x) for x in b.split()]
    print(k, 'pass1 med %.4f  total med %.4f  n=%d' % (st.median(a), st.median(b), len(a)))"
done
