#!/bin/bash
# Twenty-third session, seventh run (about 1.5 minutes): the rebuilds' own warm-up (`kdtree-vk.48`: the timed builds' capacities) against
# the fresh builds only (`.46`), each its own process after 5 s
# of an idle GPU, alternating twice: the dragon, two `balanced` rows each (the first row of a
# process was seen at up to 3x the second's median).
BUDGET=${BUDGET:-150}; source .carry/common.sh
IDLE=5 alternate 46 48 30 w $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced --config balanced
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/w*.json; do python3 rows.py $(basename $f .json)=$f | cut -c1-80; done
