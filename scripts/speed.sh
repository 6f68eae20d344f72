#!/usr/bin/env bash
# The core's speed in WebAssembly beside native (issue 14), not part of the tests: builds
# the CLI in release (the native figures) and the release page if dist/ is missing, then
# runs the browser test core_speed_in_the_page, which prints both and their ratio.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/browser-tools.sh
cargo build --quiet --release -p hydroservo-cli
cargo build --quiet -p hydroservo-cli
[ -f dist/index.html ] || ./scripts/build-web.sh
HYDROSERVO_E2E_ONLY=core_speed_in_the_page HYDROSERVO_NATIVE_CLI=target/release/hydroservo-cli \
    "$E2E_PYTHON" tests/e2e/test_page.py dist target/debug/hydroservo-cli
