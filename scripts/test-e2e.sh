#!/usr/bin/env bash
# The browser end-to-end tests (tests/e2e/test_page.py) of the page in dist/: served on
# 127.0.0.1, driven in headless Chromium, its numbers compared with the native CLI's.
# Build the page first (scripts/build-web.sh). Ends with a cargo-style "test result:" line.
#
# HYDROSERVO_E2E_SET picks the tests: "full" (the default: all but the long ones), "long"
# (all, with the five-minute memory session) or "quick" (a smoke test of the page, run
# on dist-quick/, built by scripts/build-web.sh --quick). HYDROSERVO_E2E_ONLY names tests
# one by one instead.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/browser-tools.sh
cargo build --quiet -p hydroservo-cli
dist=dist
[ "${HYDROSERVO_E2E_SET:-full}" = quick ] && dist=dist-quick
# Chromium writes its profile and caches under HOME: keep them out of the user's.
home=$(mktemp -d)
trap 'rm -rf "$home"' EXIT
HOME="$home" "$E2E_PYTHON" tests/e2e/test_page.py "$dist" target/debug/hydroservo-cli
