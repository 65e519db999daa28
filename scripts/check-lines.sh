#!/usr/bin/env bash
# Fails if any source line is longer than 120 columns (rustfmt keeps code within it, but not long
# string literals or comments; the GLSL has no formatter). Rust, GLSL and the manifests.
set -euo pipefail
cd "$(dirname "$0")/.."
long=$(git ls-files '*.rs' '*.glsl' '*.comp' '*.rgen' '*.rmiss' '*.rchit' 'Cargo.toml' 'rustfmt.toml' | xargs awk 'length > 120 { print FILENAME ":" FNR ": " length " columns" }')
if [ -n "$long" ]; then
  echo "lines over 120 columns:" >&2
  echo "$long" >&2
  exit 1
fi
