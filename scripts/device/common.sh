# common.sh: sourced by the device scripts (from the repository root on the device machine): the
# Vulkan loader from .gl, the binaries from .carry/bin.tar.xz, the NVIDIA driver, a time budget of BUDGET seconds, and
#   run LIMIT CMD...   CMD with a timeout of at most LIMIT s and what is left of the budget
#   save               tars $OUT/r into $OUT/run.tar.gz (a run cut short keeps what it did)
#   all_scenes CONFIG...   one bench per shared scene (and the embedded one) with the CPU reference
#                          and the driver's BVH, merged into $R/all.json and plotted to $OUT/all.png
#                          (each scene's time limit times LIMX/10; SCENES: which, in what order;
#                          EXTRA: more bench flags)
#   table FILE...          one short line per row of the JSON files in $R (all.json: the large scenes)
#   large_small TAG LIM_L LIM_S CONFIG...   `$A bench` of the scenes $L (at most LIM_L s), then of $SM
#                          (LIM_S s), every CONFIG in each (--no-cpu --no-anchors --repeat 10
#                          --verify-size ${VS:-16}), into $R/TAG_large.json and $R/TAG_small.json
#   alternate OLD NEW LIMIT TAG ARGS...   `bench ARGS` with ./kdtree-vk.OLD, .NEW, .OLD, .NEW, each its
#                          own process (IDLE=N: after N s of an idle GPU), into $R/TAG<binary>.<1-4>.json
#   alt_rows TAG OLD NEW   rows.py's lines of `alternate OLD NEW LIMIT TAG ...`'s four files, each
#                          tagged BINARY.RUN
#   per_scene TAG BIN CONFIG...   `./kdtree-vk.BIN bench` of each scene in PS (default: the dragon,
#                          res2, sponza), one process each, with the driver's rows (--no-cpu
#                          --repeat 10 --verify-size 16), into $R/TAG_SCENE.json / .md / .err
#                          (at most 45 s a scene, the dragon 60)
#   test_bins              unpacks .carry/tests (the stripped test binaries, xz) and puts the
#                          test-hooks kdtree-vk where they look for it (their build's target
#                          directory, /work/tgt-hooks, and /work/main/target)
#   run_tests LIMIT NAME...   each test binary NAME (at most LIMIT s) into $R/NAME.log, its rc
#                          into $R/bench_rc.txt
# (rows.py, beside it: one line a row of bench JSON files, TAG=FILE each, for the summaries)
# It leaves the shell in .carry with S=scenes, R=$OUT/r and the device's name in $R/device.txt.
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
# the binaries travel packed (the carried tree must stay under 64 MiB)
[ -f .carry/bin.tar.xz ] && tar xJf .carry/bin.tar.xz -C .carry
export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
export KDTREE_SCENES=$PWD/.carry/scenes KDTREE_REQUIRE_GPU=1
BUDGET=${BUDGET:-300}
save() { (cd $OUT && tar czf run.tar.gz r); }
cd .carry; S=scenes; R=$OUT/r; mkdir -p $R
# seconds left, capped at $1
left() { local l=$((BUDGET - SECONDS)); [ $l -gt $1 ] && l=$1; echo $l; }
run() { local t=$(left $1); shift; [ $t -lt 10 ] && { echo "skipped (time): $*" >> $R/skipped.txt; return 1; }; timeout $t "$@"; }
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm --format=csv,noheader > $R/device.txt
all_scenes() {
  local cf="" sc p lim
  for c in "$@"; do cf="$cf --config $c"; done
  for sc in ${SCENES:-dragon_vrip sponza_dabrovic dragon_vrip_res2 stanford-bunny teapot suzanne CornellBox-Original CornellBox-Sphere default}; do
    p=$S/$sc.obj.gz; [ $sc = default ] && p=default
    lim=25; case $sc in sponza*|*res2) lim=40;; dragon_vrip) lim=70;; esac; lim=$((lim * ${LIMX:-10} / 10))
    run $lim ${BIN:-./kdtree-vk} bench $p $cf --repeat 10 ${EXTRA:-} --json $R/all_$sc.json > $R/all_$sc.md 2>/dev/null
    echo "$sc rc=$?" >> $R/bench_rc.txt; save
  done
  python3 -c "
