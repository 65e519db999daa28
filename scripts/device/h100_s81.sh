#!/bin/bash
# h100_s81.sh (forty-third session; about 90 s, BUDGET=150): issue 18, the two-pass trace at larger
# budgets. h100_s80 (H200) found it slower at budgets 32 and 64: 2-5% of the dragons' rays pass
# 64 iterations and pass 2 gives each 8 descents from the root, a throughput-bound launch of its
# own. At 128-256 only the extreme rays should queue (lavapipe, the dragon: p99.9 of a primary ray
# 138 iterations, longest 468), so pass 2 is a few thousand rays, one short wave, and pass 1 ends
# with the bulk plus at most budget iterations of its last warps. stderr now times pass 1 alone
# (`pass 1 X of Y ms`), which also shows what pass 2 costs when (nearly) empty. `f64split128l16`
# / `l32` / `l64`: budget 128 with 16 / 32 / 64 lanes a queued ray. examples/split_sim.rs (exp/split,
# CPU counts over the same kinds of rays, BENCHMARKS.md forty-third session) chose them: equal
# stretches in t divide a long ray's work badly (the dragon's longest primary ray, 560 iterations,
# leaves a longest stretch of 272 at budget 128 and 8 lanes, 126 at 32 lanes, 100 at 64), and
# stretches shorter near the resume point (`l16p2`, `l32p2`: ends at (k / lanes)^2) do better
# (144 at 16 lanes, 119 at 32; shadow 124, 96).
# KDTREE_SPLIT_CHECK=1: every ray's hit against the one-pass kernel's (stderr `split check`).
# Since h100_s80, pass 2 is an indirect dispatch of the groups pass 1 asked for (h100_s80 ran a
# fixed grid of 4096 workgroups, 262,144 invocations, whatever the queue: on lavapipe that grid
# alone cost more than sponza's whole trace, so part of h100_s80's sponza rows may be it).
# Binary `.x` = branch exp/split df7b31e (3 timestamps, the indirect dispatch). Prepare:
# `SCENES="dragon_vrip dragon_vrip_res2 sponza_dabrovic" scripts/device/prepare.sh h100_s81.sh
# x=exp/split`.
# Predictions (the model that fits h100_s80: a trace's tail scales with its longest chain, pass 1's
# longest ray plus pass 2's longest stretch at 1.7 times a lone ray's cost an iteration, as pass
# 2's lanes run in full warps): the dragon's primary rays at budget 128 and 32 lanes about 0.39 ms
# (shipped 0.507: 136 + 1.7 x 126 = 350 against 560), shadow -5 to -15%, diffuse -15 to -30%;
# 8 lanes within 5% of shipped; 64 lanes about 32's; l32p2 the best of them (primary about 0.38,
# shadow -10 to -20%); sponza no faster at any budget (its chain is never shorter: 154 one pass,
# 162-216 split); an empty pass 2 (budget 192 on sponza: 0 queued) under 5 us.
BUDGET=${BUDGET:-150}; source .carry/common.sh
KDTREE_SPLIT_CHECK=1 per_scene sb x balanced balanced,trace=f64split128 balanced,trace=f64split128l16 \
  balanced,trace=f64split128l32 balanced,trace=f64split128l64 balanced,trace=f64split128l16p2 \
  balanced,trace=f64split128l32p2 balanced,trace=f64split192 balanced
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
