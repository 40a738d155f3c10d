#!/usr/bin/env bash
# Runs every test of the workspace: native tests of the core and the workspace-level
# tests, the fault injection of every command (tests/faults), the verification suite
# (`tetherdem verify`), the core library built for wasm32, the web crate's
# wasm-bindgen tests under Node, the browser end-to-end test in headless Chromium, the
# landing cross-check against LAMMPS, and the Slurm scripts on a real single-node
# cluster. Installs what it needs when missing (wasm target, wasm-bindgen-cli at the
# Cargo.lock version, Chromium, npm packages, LAMMPS from PyPI with Debian's
# libmpich12, Slurm and munge).
set -euo pipefail
cd "$(dirname "$0")/.."

log=$(mktemp)
trap 'rm -f "$log"' EXIT

bash web/tools.sh

echo "== native tests"
cargo test --workspace --exclude tetherdem-web --lib --bins --tests 2>&1 | tee -a "$log"

echo "== fault injection (every command × SIGTERM, SIGKILL, write failure; tests/faults)"
cargo build --release -q -p tetherdem-cli
python3 tests/faults/faults.py target/release/tetherdem 2>&1 | tee -a "$log"

echo "== verification suite (tetherdem verify)"
cargo run --release -q -p tetherdem-cli -- verify 2>&1 | tee -a "$log"

echo "== core library for wasm32"
cargo build -p tetherdem --lib --target wasm32-unknown-unknown --release

echo "== web crate under Node (wasm-bindgen-test)"
cargo test --target wasm32-unknown-unknown -p tetherdem-web --tests 2>&1 | tee -a "$log"

echo "== browser end to end (headless Chromium)"
bash tests/browser/run.sh 2>&1 | tee -a "$log"

echo "== landing cross-check against LAMMPS (core/bench/landing.sh)"
bash core/bench/landing.sh 2>&1 | tee -a "$log"

echo "== Slurm job array on a single-node cluster on localhost"
bash tests/slurm/run.sh 2>&1 | tee -a "$log"

passed=$(grep -Eo '[0-9]+ passed' "$log" | awk '{s+=$1} END {print s+0}')
failed=$(grep -Eo '[0-9]+ failed' "$log" | awk '{s+=$1} END {print s+0}')
echo "tests: ${passed} passed, ${failed} failed"
