#!/bin/bash
# Twenty-fourth session: the quality presets on the bonus-free trees (`kdtree-vk.58`: `fast` (16
# bins) and `high` (128) against `balanced` (64), with the CPU reference for the SAH ratio)
BUDGET=${BUDGET:-200}; source .carry/common.sh
A=./kdtree-vk.58
L="$S/dragon_vrip.obj.gz $S/dragon_vrip_res2.obj.gz $S/sponza_dabrovic.obj.gz $S/stanford-bunny.obj.gz"
C=""; for c in balanced fast high balanced; do C="$C --config $c"; done
run 150 $A bench $L --no-anchors --repeat 10 --verify-size 16 $C --json $R/preset.json > $R/preset.md 2>&1
echo "preset rc=$?" >> $R/bench_rc.txt; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py p=$R/preset.json | cut -c1-18,25-68,104-175
python3 -c "
import json
for r in json.load(open('$R/preset.json')): print(r['scene'][:12], r['config'], r.get('sah_ratio'))
"
