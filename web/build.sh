#!/usr/bin/env bash
# Builds the browser demo into www/: the wasm (release, wasm-bindgen --target web,
# then wasm-opt from npm binaryen when it shrinks it) and the pre-settled bed asset.
# Installs the wasm target, wasm-bindgen-cli at the Cargo.lock version and binaryen
# when they are missing.
set -euo pipefail
cd "$(dirname "$0")/.."

bash web/tools.sh

cargo build -p tetherdem-web --lib --target wasm32-unknown-unknown --release
wasm-bindgen --target web --no-typescript --out-dir www/pkg \
  target/wasm32-unknown-unknown/release/tetherdem_web.wasm

if [ ! -x web/node_modules/.bin/wasm-opt ]; then
  npm install --prefix web --no-audit --no-fund --silent || true
fi
wasm=www/pkg/tetherdem_web_bg.wasm
if [ -x web/node_modules/.bin/wasm-opt ]; then
  if web/node_modules/.bin/wasm-opt -O3 --enable-bulk-memory --enable-nontrapping-float-to-int \
      --enable-sign-ext --enable-mutable-globals --enable-reference-types --enable-multivalue \
      "$wasm" -o "$wasm.opt"; then
    before=$(stat -c %s "$wasm"); after=$(stat -c %s "$wasm.opt")
    if [ "$after" -lt "$before" ]; then
      mv "$wasm.opt" "$wasm"
      echo "wasm-opt: $before -> $after bytes"
    else
      rm -f "$wasm.opt"
    fi
  fi
fi

# The pre-settled bed of the reduced preset (seed 1), the same bed as
# `tetherdem paper`'s; remade when the solver changes.
if [ ! -f www/bed.csv ] || [ -n "$(find core/src core/Cargo.toml -newer www/bed.csv -print -quit)" ]; then
  cargo run --release -q -p tetherdem -- bed core/scenarios/reduced.toml --out www/bed.csv
fi
