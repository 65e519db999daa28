#!/bin/bash
# Twenty-third session, eighth run (about 3 minutes): the level's end reading the state once
# (`kdtree-vk.49`) against `.48` (51ed9b8), each its own process, alternating twice, every scene
# but the Cornell box; then `stats` of suzanne (the per-level phases) with each.
BUDGET=${BUDGET:-230}; source .carry/common.sh
alternate 48 49 50 e $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced
for b in 48 49; do run 20 ./kdtree-vk.$b stats $S/suzanne.obj.gz > $R/stats$b.txt 2>&1; done; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/e*.json; do python3 rows.py $(basename $f .json)=$f | cut -c1-90; done
grep -E "phases|level  [0-9]:" $R/stats48.txt $R/stats49.txt | cut -c1-200 | head -12
