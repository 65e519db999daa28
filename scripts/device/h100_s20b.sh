#!/bin/bash
# Nineteenth session, third run (about 3 minutes): `kdtree-vk.33` (f4ef230), which scenes the
# subtree pass and the counting mid kernel pay on (res2 in the second run: subtree -21%, mid-count
# -12%): the large scenes and the small ones with each, both, and neither (shipped); `stats` of the
# teapot with the subtree pass (its 1.9 ms subtree phase).
BUDGET=${BUDGET:-240}; source .carry/common.sh
A=./kdtree-vk.33
L="$S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/dragon_vrip.obj.gz"
SM="$S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz"
C=""; for c in balanced balanced,subtree balanced,mid-count balanced,subtree,mid-count balanced,no-subtree; do C="$C --config $c"; done
run 100 $A bench $L --no-cpu --no-anchors --repeat 10 --verify-size 8 $C --json $R/large.json > $R/large.md 2>&1
echo "large rc=$?" >> $R/bench_rc.txt; save
run 60 $A bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 $C --json $R/small.json > $R/small.md 2>&1
echo "small rc=$?" >> $R/bench_rc.txt; save
run 20 $A stats $S/teapot.obj.gz --config balanced,subtree > $R/teapot_stats.txt 2>&1 || run 20 $A stats $S/teapot.obj.gz > $R/teapot_stats.txt 2>&1
save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py l=$R/large.json s=$R/small.json
