#!/bin/bash
# Twenty-third session, ninth run (about 3 minutes): the final table with `kdtree-vk.49` (the
# shipped defaults of c3cb927: light barriers, the level end reading the state once, the rebuilds' own warm-up): every shared scene and the embedded one with
# the CPU reference (the SAH ratio) and the driver's BVH, one bench per scene.
BUDGET=${BUDGET:-260}; source .carry/common.sh
BIN=./kdtree-vk.49 all_scenes balanced
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py a=$R/all.json
