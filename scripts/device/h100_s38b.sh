#!/bin/bash
# The short form of h100_s38.sh for a session with little device time left (about 6 minutes, its
# first round 3): `.91` = main, `.92` = heavy-bins, `.93` = split-reduce, `.97` = bucket-scan,
# `.98` = st-lean, `.99` = mid-spread, `.9c` = the five together (each its own process, `balanced` and `balanced,phase-ts`),
# the `.96` clock profile of the dragon and sponza, then the six again. No driver rows: the ratios
# between binaries of one run only.
# Predictions: h100_s38.sh's header.
BUDGET=${BUDGET:-360}; source .carry/common.sh
SC="dragon_vrip dragon_vrip_res2 sponza_dabrovic stanford-bunny teapot suzanne"
sc=""; for s in $SC; do sc="$sc $S/$s.obj.gz"; done
# (the GPU's clocks up before the first timed process: the twenty-seventh session's first series
# ran at a cold start)
run 20 ./kdtree-vk.91 bench $S/dragon_vrip_res2.obj.gz --no-cpu --no-anchors --repeat 5 > /dev/null 2>&1
b() { run 60 ./kdtree-vk.$1 bench $sc --no-cpu --no-anchors --repeat 10 --verify-size 16 \
  --config balanced --config balanced,phase-ts \
  --json $R/st$1.$2.json > /dev/null 2>&1; echo "$1 rc=$?" >> $R/bench_rc.txt; save; }
b 91 1
b 9c 1
b 92 2
b 93 3
b 97 4
b 98 4
b 99 4
for s in dragon_vrip sponza_dabrovic; do
  run 40 env KDTREE_ST_CLOCK=1 ./kdtree-vk.96 stats $S/$s.obj.gz > $R/clock.$s.txt 2>&1; done; save
b 91 5
b 9c 5
b 92 6
b 93 7
b 97 8
b 98 8
b 99 8
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
grep -H -E "clock|count [0-9]" $R/clock.*.txt | cut -c1-200
python3 phases.py $R
