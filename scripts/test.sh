#!/usr/bin/env bash
# Every test of the project: the Rust tests (unit, integration, headless UI, fuzzing,
# doctests); the core's tests again on wasm32 in headless Chromium; the release web build
# (installing trunk and wasm-bindgen-cli when missing) and its checks; and the browser
# end-to-end tests of that page. Installs Chromium, chromedriver and playwright when they
# are missing. Ends with the line "N passed, N failed".
set -uo pipefail
cd "$(dirname "$0")/.."
log=$(mktemp)
status=0

cargo test 2>&1 | tee "$log"
[ "${PIPESTATUS[0]}" -eq 0 ] || status=1

./scripts/test-wasm.sh 2>&1 | tee -a "$log"
if [ "${PIPESTATUS[0]}" -ne 0 ]; then
    status=1
    grep -q '^test result: FAILED' "$log" || echo "test result: FAILED. 0 passed; 1 failed" | tee -a "$log"
fi

if ./scripts/build-web.sh 2>&1 | tee -a "$log"; then
    python3 scripts/check_dist.py dist 2>&1 | tee -a "$log"
    [ "${PIPESTATUS[0]}" -eq 0 ] || status=1
    ./scripts/test-e2e.sh 2>&1 | tee -a "$log"
    [ "${PIPESTATUS[0]}" -eq 0 ] || status=1
else
    echo "test web::release_build ... FAILED" | tee -a "$log"
    echo "test result: FAILED. 0 passed; 1 failed" | tee -a "$log"
    status=1
fi

passed=$(grep -E '^test result:' "$log" | sed -E 's/.* ([0-9]+) passed.*/\1/' | awk '{s+=$1} END {print s+0}')
failed=$(grep -E '^test result:' "$log" | sed -E 's/.* ([0-9]+) failed.*/\1/' | awk '{s+=$1} END {print s+0}')
if [ "$status" -ne 0 ] && [ "$failed" -eq 0 ]; then
    failed=1 # a build failed before any test could report
fi
rm -f "$log"
echo "$passed passed, $failed failed"
exit "$status"
