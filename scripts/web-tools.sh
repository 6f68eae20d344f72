#!/usr/bin/env bash
# Sourced by the web scripts: makes sure the tools that build the page are installed,
# installing the missing ones from the registries this project may use (crates.io, npm).
# Afterwards: trunk and wasm-bindgen on PATH, and WASM_OPT=1 if wasm-opt is on PATH.
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
TOOLS="$ROOT/.tools"
TRUNK_VERSION=0.21.14
# wasm-bindgen-cli must be the exact version of the wasm-bindgen crate in Cargo.lock.
WASM_BINDGEN_VERSION=$(grep -A1 '^name = "wasm-bindgen"$' "$ROOT/Cargo.lock" | sed -n 's/^version = "\(.*\)"$/\1/p')
BINARYEN_VERSION=132.0.0
export PATH="$HOME/.cargo/bin:$TOOLS/node_modules/.bin:$PATH"
export TRUNK_SKIP_VERSION_CHECK=true

rustup target list --installed | grep -q wasm32-unknown-unknown \
    || rustup target add wasm32-unknown-unknown

if ! trunk --version 2>/dev/null | grep -q "$TRUNK_VERSION"; then
    echo "installing trunk $TRUNK_VERSION (about 5 minutes, once)" >&2
    # Built without trunk's own fat LTO and single codegen unit, at opt-level 1: on this
    # 2-core machine 4m43s instead of 6m50s, and the page it builds is byte for byte the
    # same (trunk hashes, copies and runs the tools; its own speed does not show).
    CARGO_PROFILE_RELEASE_LTO=false CARGO_PROFILE_RELEASE_CODEGEN_UNITS=16 \
        CARGO_PROFILE_RELEASE_OPT_LEVEL=1 cargo install --locked "trunk@$TRUNK_VERSION"
fi
if ! wasm-bindgen --version 2>/dev/null | grep -q "$WASM_BINDGEN_VERSION"; then
    echo "installing wasm-bindgen-cli $WASM_BINDGEN_VERSION (about 5 minutes, once)" >&2
    # Not --locked: its lock file pins a crate version that the registry mirror lacks.
    cargo install wasm-bindgen-cli --version "$WASM_BINDGEN_VERSION"
fi
# wasm-opt from npm's binaryen (Debian's version 108 produces a wasm that fails to start).
WASM_OPT=0
if wasm-opt --version 2>/dev/null | grep -q "version ${BINARYEN_VERSION%%.*}"; then
    WASM_OPT=1
elif command -v npm >/dev/null 2>&1; then
    mkdir -p "$TOOLS"
    if npm install --silent --prefix "$TOOLS" "binaryen@$BINARYEN_VERSION" >/dev/null 2>&1 \
        && wasm-opt --version >/dev/null 2>&1; then
        WASM_OPT=1
    else
        echo "note: wasm-opt could not be installed from npm; the page is built unoptimised" >&2
    fi
fi
export WASM_OPT

# The page's index: with wasm-opt -Oz when it is available, without otherwise.
web_index() {
    if [ "$WASM_OPT" = 1 ]; then
        echo "index.html"
    else
        sed 's/data-wasm-opt="z"/data-wasm-opt="0"/' "$ROOT/index.html" > "$ROOT/index.noopt.html"
        echo "index.noopt.html"
    fi
}

# Trunk runs cargo offline: fetch the dependencies first.
cargo fetch --manifest-path "$ROOT/Cargo.toml" >/dev/null
