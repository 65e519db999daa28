#!/bin/bash
# The thirty-first session's last-budget run (about 80 s, BUDGET=80): h100_s41.sh cut to what
# tells whether the clock warm-up works. `.c0` = this session's main, `.b0` = 48b3ab6 (as
# h100_s41.sh). Each its own process, the dragon first: `.c0` with the driver's rows (its first
# series predicted at its later series' time, `clock_ratio` <= 1.02), `.b0` (predicted disturbed
# as in run 1: 5.3-6.6 ms against 4.7), `.c0 --no-clock-warmup` (predicted disturbed again), then
# `.c0` on the teapot and suzanne with the driver's rows.
BUDGET=${BUDGET:-80}; source .carry/common.sh
nvidia-smi --query-gpu=timestamp,clocks.sm,utilization.gpu --format=csv -lms 100 > $R/smi.csv 2>&1 &
SMI=$!
d() { run 30 ./kdtree-vk.$1 bench $S/dragon_vrip.obj.gz --no-cpu $3 --repeat 10 --verify-size 16 \
  --config balanced --config balanced --json $R/d$2.json > $R/d$2.log 2>&1
  echo "d$2 rc=$? $(date +%T.%N)" >> $R/bench_rc.txt; save; }
d c0 c0 ""
d b0 b0 --no-anchors
d c0 cold "--no-anchors --no-clock-warmup"
run 25 ./kdtree-vk.c0 bench $S/teapot.obj.gz $S/suzanne.obj.gz --no-cpu --repeat 10 --verify-size 16 \
  --config balanced --config balanced --json $R/small.json > $R/small.log 2>&1
echo "small rc=$? $(date +%T.%N)" >> $R/bench_rc.txt
kill $SMI 2>/dev/null; save
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
python3 rows.py c0=$R/dc0.json b0=$R/db0.json cold=$R/dcold.json small=$R/small.json | cut -c1-130
awk -F', ' 'NR > 1 && NR % 5 == 0 { print $1, $2, $3 }' $R/smi.csv | cut -c12- | paste - - - - | head -30
