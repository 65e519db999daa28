#!/usr/bin/env bash
# Merges the distribution's shaderc, glslang and SPIRV-Tools static archives into one
# libshaderc_combined.a in DIR (default target/shaderc-system), the file the shaderc crate links
# when SHADERC_LIB_DIR names DIR. Debian's libshaderc_combined.a holds only shaderc's own objects
# and its libshaderc.so leaves glslang's and SPIRV-Tools' symbols undefined, so neither links alone.
# Exits 1 (and the build compiles shaderc from source) where a library is missing.
# Debian/Ubuntu packages: libshaderc-dev glslang-dev spirv-tools.
set -euo pipefail
dir=${1:-target/shaderc-system}
multiarch=$(gcc -print-multiarch 2>/dev/null || echo x86_64-linux-gnu)
libs=()
for name in shaderc_combined glslang MachineIndependent OSDependent OGLCompiler GenericCodeGen HLSL SPIRV \
  SPIRV-Tools-opt SPIRV-Tools glslang-default-resource-limits; do
  found=""
  for d in /usr/lib/$multiarch /usr/lib /usr/local/lib; do
    [ -f "$d/lib$name.a" ] && { found="$d/lib$name.a"; break; }
  done
  # (glslang 12, Debian 12's, has OGLCompiler and HLSL; newer ones fold these, MachineIndependent,
  # OSDependent and GenericCodeGen into libglslang.a)
  if [ -z "$found" ]; then
    case $name in MachineIndependent|OSDependent|OGLCompiler|GenericCodeGen|HLSL) continue ;; esac
    echo "shaderc-system: lib$name.a not found" >&2
    exit 1
  fi
  libs+=("$found")
done
mkdir -p "$dir"
{
  echo "create $dir/libshaderc_combined.a.tmp"
  for l in "${libs[@]}"; do echo "addlib $l"; done
  echo "save"
  echo "end"
} | ar -M
mv "$dir/libshaderc_combined.a.tmp" "$dir/libshaderc_combined.a"
echo "shaderc-system: $dir/libshaderc_combined.a from ${#libs[@]} archives"
