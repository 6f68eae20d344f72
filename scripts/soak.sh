#!/usr/bin/env bash
# An hour of random use of the release page (issue 14), not part of the tests: the browser
# test memory_is_bounded_over_a_session, which runs five minutes in the tests, run for
# SOAK_SECONDS (default 3600). It prints the wasm memory every 10 s and fails if it grew
# by 5 % or more after the first minute, or if the page logged an error.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/browser-tools.sh
cargo build --quiet -p hydroservo-cli
[ -f dist/index.html ] || ./scripts/build-web.sh
HYDROSERVO_E2E_ONLY=memory_is_bounded_over_a_session \
    HYDROSERVO_SESSION_SECONDS="${SOAK_SECONDS:-3600}" \
    "$E2E_PYTHON" tests/e2e/test_page.py dist target/debug/hydroservo-cli
