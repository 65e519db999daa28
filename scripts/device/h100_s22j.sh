#!/bin/bash
# Twenty-first session, eleventh run (about 3 minutes): the final table with `kdtree-vk.41`
# (the shipped defaults of dcbe9c4: leaves of up to 8, the subtree pass for every scene, the mid
# kernel at 256 threads): every shared scene and the embedded one with the CPU reference (the SAH
# ratio) and the driver's BVH, one bench per scene.
BUDGET=${BUDGET:-200}; source .carry/common.sh
BIN=./kdtree-vk.41 all_scenes balanced
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py a=$R/all.json
