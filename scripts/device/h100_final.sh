#!/bin/bash
# Full device run, within one call's 600 s (each step is skipped or cut short when the budget of
# BUDGET seconds runs low; everything lands in $OUT/run.tar.gz, a short table is printed last):
# the builder variants and earlier binaries first (the comparison that matters most), then per-level
# stats of the dragon; earlier binaries (kdtree-vk.old: the start, kdtree-vk.head:
# the session's start, kdtree-vk.conc: an intermediate commit) against this one on the three large
# scenes, same run; `bench` of every shared scene with the driver's BVH anchors and the CPU
# reference (one bench per scene, merged and plotted); the ablation configurations; the procedural
# scaling; the GPU tests.
BUDGET=${BUDGET:-300}; source .carry/common.sh
BIG="$S/sponza_dabrovic.obj.gz $S/dragon_vrip_res2.obj.gz $S/dragon_vrip.obj.gz"
NEW="--config balanced --config balanced,mid=256 --config balanced,lookback --config balanced,subtree --config balanced,subtree,mid=256 --config balanced,subtree,mid=256,lookback --config balanced,tiny=32,mid=256,lookback"
run 60 ./kdtree-vk bench $BIG --no-cpu --no-anchors --repeat 10 --verify-size 0 $NEW --json $R/new.json > $R/new.md 2>&1; save
for b in head old; do [ -x ./kdtree-vk.$b ] || continue
  run 40 ./kdtree-vk.$b bench $BIG --no-cpu --no-anchors --repeat 10 --verify-size 0 > $R/$b.md 2>&1; save
done
run 40 ./kdtree-vk stats $S/dragon_vrip.obj.gz --warmup 20 > $R/stats_dragon.txt 2>&1; save
run 40 ./kdtree-vk stats $S/dragon_vrip.obj.gz --warmup 20 --config balanced,subtree,mid=256,lookback > $R/stats_dragon_subtree_mid_lb.txt 2>&1; save
all_scenes balanced balanced,subtree,mid=256 quality fast
AB="--config balanced --config balanced,subtree --config balanced,tiny=32 --config balanced,no-small-path --config balanced,no-zero-skip --config balanced,no-empty-cut --config balanced,no-shadow-skip --config balanced,no-any-hit"
run 50 ./kdtree-vk bench $S/dragon_vrip.obj.gz $AB --no-cpu --no-anchors --repeat 10 --verify-size 32 --json $R/abl.json > $R/abl.md 2>&1
run 60 ./kdtree-vk bench terrain:100000 terrain:1000000 terrain:4000000 terrain:10000000 --no-cpu --no-anchors --repeat 3 --verify-size 32 --json $R/terrain.json > $R/terrain.md 2>&1
for t in gpu_build build_kernels gpu; do
  run 200 ./tests/$t --test-threads 4 > $R/test_$t.txt 2>&1; echo "$t rc=$?" >> $R/tests.txt
done
(cd $OUT && tar czf run.tar.gz r)
cat $R/device.txt $R/tests.txt $R/bench_rc.txt $R/skipped.txt 2>/dev/null | tr '\n' ' '; echo; grep -E "build |phases|empty" $R/stats_dragon*.txt
for b in old head conc new; do [ -f $R/$b.md ] && { echo "== $b"; grep "^| [a-z]" $R/$b.md | grep -v "^| scene" | cut -d'|' -f2,3,5 | cut -c1-90; }; done
table new.json all.json abl.json terrain.json
