#!/usr/bin/env bash
# Builds the core for the browser: cargo (wasm32, release) → wasm-bindgen (--target web)
# → web/src/wasm/pkg/. Assumes scripts/setup.sh has run (wasm target, wasm-bindgen CLI).
set -euo pipefail
cd "$(dirname "$0")/.."
export PATH="$HOME/.cargo/bin:$PATH"
RUSTFLAGS="${RUSTFLAGS:-} -C target-feature=+simd128" \
  cargo build --release --target wasm32-unknown-unknown -p walkreach-wasm
out=web/src/wasm/pkg
mkdir -p "$out"
wasm-bindgen --target web --out-dir "$out" target/wasm32-unknown-unknown/release/walkreach_wasm.wasm
if [ -x node_modules/.bin/wasm-opt ]; then
  node_modules/.bin/wasm-opt -O3 --enable-simd --enable-bulk-memory --enable-nontrapping-float-to-int \
    --enable-sign-ext --enable-mutable-globals --enable-reference-types --enable-multivalue \
    "$out/walkreach_wasm_bg.wasm" -o "$out/walkreach_wasm_bg.wasm"
fi
echo "wasm: $out ($(du -k "$out/walkreach_wasm_bg.wasm" | cut -f1) KiB)"
