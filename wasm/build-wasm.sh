#!/usr/bin/env bash
# Builds packages/core/wasm/pendula.wasm from wasm/src with Debian's emscripten 3.1.6.
# A standalone module (no JS glue: ours is the TypeScript loader in packages/core/src/loader.ts).
# Reproducible: the same sources and emcc give the same bytes (no paths or dates are embedded).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
out="${1:-$here/../packages/core/wasm/pendula.wasm}"
mkdir -p "$(dirname "$out")"

# Every pdl_ function of pendula.h, from the header itself, so the list cannot drift.
exports=$(grep -oE '\bpdl_[A-Za-z_]+\(' "$here/include/pendula/pendula.h" | tr -d '(' | sort -u |
  sed 's/^/_/' | paste -sd, -)

cd "$here"
emcc -O3 -fno-exceptions -fno-rtti -ffp-contract=off -fno-math-errno -std=c++17 \
  --no-entry -sSTANDALONE_WASM -sMALLOC=emmalloc -sFILESYSTEM=0 -sALLOW_MEMORY_GROWTH=1 \
  -sINITIAL_MEMORY=1MB -sTOTAL_STACK=64KB -sERROR_ON_UNDEFINED_SYMBOLS=1 \
  -sEXPORTED_FUNCTIONS="$exports" \
  -Iinclude -Isrc \
  src/support.cc src/spring.cc src/tree.cc src/step.cc src/settle.cc src/wind.cc src/cloth.cc src/snapshot.cc src/collide.cc src/c_api.cc \
  -o "$out"
echo "built $out ($(wc -c < "$out") bytes)"
