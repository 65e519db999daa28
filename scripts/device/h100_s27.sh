#!/bin/bash
# Twenty-fifth session, run 1 (about 5 minutes): (a) issue 18, `trace=f64refill` / `trace=refill`
# (binary `.59` = branch `exp/trace-refill`, 698d49d) against the shipped f64 kernel and
# `trace=ff`, the shipped row first and last (the prediction is h100_s26.sh's: the diffuse rays
# -10 to -25%, shadow and primary -0 to -10%, or slower where the meetings cost); (b) issue 19,
# where the subtree pass goes (`.60` = main with timestamps after the subtree pass's counting pass
# and after its placement): `stats` of the large scenes and suzanne.
BUDGET=${BUDGET:-400}; source .carry/common.sh
A=./kdtree-vk.59
$A kernel-stats 2>&1 | grep -E "^trace_(leaf|ff|refill|f64_refill)" | cut -c1-60 > $R/regs.txt
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz"
SM="$S/suzanne.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz"
large_small rf 120 70 balanced balanced,trace=f64refill balanced,trace=ff balanced,trace=refill balanced,trace=f64refill balanced
for sc in dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny suzanne; do
  run 40 ./kdtree-vk.60 stats $S/$sc.obj.gz > $R/stats_$sc.txt 2>&1; echo "stats $sc rc=$?" >> $R/bench_rc.txt
done; save
cat $R/device.txt $R/regs.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/rf_large.json s=$R/rf_small.json | cut -c1-18,25-50,104-175
for sc in dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny suzanne; do
  echo "$sc: $(grep -E '^build|phases|^  levels|empty' $R/stats_$sc.txt | tr -s ' ' | tr '\n' '|')"
done
