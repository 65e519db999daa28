#!/bin/bash
# h100_s55i.sh (thirty-sixth session, the last run; about 260 s, BUDGET=300): the session's final
# code on every shared scene and the embedded one with the driver's rows, `balanced` twice a
# scene (the second series counts: a process's first is disturbed), for issue 18's and 19's
# tables. Build: `scripts/device/prepare.sh h100_s55i.sh n8=HEAD` (SCENES: all eight).
# Predictions (runs 2, 3, 5-8): the dragon 4.93-5.00 ms, res2 2.00-2.02, sponza 1.57, the bunny
# 1.05-1.07 (unchanged: no ranked level there), the teapot 0.50-0.51, suzanne 0.35-0.36, the
# Cornell sphere 0.43, the Cornell box 0.12; traces as run 2.
BUDGET=${BUDGET:-300}; source .carry/common.sh
for sc in dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne CornellBox-Sphere CornellBox-Original default; do
  p=$S/$sc.obj.gz; [ $sc = default ] && p=default
  lim=25; case $sc in dragon_vrip) lim=60;; sponza*|*res2) lim=35;; esac
  run $lim ./kdtree-vk.n8 bench $p --no-cpu --repeat 10 --verify-size 16 --config balanced --config balanced \
    --json $R/f_$sc.json > $R/f_$sc.log 2>&1; echo "$sc rc=$?" >> $R/bench_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for sc in dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne CornellBox-Sphere CornellBox-Original default; do
  python3 rows.py $sc=$R/f_$sc.json; done | cut -c1-150
