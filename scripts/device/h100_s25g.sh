#!/bin/bash
# Twenty-fourth session, the final table (about 5 minutes): `kdtree-vk.58` (no empty-side bonus in
# the SAH, the CPU reference's too) on every shared scene and the embedded one with the CPU
# reference (the SAH ratio) and the driver's BVH, one bench per scene; beside the shipped row the
# old default (`bonus=0.5`, pbrt's) in the same bench.
BUDGET=${BUDGET:-400}; source .carry/common.sh
BIN=./kdtree-vk.58 LIMX=17 all_scenes balanced balanced,bonus=0.5
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py a=$R/all.json | cut -c1-18,25-68,104-175
