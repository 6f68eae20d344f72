#!/usr/bin/env bash
# The core's tests on wasm32 in headless Chromium: the unit tests of the three libraries
# of the page (hydroservo-sim: the engine; hydroservo-core: the fit and the session;
# hydroservo: the UI's pure parts) and the engine's and the session's test files, built
# for wasm32-unknown-unknown and run by wasm-bindgen-test-runner (.cargo/config.toml)
# through chromedriver. WebAssembly's floating point is so checked against the same
# reference values as natively.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/web-tools.sh
source scripts/browser-tools.sh
export WASM_BINDGEN_TEST_TIMEOUT=900
cargo test --target wasm32-unknown-unknown -p hydroservo-sim --lib \
    --test sim_analysis --test sim_integrators --test sim_params --test sim_paper --test sim_command
cargo test --target wasm32-unknown-unknown -p hydroservo-core --lib --test session
cargo test --target wasm32-unknown-unknown -p hydroservo --lib
