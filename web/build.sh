#!/usr/bin/env bash
# Builds the browser demo into www/: the wasm (release, wasm-bindgen --target web,
# then wasm-opt from npm binaryen when it shrinks it), the plotting library (uPlot from
# npm, into www/vendor), the pre-settled bed assets and the reports the page links to
# (rendered with marked from npm). Installs the wasm target,
# wasm-bindgen-cli at the Cargo.lock version and the npm packages when they are missing.
set -euo pipefail
cd "$(dirname "$0")/.."

bash web/tools.sh

cargo build -p tetherdem-web --lib --target wasm32-unknown-unknown --release
wasm-bindgen --target web --no-typescript --out-dir www/pkg \
  target/wasm32-unknown-unknown/release/tetherdem_web.wasm

bash web/wasm-opt.sh www/pkg/tetherdem_web_bg.wasm

# uPlot (MIT), the live plots' library, at the version of web/package-lock.json.
if [ ! -f web/node_modules/uplot/dist/uPlot.iife.min.js ] || [ ! -f web/node_modules/marked/package.json ]; then
  npm install --prefix web --no-audit --no-fund
fi
mkdir -p www/vendor
cp web/node_modules/uplot/dist/uPlot.iife.min.js web/node_modules/uplot/dist/uPlot.min.css \
  web/node_modules/uplot/LICENSE www/vendor/

# The pre-settled beds of the page's presets (seed 1), the same beds as
# `tetherdem paper --scale reduced` and `--scale calibrated` prepare; remade when the
# solver changes.
for preset in reduced calibrated; do
  out=www/bed.csv
  [ "$preset" = reduced ] || out=www/bed-$preset.csv
  if [ ! -f "$out" ] || [ ! -f "${out%.csv}.contacts.csv" ] || [ -n "$(find core/src core/Cargo.toml "core/scenarios/$preset.toml" -newer "$out" -print -quit)" ]; then
    echo "preparing the page's $preset bed ($out; on a first run this builds the command line first, a few minutes)"
    cargo run --release -q -p tetherdem-cli -- bed "core/scenarios/$preset.toml" --out "$out"
  fi
done

# The reports the page links to (core/docs), rendered to HTML with their plots.
rm -rf www/docs
mkdir -p www/docs
for d in core/docs/*/; do cp -r "$d" www/docs/; done
node web/docs.mjs core/docs www/docs
