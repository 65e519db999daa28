#!/usr/bin/env bash
# Installs what building and testing kdtree-vk needs on Debian/Ubuntu: the Vulkan loader, Mesa's
# lavapipe (a CPU Vulkan driver, so no GPU is required), the Khronos validation layer, and the tools
# that shaderc's build-from-source needs (cmake, ninja, python3, a C++ compiler). Idempotent.
set -euo pipefail
pkgs=(libvulkan1 mesa-vulkan-drivers vulkan-validationlayers cmake ninja-build python3 g++ pkg-config)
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
  echo "cargo not found: install Rust 1.85 or newer (https://rustup.rs), then run this again" >&2
  exit 1
fi
