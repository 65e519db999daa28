#!/bin/bash
# The thirty-third session's fifth run (about 150 s, BUDGET=200): b470fa2 (`.n3`: the subtree
# counting pass scanning the roots' counts and placing the subtrees where the list holds at most
# 4096 roots) first on the dragon with the driver's rows (issue 19's Must 1 on the final code, in
# the machine's first process), then against 2f8461e (`.n2`) alternating on the small scenes,
# and `no-fold` beside `balanced` in one process.
# Build: `scripts/device/prepare.sh h100_s49.sh n2=2f8461e n3=HEAD` (all eight scenes).
# Predictions (run 4, `.n2`: the teapot 0.601-0.605 ms, suzanne 0.441-0.444, the Cornell sphere
# 0.502-0.503, the Cornell box 0.131-0.134): the fold takes 8-12 us off each (two dispatches,
# two light barriers and subtree_end's thread): the teapot 0.59, suzanne 0.43, the sphere
# 0.49-0.495, the Cornell box 0.12-0.125; the dragon, the bunny and larger unchanged (more than
# 4096 roots: no fold), the dragon 4.89-4.95.
BUDGET=${BUDGET:-200}; source .carry/common.sh
SM="$S/teapot.obj.gz $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/CornellBox-Original.obj.gz"
run 50 ./kdtree-vk.n3 bench $S/dragon_vrip.obj.gz --no-cpu --repeat 10 --verify-size 16 --config balanced \
  --config balanced --json $R/dragon.json > $R/dragon.log 2>&1; echo "dragon rc=$?" >> $R/bench_rc.txt; save
i=0
for b in n2 n3 n2 n3; do
  i=$((i + 1))
  run 25 ./kdtree-vk.$b bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced \
    --config balanced --json $R/alt$i.json > $R/alt$i.log 2>&1; echo "alt $b rc=$?" >> $R/bench_rc.txt; save
done
run 30 ./kdtree-vk.n3 bench $SM --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced \
  --config balanced,no-fold --config balanced --config balanced,no-fold --json $R/fold.json > $R/fold.log 2>&1
echo "fold rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py dragon=$R/dragon.json | cut -c1-150
python3 rows.py a1n2=$R/alt1.json a2n3=$R/alt2.json a3n2=$R/alt3.json a4n3=$R/alt4.json fold=$R/fold.json | cut -c1-76
