#!/bin/bash
# Ready for the next session (not yet run; about 3 minutes): issue 18, each subgroup tracing a
# batch of 4 rays a lane, a lane that finishes taking the batch's next ray (`trace=f64refill`
# against the shipped f64 kernel, `trace=refill` against `trace=ff`, in one bench, the shipped row
# first and last). Build the release binary of branch `exp/trace-refill` (fff3d53 and the review
# after it; off main until measured: its loop is a near-copy of kdtree_trace.glsl's) as
# `.carry/kdtree-vk.59`. Prediction: the diffuse rays (lane use 0.38-0.47) -10 to -25%, shadow and
# primary rays (0.62-0.75) -0 to -10%, or slower where the meetings' subgroup sums cost more than
# the idle lanes (the twenty-fourth session's `trace=steal` lost 5-11% to its meetings).
BUDGET=${BUDGET:-230}; source .carry/common.sh
A=./kdtree-vk.59
$A kernel-stats 2>&1 | grep -E "^trace_(leaf|ff|refill|f64_refill)" | cut -c1-60 > $R/regs.txt
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
SM="$S/suzanne.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz"
large_small rf 120 70 balanced balanced,trace=f64refill balanced,trace=ff balanced,trace=refill balanced,trace=f64refill balanced
cat $R/device.txt $R/regs.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/rf_large.json s=$R/rf_small.json | cut -c1-18,25-50,104-175
