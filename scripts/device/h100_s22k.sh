#!/bin/bash
# Twenty-first session, twelfth run (under a minute): per-level, per-pass GPU times of the shipped
# build (`kdtree-vk.41 stats`, a timestamp after each pass, after two warm-up builds) on suzanne,
# the teapot and sponza: where a small scene's levels spend their time, for the next session.
BUDGET=${BUDGET:-90}; source .carry/common.sh
for sc in suzanne teapot sponza_dabrovic; do
  run 25 ./kdtree-vk.41 stats $S/$sc.obj.gz --warmup 2 > $R/stats_$sc.txt 2>&1
  echo "$sc rc=$?" >> $R/bench_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for sc in suzanne teapot sponza_dabrovic; do grep -E "^build|phases|levels|level +[0-9]+:" $R/stats_$sc.txt | cut -c1-190; done
