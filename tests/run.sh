#!/usr/bin/env bash
# Runs every test of the workspace: native tests of the core and the workspace-level
# tests, and the core library built for wasm32. Installs what it needs when missing.
set -euo pipefail
cd "$(dirname "$0")/.."

if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  rustup target add wasm32-unknown-unknown
fi

log=$(mktemp)
trap 'rm -f "$log"' EXIT

echo "== native tests"
cargo test --workspace --exclude tetherdem-web --lib --bins --tests 2>&1 | tee -a "$log"

echo "== core library for wasm32"
cargo build -p tetherdem --lib --target wasm32-unknown-unknown --release

passed=$(grep -Eo '[0-9]+ passed' "$log" | awk '{s+=$1} END {print s+0}')
failed=$(grep -Eo '[0-9]+ failed' "$log" | awk '{s+=$1} END {print s+0}')
echo "tests: ${passed} passed, ${failed} failed"
