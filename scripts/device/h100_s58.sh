#!/bin/bash
# h100_s58.sh (thirty-seventh session, about 400 s, BUDGET=540): (1) Must 3's 10M terrain, whose
# ms per million were 5.76 in h100_s56 (e71943e) and 6.98 in h100_s57 (8ee4f14: every phase +21%,
# the same tree): the two binaries alternated, each its own process, with the GPU's clocks sampled
# (nvidia-smi every 200 ms) to say whether the change is the code, the process or the clocks.
# (2) The small scenes at the final code with the driver's rows, two processes (Must 2's 0.5 ms).
# (3) The test binaries not run on the H100 since 8ee4f14: embed (its examples in .carry/examples,
# the animation test skipped: it needs the validation layer, absent there), build_kernels, gpu,
# robustness, instances, threads, cli (which runs the binary at its build path).
# Prepare: `scripts/device/prepare.sh h100_s58.sh o=e71943e n=HEAD` with SCENES set to all eight
# (and the Cornell boxes' .mtl), then the test binaries stripped and xz'd into .carry/tests, the
# examples into .carry/examples, the test-hooks kdtree-vk as .carry/tests/kdtree-vk.
# Predictions: the fix changes only a paused build, so o and n alike; if the 10M row's +21% was
# the clocks, nvidia-smi shows the SM clock below 1980 MHz in the slow process. The teapot
# 0.49-0.51 ms. Every test passes.
BUDGET=${BUDGET:-540}; source .carry/common.sh
nvidia-smi --query-gpu=timestamp,clocks.sm,clocks.mem,power.draw,temperature.gpu,clocks_throttle_reasons.active \
  --format=csv -lms 200 > $R/smi.csv 2>&1 &
SMI=$!
alternate o n 70 t10 terrain:1000000 terrain:10000000 --no-cpu --no-anchors --repeat 5 --verify-size 16 \
  --width 960 --height 540
for i in 1 2; do
  BIN=./kdtree-vk.n LIMX=10 SCENES="teapot suzanne CornellBox-Sphere CornellBox-Original" all_scenes balanced
  mv $R/all.json $R/small$i.json
done
kill $SMI
(cd tests && for f in *.xz; do unxz -f $f; done && chmod +x *); unxz -f examples/embed.xz; chmod +x examples/embed
mkdir -p /work/main/target/release && cp tests/kdtree-vk /work/main/target/release/kdtree-vk
run 60 ./tests/embed --skip hundred_animated > $R/embed.log 2>&1; echo "embed rc=$?" >> $R/bench_rc.txt; save
for t in build_kernels gpu robustness instances threads cli; do
  run 70 ./tests/$t > $R/$t.log 2>&1; echo "$t rc=$?" >> $R/bench_rc.txt; save
done
cat $R/device.txt $R/skipped.txt $R/bench_rc.txt 2>/dev/null
for f in $R/*.log; do echo "$(basename $f): $(grep -hE 'test result' $f | head -1)"; grep -hE "FAILED|panicked" $f | head -3; done
python3 rows.py $(for f in $R/t10*.json; do echo $(basename $f .json)=$f; done) s1=$R/small1.json s2=$R/small2.json | cut -c1-150
python3 - $R <<'PY'
import csv, sys
rows = list(csv.reader(open(sys.argv[1] + '/smi.csv')))[1:]
sm = [int(r[1].split()[0]) for r in rows if len(r) > 2 and r[1].strip()[0].isdigit()]
print('smi samples', len(sm), 'sm MHz min/median/max', min(sm), sorted(sm)[len(sm)//2], max(sm))
PY
