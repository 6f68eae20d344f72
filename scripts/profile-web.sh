#!/usr/bin/env bash
# Where a frame's time goes in the page (issue 14): builds the release page without
# wasm-opt and with the wasm's function names kept (into target/dist-profile), then
# profiles an instant-view drag of the v slider in headless Chromium and prints the
# functions that took the time. DURATION (s, default 2) is the run's length. FIRST=1
# profiles the page's start to its first painted frame instead (TOP: how many functions
# with their callees to print).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/web-tools.sh
source scripts/browser-tools.sh
sed 's/data-wasm-opt="z"/data-wasm-opt="0" data-keep-debug="true"/' index.html > index.profile.html
trap 'rm -f index.profile.html' EXIT
trunk build --release=true --dist target/dist-profile index.profile.html
if [ "${FIRST:-0}" = 1 ]; then
    # FIRST=1: where the first frame's time goes instead, from the navigation on.
    TOP="${TOP:-80}" "$E2E_PYTHON" scripts/profile_first.py target/dist-profile
else
    "$E2E_PYTHON" scripts/profile_drag.py target/dist-profile "${DURATION:-2}"
fi
