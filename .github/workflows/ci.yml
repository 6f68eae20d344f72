# The same checks as .ci/run (format, clippy native and wasm32, docs, the layering rule)
# and the README's test command (Rust tests, the core on wasm32 in headless Chromium, the
# release page and its browser tests), on every push and pull request.
name: CI

on:
  push:
  pull_request:
  workflow_dispatch:

permissions:
  contents: read

jobs:
  ci:
    name: .ci/run
    runs-on: ubuntu-latest
    timeout-minutes: 90
    steps:
      - uses: actions/checkout@v4
      - uses: dtolnay/rust-toolchain@master
        with:
          toolchain: "1.95"
          targets: wasm32-unknown-unknown
          components: rustfmt, clippy
      - uses: actions/setup-node@v4
        with:
          node-version: "20"
      - uses: Swatinem/rust-cache@v2
      - name: Tools built once (trunk, wasm-bindgen-cli)
        uses: actions/cache@v4
        with:
          path: |
            ~/.cargo/bin/trunk
            ~/.cargo/bin/wasm-bindgen
            ~/.cargo/bin/wasm-bindgen-test-runner
          key: web-tools-${{ runner.os }}-${{ hashFiles('Cargo.lock', 'scripts/web-tools.sh') }}
      - name: Checks and tests
        run: ./.ci/run
