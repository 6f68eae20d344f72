#!/usr/bin/env bash
# Builds the release web page into dist/, installing the tools it lacks.
#
# --quick: the page for the quick tests instead (scripts/test.sh --quick), into
# dist-quick/: cargo's web-quick profile (the dev profile's optimisation, incremental, no
# debug info) and no wasm-opt, so that a change rebuilds in about a minute. Its size and
# speed are not the release page's: the budgets are checked on dist/ only.
set -euo pipefail
source "$(dirname "$0")/web-tools.sh"
cd "$ROOT"
if [ "${1:-}" = "--quick" ]; then
    sed -e 's/data-wasm-opt="z"/data-wasm-opt="0"/' \
        -e 's/data-cargo-profile="web"/data-cargo-profile="web-quick"/' \
        index.html > index.quick.html
    trunk build --release=false --dist dist-quick --public-url / index.quick.html
    rm -f index.quick.html
    echo "quick web build: $(ls dist-quick/*_bg.wasm), $(stat -c %s dist-quick/*_bg.wasm) bytes"
    exit 0
fi
index=$(web_index)
# PUBLIC_URL: where the page is served from (default "/"; a GitHub project page is
# "/<repository>/", see .github/workflows/pages.yml).
trunk build --release=true --dist dist --public-url "${PUBLIC_URL:-/}" "$index"
rm -f index.noopt.html
wasm=$(ls dist/*_bg.wasm)
raw=$(stat -c %s "$wasm")
gz=$(gzip -9 -c "$wasm" | wc -c)
echo "web build: $wasm, $raw bytes raw, $gz bytes gzipped (wasm-opt: $([ "$WASM_OPT" = 1 ] && echo -Oz || echo off))"
