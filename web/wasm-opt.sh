#!/usr/bin/env bash
# Runs wasm-opt -O1 (npm binaryen, installed into web/ when missing) on a wasm file in
# place, keeping the result only when it is smaller. Without binaryen it leaves the
# file as it is. Usage: bash web/wasm-opt.sh FILE.wasm
# -O1, not -O2, -O3 or -Os: on the bench bed under Node, -O2 and above step 25-30 %
# slower than -O1 or no wasm-opt at all (their inlining merges the step's stages into
# one function too large for V8 to compile well); -O1 still shrinks the file by 15 %
# (core/bench/RESULTS.md).
set -euo pipefail
cd "$(dirname "$0")/.."
wasm=$1
if [ ! -x web/node_modules/.bin/wasm-opt ]; then
  npm install --prefix web --no-audit --no-fund --silent || true
fi
[ -x web/node_modules/.bin/wasm-opt ] || exit 0
if web/node_modules/.bin/wasm-opt -O1 --enable-bulk-memory --enable-nontrapping-float-to-int \
    --enable-sign-ext --enable-mutable-globals --enable-reference-types --enable-multivalue \
    --enable-simd \
    "$wasm" -o "$wasm.opt"; then
  before=$(stat -c %s "$wasm"); after=$(stat -c %s "$wasm.opt")
  if [ "$after" -lt "$before" ]; then
    mv "$wasm.opt" "$wasm"
    echo "wasm-opt: $before -> $after bytes"
  else
    rm -f "$wasm.opt"
  fi
fi
