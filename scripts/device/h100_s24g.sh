#!/bin/bash
# Twenty-third session, seventh run (about 1.5 minutes): the rebuilds' own warm-up (`kdtree-vk.48`: the timed builds' capacities) against
# the fresh builds only (`.46`), each its own process after 5 s
# of an idle GPU, alternating twice: the dragon, two `balanced` rows each (the first row of a
# process was seen at up to 3x the second's median).
BUDGET=${BUDGET:-150}; source .carry/common.sh
for b in 46 48 46 48; do
  sleep 5
  run 30 ./kdtree-vk.$b bench $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced --json $R/w$b.$SECONDS.json > /dev/null 2>&1
  echo "$b rc=$?" >> $R/bench_rc.txt
done
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/w*.json; do python3 rows.py $(basename $f .json)=$f | cut -c1-80; done
