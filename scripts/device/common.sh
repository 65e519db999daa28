# common.sh: sourced by the device scripts (from the repository root on the device machine): the
# Vulkan loader from .gl, the NVIDIA driver, a time budget of BUDGET seconds, and
#   run LIMIT CMD...   CMD with a timeout of at most LIMIT s and what is left of the budget
#   save               tars $OUT/r into $OUT/run.tar.gz (a run cut short keeps what it did)
# It leaves the shell in .carry with S=scenes, R=$OUT/r and the device's name in $R/device.txt.
for f in .gl/*.deb; do dpkg -x $f /; done; ldconfig
export VK_DRIVER_FILES=/usr/local/nvidia/share/vulkan/icd.d/nvidia_icd.json
export KDTREE_SCENES=$PWD/.carry/scenes KDTREE_REQUIRE_GPU=1
BUDGET=${BUDGET:-300}
save() { (cd $OUT && tar czf run.tar.gz r); }
cd .carry; S=scenes; R=$OUT/r; mkdir -p $R
# seconds left, capped at $1
left() { local l=$((BUDGET - SECONDS)); [ $l -gt $1 ] && l=$1; echo $l; }
run() { local t=$(left $1); shift; [ $t -lt 10 ] && { echo "skipped (time): $*" >> $R/skipped.txt; return 1; }; timeout $t "$@"; }
nvidia-smi --query-gpu=name,driver_version,clocks.sm,clocks.max.sm --format=csv,noheader > $R/device.txt