import json, glob
rows = []
for f in sorted(glob.glob('$R/all_*.json')): rows += json.load(open(f))
json.dump(rows, open('$R/all.json', 'w'), indent=1)
"
  ./kdtree-vk plot $R/all.json --out $OUT/all.png > /dev/null 2>&1
}
table() {
  python3 - $R "$@" <<'PY'
import json, sys
o = sys.argv[1]
for f in sys.argv[2:]:
    try: rows = json.load(open(o + '/' + f))
    except Exception as e: print(f, 'missing', e); continue
    for r in rows:
        if f == 'all.json' and r['scene'] not in ('dragon_vrip.obj.gz', 'sponza_dabrovic.obj.gz', 'dragon_vrip_res2.obj.gz'): continue
        sr = r.get('sah_ratio'); sr = ('%.4f' % sr) if isinstance(sr, float) else '-'
        print('%-3s %-10s %-34s %8.3f sp %6.3f cl %5.3f sc %5.3f sub %5.3f sah %-6s prim %.3f sh %.3f mm %d tti %.2f' % (f[:3], r['scene'][:10], r['config'].replace('balanced,mid=256,wg=512,mwg=128', 'A')[:34], r['build_ms_median'], r.get('split_ms') or 0, r.get('classify_ms') or 0, r.get('scan_ms') or 0, r.get('subtree_ms') or 0, sr, r['trace_primary_ms'], r['trace_shadow_ms'], r['mismatches'], r['time_to_image_ms']))
PY
}
alternate() {
  local old=$1 new=$2 lim=$3 tag=$4 b i=0; shift 4
  for b in $old $new $old $new; do
    i=$((i + 1))
    [ -n "${IDLE:-}" ] && sleep "$IDLE"
    run "$lim" ./kdtree-vk.$b bench "$@" --json $R/$tag$b.$i.json > /dev/null 2>&1
    echo "$b rc=$?" >> $R/bench_rc.txt; save
  done
}
large_small() {
  local tag=$1 ll=$2 lsm=$3 c cf="" part sc lim; shift 3
  for c in "$@"; do cf="$cf --config $c"; done
  for part in large small; do
    sc=$L; lim=$ll; [ $part = small ] && { sc=$SM; lim=$lsm; }
    run "$lim" $A bench $sc --no-cpu --no-anchors --repeat 10 --verify-size ${VS:-16} $cf \
      --json $R/${tag}_$part.json > $R/${tag}_$part.md 2>&1
    echo "$tag $part rc=$?" >> $R/bench_rc.txt; save
  done
}
# alt_bench LIMIT BINARY...   `bench` of the scenes named in SC (names in $S, without .obj.gz)
#                          with `balanced` and `balanced,phase-ts` (EXTRA: the flags beside
#                          --repeat 10 --verify-size 16, --no-cpu --no-anchors by default;
#                          XCFG_<binary>: one more --config for that binary) by ./kdtree-vk.B for
#                          each B in turn, each its own process, into $R/stB.<i>.json (phases.py,
#                          beside it, prints them)
alt_bench() {
  local lim=$1 sc="" s b x i=0; shift
  for s in $SC; do sc="$sc $S/$s.obj.gz"; done
  for b in "$@"; do
    i=$((i + 1)); x=XCFG_$b
    run "$lim" ./kdtree-vk.$b bench $sc ${EXTRA:---no-cpu --no-anchors} --repeat 10 --verify-size 16 \
      --config balanced --config balanced,phase-ts ${!x:+--config ${!x}} --json $R/st$b.$i.json > /dev/null 2>&1
    echo "$b rc=$?" >> $R/bench_rc.txt; save
  done
}
alt_rows() {
  local tag=$1 old=$2 new=$3 b i=0 args=()
  for b in $old $new $old $new; do i=$((i + 1)); args+=("$b.$i=$R/$tag$b.$i.json"); done
  python3 rows.py "${args[@]}" | cut -c1-210
}
per_scene() {
  local tag=$1 bin=$2 c cf="" sc lim; shift 2
  for c in "$@"; do cf="$cf --config $c"; done
  for sc in ${PS:-dragon_vrip sponza_dabrovic dragon_vrip_res2}; do
    lim=45; [ $sc = dragon_vrip ] && lim=60
    run $lim ./kdtree-vk.$bin bench $S/$sc.obj.gz --no-cpu --repeat 10 --verify-size 16 $cf \
      --json $R/${tag}_$sc.json > $R/${tag}_$sc.md 2> $R/${tag}_$sc.err
    echo "$sc rc=$?" >> $R/bench_rc.txt; save
  done
}
test_bins() {
  (cd tests && for f in *.xz; do unxz -f $f; done && chmod +x *)
  local d
  for d in /work/main/target /work/tgt-hooks; do mkdir -p $d/release && cp tests/kdtree-vk $d/release/kdtree-vk; done
}
run_tests() {
  local lim=$1 t; shift
  for t in "$@"; do
    run $lim ./tests/$t > $R/$t.log 2>&1; echo "$t rc=$?" >> $R/bench_rc.txt; save
  done
}
