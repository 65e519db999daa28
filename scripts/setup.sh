#!/usr/bin/env bash
# Installs what building and testing kdtree-vk needs on Debian/Ubuntu: the Vulkan loader, Mesa's
# lavapipe (a CPU Vulkan driver, so no GPU is required), the Khronos validation layer, the
# distribution's shaderc, glslang and SPIRV-Tools (merged into target/shaderc-system, which
# .cargo/config.toml points the shaderc crate at: the first build then takes about two minutes
# instead of about nine), and what shaderc's build from source needs where that fails (cmake, ninja,
# python3, git, a C++ compiler). Idempotent.
set -euo pipefail
cd "$(dirname "$0")/.."
pkgs=(libvulkan1 mesa-vulkan-drivers vulkan-validationlayers libshaderc-dev glslang-dev spirv-tools
  cmake ninja-build python3 git g++ pkg-config binutils)
missing=()
for p in "${pkgs[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  export DEBIAN_FRONTEND=noninteractive
  $SUDO apt-get update -qq
  $SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
fi
if ! command -v cargo >/dev/null; then
  echo "cargo not found: install Rust 1.87 or newer (https://rustup.rs), then run this again" >&2
  exit 1
fi
if [ -f target/shaderc-system/libshaderc_combined.a ] || scripts/shaderc-system.sh target/shaderc-system; then
  echo "setup: shaderc from the system packages (target/shaderc-system)"
else
  echo "setup: no system shaderc; the first build compiles shaderc from source (about 7 minutes on 2 cores)"
fi
