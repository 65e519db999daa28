#!/bin/bash
# Twenty-third session, fourth run (about 1.5 minutes): the dragon's row of the final table again
# (in h100_s24c.sh its build times spread from 8.7 to 30 ms, median 15.6: disturbed), with the CPU
# reference and the driver's BVH, 10 repeats as before.
BUDGET=${BUDGET:-150}; source .carry/common.sh
SCENES=dragon_vrip BIN=./kdtree-vk.46 all_scenes balanced
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py a=$R/all.json
