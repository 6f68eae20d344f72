#!/usr/bin/env bash
# Builds the release web page into dist/, installing the tools it lacks.
set -euo pipefail
source "$(dirname "$0")/web-tools.sh"
cd "$ROOT"
index=$(web_index)
trunk build --release=true --dist dist "$index"
rm -f index.noopt.html
wasm=$(ls dist/*_bg.wasm)
raw=$(stat -c %s "$wasm")
gz=$(gzip -9 -c "$wasm" | wc -c)
echo "web build: $wasm, $raw bytes raw, $gz bytes gzipped (wasm-opt: $([ "$WASM_OPT" = 1 ] && echo -Oz || echo off))"
