#!/bin/bash
# For the next session (about 3 minutes): does the split kernels' register sort (6f4b250) pay on
# the dragon? The thirteenth session's run had res2 6% faster without it (`.22r`) but dragon
# medians too noisy to say. `.23` (a59abb0, with it) and `.22r` (743275d, without it) alternate,
# twice, 15 repeats each; then every shared scene of at most 10k triangles under `stats` with
# `.23` (per-level phases). One line a row last.
BUDGET=${BUDGET:-200}; source .carry/common.sh
for i in 1 2; do
  for b in 23 22r; do
    run 45 ./kdtree-vk.$b bench $S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz --no-cpu --no-anchors \
      --repeat 15 --verify-size 8 --json $R/d_${b}_$i.json > /dev/null 2>&1; save
  done
done
for sc in CornellBox-Sphere suzanne teapot; do run 20 ./kdtree-vk.23 stats $S/$sc.obj.gz > $R/stats_$sc.txt 2>&1; done; save
cat $R/device.txt $R/skipped.txt 2>/dev/null; grep -h "^build\|phases" $R/stats_*.txt
python3 rows.py $(for i in 1 2; do for b in 23 22r; do echo "$i-$b=$R/d_${b}_$i.json"; done; done)
