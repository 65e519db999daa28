#!/bin/bash
# h100_s78.sh (fortieth session; f64leanany, f64sel and the timeline added in the forty-first;
# about 480 s, BUDGET=540): issue 18, seven variants of the shipped f64 leaf-box kernel, branch
# exp/trace-spec (`.s`), each giving the same hits bit for bit on lavapipe (tests/gpu):
#   `trace=f64pf`: the node array loaded up front (the first invocations each load one 32-byte
#     sector of the node records), so the long rays' chains find them in the L2;
#   `trace=f64lean`: fewer registers live through the loop (the shear axes packed in one word,
#     the hit's barycentrics recomputed once at the end; the shipped kernel has 56 registers on
#     the H200's compiler, 36 warps an SM; 48 would give 42);
#   `trace=f64any`: the shadow rays by a kernel for any-hit rays alone (the closest hit's
#     bookkeeping and refinement not compiled in: fewer registers if the refinement sets the
#     kernel's peak), the other kinds by the shipped kernel;
#   `trace=f64leanany`: the last two together (the shadow rays by a lean any-hit kernel, the
#     other kinds by f64lean's): what would ship if both win;
#   `trace=f64sel`: every axis known only at run time (a node's split axis, the ray's shear
#     axes) picked by selects and the three-axis loops unrolled, so the ray's o, d, 1/d and a
#     triangle's vertices need no addressable variable (the shipped kernel's SPIR-V indexes 14
#     function variables at run time, which a driver may put in local memory: a load an access,
#     inside each interior step's chain; this one's SPIR-V only the stack's three);
#   `trace=f64sellean`, `trace=f64selleanany`: f64sel with f64lean (its registers against the
#     nine floats f64sel holds in them), and with f64any for the shadow rays: what would ship if
#     all win;
#   `leaf=12` (a knob, no code): leaves of up to 12 references instead of 8, re-measured now that
#     leaves have boxes (the twenty-first session's leaf=16 traced slower without them); lavapipe
#     counts on res2: 45% fewer nodes, shadow rays 7% fewer interior steps, 37% more tests.
# One process a scene, shipped and the seven variants twice (interleaved), with the
# driver's rows: sponza, res2, the dragon, the teapot; then sponza with KDTREE_TRACE_DENSE=dead
# (every secondary ray skipped: the sweep alone) and =1; kernel-stats (the registers); then the
# shipped kernel's timeline on sponza and the dragon (KDTREE_SHADER_CLOCK=1 KDTREE_PROFILE_DUMP:
# each invocation's device clock at its start and end and its SM cycles; trace_clock.py's
# summary: how many warps run at once, when they end, SM cycles a loop iteration for the median
# and the longest warps).
# Then the shippable form of f64sel, branch exp/sel-main (`.m`), against main (`.o`), four
# alternating processes a scene with the driver's rows: sponza, res2, the dragon; and the
# two-level trace of 1,000 instances (issue 20's meshes) the same way.
# Prepare: `SCENES="dragon_vrip dragon_vrip_res2 sponza_dabrovic teapot suzanne
# CornellBox-Sphere stanford-bunny" scripts/device/prepare.sh h100_s78.sh s=exp/trace-spec o=main
# m=exp/sel-main`.
# Predictions (the same hits, 0 mismatches, in every row): f64pf sponza's shadow and diffuse rays
# (a few long rays of 106-174 dependent loads, the tree cold after the previous kind's 100 MB)
# -10 to -30% if their loads wait on DRAM, the dragon and res2 within 2%; f64lean every kind -3 to
# -10% if its registers drop to 48 or fewer (the thirty-fifth session's shared stack: 11-18 more
# registers cost 7-15%), within 1% at 56; f64any the shadow rays -3 to -15% if its registers drop
# below 56, the other kinds unchanged; f64leanany the shadow rays at least as fast as the better
# of the two; f64sel every kind -5 to -25% if the driver keeps those vectors in local memory
# (three local loads an interior step), within 1% if its compiler promotes them already, slower
# if the nine floats now held in registers take it past 56 (64: 32 warps an SM); f64sellean and
# f64selleanany the better of their parts if the registers add up; leaf=12 builds -5 to -15%,
# shadow and diffuse rays -0 to -5% (a step costs more than a test: the boxes halved the tests
# for -1 to -7%), primary rays within 3%; the dead sweep near the driver's (0.05-0.07 ms) if sponza's ratio is its few long rays' critical path;
# the timeline: sponza's shadow and diffuse warps with work all start in the first few us and its
# span is the longest warps' (hundreds of cycles an iteration, a dependent load's latency); the
# dragon's shadow rays several waves of warps (more warps with work than the SMs hold), cycles an
# iteration well above one load's latency if its loads queue; `.m` against `.o` as f64sel against
# the shipped kernel (the same rewrite, without the unroll attributes), the same build times; the
# two-level rows likewise (its SPIR-V had 10 vec3 function variables, now none).
BUDGET=${BUDGET:-540}; source .carry/common.sh
C1="--config balanced --config balanced,trace=f64pf --config balanced,trace=f64lean --config balanced,trace=f64any"
C2="--config balanced,trace=f64leanany --config balanced,trace=f64sel --config balanced,trace=f64sellean"
C2="$C2 --config balanced,trace=f64selleanany --config balanced,leaf=12"
C="$C1 $C2 $C1 $C2"
for sc in sponza_dabrovic dragon_vrip_res2 dragon_vrip teapot; do
  lim=50; [ $sc = dragon_vrip ] && lim=70
  run $lim ./kdtree-vk.s bench $S/$sc.obj.gz --no-cpu --repeat 10 --verify-size 16 $C \
    --json $R/pf_$sc.json > $R/pf_$sc.md 2> $R/pf_$sc.err
  echo "$sc rc=$?" >> $R/bench_rc.txt; save
