#!/usr/bin/env bash
# Installs the wasm toolchain when missing: the wasm32 target and wasm-bindgen-cli at
# exactly the wasm-bindgen version of Cargo.lock.
set -euo pipefail
cd "$(dirname "$0")/.."
if ! rustup target list --installed | grep -qx wasm32-unknown-unknown; then
  rustup target add wasm32-unknown-unknown
fi
version=$(awk '/^name = "wasm-bindgen"$/ { getline; gsub(/version = |"/, ""); print; exit }' Cargo.lock)
if ! wasm-bindgen --version 2>/dev/null | grep -q " $version\$"; then
  echo "installing wasm-bindgen-cli $version"
  # --locked first; when a locked dependency is no longer in the registry, let cargo
  # resolve the CLI's dependencies afresh (same CLI version).
  # The locked attempt's output goes to a log, so that its failure (expected when the
  # registry has moved on) does not read as the build's.
  log=$(mktemp)
  if ! cargo install wasm-bindgen-cli --version "$version" --locked >"$log" 2>&1; then
    echo "  (the --locked install did not resolve in this registry, see $log; installing with fresh dependency versions)"
    cargo install wasm-bindgen-cli --version "$version"
  else
    rm -f "$log"
  fi
fi
