#!/usr/bin/env bash
# The browser end-to-end tests (tests/e2e/test_page.py) of the page in dist/: served on
# 127.0.0.1, driven in headless Chromium, its numbers compared with the native CLI's.
# Build the page first (scripts/build-web.sh). Ends with a cargo-style "test result:" line.
#
# HYDROSERVO_E2E_SET picks the tests: "full" (the default: all but the long ones), "long"
# (all, with the five-minute memory session, which runs beside the tests that do not
# measure time) or "quick" (a smoke test of the page, run on dist-quick/, built by
# scripts/build-web.sh --quick). HYDROSERVO_E2E_ONLY names tests one by one instead.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/browser-tools.sh
cargo build --quiet -p hydroservo-cli
dist=dist
[ "${HYDROSERVO_E2E_SET:-full}" = quick ] && dist=dist-quick
# Chromium writes its profile and caches under HOME: keep them out of the user's.
home=$(mktemp -d)
soak_home=$(mktemp -d)
soak_log=$(mktemp)
trap 'rm -rf "$home" "$soak_home" "$soak_log"' EXIT
run() { HOME="$home" "$E2E_PYTHON" tests/e2e/test_page.py "$dist" target/debug/hydroservo-cli; }
if [ "${HYDROSERVO_E2E_SET:-full}" = long ] && [ -z "${HYDROSERVO_E2E_ONLY:-}" ]; then
    # The long set: the tests that measure time first, alone on the machine; then the
    # five-minute session (which measures memory, not time) in a browser of its own
    # beside the rest, instead of five more minutes after them (issue 41).
    status=0
    HYDROSERVO_E2E_SET=timed run || status=1
    HOME="$soak_home" HYDROSERVO_E2E_ONLY=memory_is_bounded_over_a_session "$E2E_PYTHON" \
        tests/e2e/test_page.py "$dist" target/debug/hydroservo-cli > "$soak_log" 2>&1 &
    soak=$!
    HYDROSERVO_E2E_SET=untimed run || status=1
    wait "$soak" || status=1
    echo "the five-minute session, run beside them:"
    cat "$soak_log"
    exit "$status"
fi
run
