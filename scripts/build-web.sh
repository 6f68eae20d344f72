#!/usr/bin/env bash
# Builds the release web page into dist/, installing the tools it lacks.
set -euo pipefail
source "$(dirname "$0")/web-tools.sh"
cd "$ROOT"
index=$(web_index)
# PUBLIC_URL: where the page is served from (default "/"; a GitHub project page is
# "/<repository>/", see .github/workflows/pages.yml).
trunk build --release=true --dist dist --public-url "${PUBLIC_URL:-/}" "$index"
rm -f index.noopt.html
wasm=$(ls dist/*_bg.wasm)
raw=$(stat -c %s "$wasm")
gz=$(gzip -9 -c "$wasm" | wc -c)
echo "web build: $wasm, $raw bytes raw, $gz bytes gzipped (wasm-opt: $([ "$WASM_OPT" = 1 ] && echo -Oz || echo off))"
