#!/bin/bash
# Twenty-third session, tenth run (about 2.5 minutes): emit's atomics one a subgroup
# (`kdtree-vk.50`) against `.49` (c3cb927), each its own process, alternating twice, every scene
# but the Cornell box.
BUDGET=${BUDGET:-230}; source .carry/common.sh
alternate 49 50 50 e $S/suzanne.obj.gz $S/CornellBox-Sphere.obj.gz $S/teapot.obj.gz $S/stanford-bunny.obj.gz $S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/dragon_vrip.obj.gz --no-cpu --no-anchors --repeat 10 --verify-size 8 --config balanced
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/e*.json; do python3 rows.py $(basename $f .json)=$f | cut -c1-90; done