done
# the shippable form of f64sel (branch exp/sel-main, `.m`: every trace kernel of main without
# run-time vector indexing) against main (`.o`), alternating processes, with the driver's rows;
# `trace=boxes` is the f64-free kernel every other device ships (25 such variables, 9 in `.m`)
for sc in sponza_dabrovic dragon_vrip_res2 dragon_vrip; do
  lim=25; [ $sc = dragon_vrip ] && lim=40
  alternate o m $lim sel_${sc}_ $S/$sc.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
    --config balanced,trace=boxes
done
# the same for the two-level trace (kd_box_enter by selects too): 1,000 instances of issue 20's
# meshes (12.8M instanced triangles), the driver's TLAS + BLAS rows beside them
L=$S/suzanne.obj.gz,$S/teapot.obj.gz,$S/CornellBox-Sphere.obj.gz; L=$L,$L,$S/stanford-bunny.obj.gz
alternate o m 40 inst_ instances:1000:$L --no-cpu --repeat 10 --verify-size 8 --config balanced
# the sweep's floor (every secondary ray skipped) and the dense order, ours and the driver's
for m in dead 1; do
  KDTREE_TRACE_DENSE=$m run 30 ./kdtree-vk.s bench $S/sponza_dabrovic.obj.gz --no-cpu --repeat 10 --verify-size 16 \
    --config balanced --json $R/dense_$m.json > $R/dense_$m.md 2> $R/dense_$m.err
  echo "dense $m rc=$?" >> $R/bench_rc.txt; save
done
run 30 ./kdtree-vk.s kernel-stats > $R/kstats.txt 2>&1; save
for sc in sponza_dabrovic dragon_vrip; do
  mkdir -p /tmp/dump_$sc
  KDTREE_SHADER_CLOCK=1 KDTREE_PROFILE_DUMP=/tmp/dump_$sc run 40 ./kdtree-vk.s bench $S/$sc.obj.gz --no-cpu --no-anchors \
    --repeat 1 --verify-size 16 --config balanced --json $R/clock_$sc.json > $R/clock_$sc.md 2> $R/clock_$sc.err
  echo "clock $sc rc=$?" >> $R/bench_rc.txt
  run 30 python3 trace_clock.py /tmp/dump_$sc > $R/clock_$sc.txt 2>&1; rm -rf /tmp/dump_$sc; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for sc in sponza_dabrovic dragon_vrip_res2 dragon_vrip teapot; do python3 rows.py $sc=$R/pf_$sc.json | cut -c1-210; done
grep -E "^trace_f64_boxes|^trace_boxes" $R/kstats.txt | cut -c1-200
for sc in sponza_dabrovic dragon_vrip_res2 dragon_vrip; do
  alt_rows sel_${sc}_ o m
done
alt_rows inst_ o m
python3 rows.py dead=$R/dense_dead.json dense=$R/dense_1.json | cut -c1-210
cat $R/clock_*.txt 2>/dev/null | cut -c1-160
