#!/bin/bash
# Twenty-second session's run (about 4.5 minutes; never run in that session: 205 s of device time
# were left, too little to start a machine). In order of need:
# 1. issue 18: each node's record beside its children's (`kdtree-vk.43`, `trace=f64wide` against
#    the shipped f64 kernel, `trace=wide` against the f64-free `trace=ff`, alternating): lavapipe's
#    counts put the records a ray loads at 0.53-0.55 of the shipped kernel's (mean and longest
#    ray), and the shadow and diffuse traces wait on their longest ray's chain of loads;
# 2. issue 19: the subtree pass for roots of up to 256 references (`big-subtree`, off) against
#    the shipped 64, alternating twice (lavapipe: suzanne 13 -> 5 levels, the same tree; predicted
#    on the H100: suzanne, the Cornell sphere, the teapot -0.2 to -0.5 ms, the large scenes -0.2
#    to +0.3 ms: fewer levels against 6 m^2 counted candidates a node);
# 3. issue 19: compute -> compute barriers within a level (`light-barriers`, the twenty-first
#    session's unmeasured knob) against the shipped compute -> indirect ones, alternating twice.
BUDGET=${BUDGET:-290}; source .carry/common.sh
A=./kdtree-vk.43
L="$S/dragon_vrip.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz"
C=""; for c in balanced balanced,trace=f64wide balanced,trace=ff balanced,trace=wide balanced,trace=f64wide balanced; do C="$C --config $c"; done
run 100 $A bench $L --no-cpu --repeat 10 --verify-size 16 $C --json $R/wide_large.json > $R/wide_large.md 2>&1
echo "wide large rc=$?" >> $R/bench_rc.txt; save
run 40 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/wide_small.json > $R/wide_small.md 2>&1
echo "wide small rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,big-subtree balanced balanced,big-subtree; do C="$C --config $c"; done
run 30 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/big_small.json > $R/big_small.md 2>&1
echo "big small rc=$?" >> $R/bench_rc.txt; save
run 50 $A bench $L --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/big_large.json > $R/big_large.md 2>&1
echo "big large rc=$?" >> $R/bench_rc.txt; save
C=""; for c in balanced balanced,light-barriers balanced balanced,light-barriers; do C="$C --config $c"; done
run 25 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/lb_small.json > $R/lb_small.md 2>&1
echo "lb small rc=$?" >> $R/bench_rc.txt; save
run 45 $A bench $L --no-cpu --no-anchors --repeat 10 --verify-size 16 $C --json $R/lb_large.json > $R/lb_large.md 2>&1
echo "lb large rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py wl=$R/wide_large.json ws=$R/wide_small.json | cut -c1-18,46-58,104-160
python3 rows.py gs=$R/big_small.json gl=$R/big_large.json | cut -c1-110
python3 rows.py bs=$R/lb_small.json bl=$R/lb_large.json | cut -c1-110
