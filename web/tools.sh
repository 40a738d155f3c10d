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
  cargo install wasm-bindgen-cli --version "$version" --locked \
    || cargo install wasm-bindgen-cli --version "$version"
fi
