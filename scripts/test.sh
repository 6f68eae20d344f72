#!/usr/bin/env bash
# Every test of the project: the Rust tests (unit, integration, headless UI, fuzzing,
# doctests); the engine's instruction counts against their baseline (valgrind, installed
# when missing); the Python package's wheel and its tests (scripts/test-python.sh); the
# core's tests again on wasm32 in headless Chromium; the release web
# build (installing trunk and wasm-bindgen-cli when missing) and its checks; the browser
# end-to-end tests of that page. Installs Chromium, chromedriver and playwright when they
# are missing. Prints how long each stage took and ends with the line "N passed, N failed".
#
#   ./scripts/test.sh          the full run (the README's test command)
#   ./scripts/test.sh --long   the full run and the long browser test (a five-minute
#                              session of random use whose memory must stay flat): CI
#   ./scripts/test.sh --quick  the Rust tests and a smoke test of an unoptimised page
#                              (scripts/build-web.sh --quick): a few minutes, for a
#                              change in progress; the full run still decides
set -uo pipefail
cd "$(dirname "$0")/.."
set_=full
case "${1:-}" in
    "") ;;
    --quick) set_=quick ;;
    --long) set_=long ;;
    *) echo "usage: $0 [--quick | --long]" >&2; exit 2 ;;
esac
log=$(mktemp)
times=$(mktemp)
status=0
stage_start=$(date +%s)
stage() { # the stage that just ended
    local now
    now=$(date +%s)
    printf '  %-22s %5d s\n' "$1" $((now - stage_start)) >> "$times"
    stage_start=$now
}
fail() { # a stage that failed before any test could report
    echo "test $1 ... FAILED" | tee -a "$log"
    echo "test result: FAILED. 0 passed; 1 failed" | tee -a "$log"
    status=1
}

# The desktop app's audio output (cpal, for Listen) builds against ALSA's headers.
source scripts/native-deps.sh
cargo test 2>&1 | tee "$log"
[ "${PIPESTATUS[0]}" -eq 0 ] || status=1
stage "Rust tests"

# The engine's instruction counts against their baseline (scripts/instructions.py): a rise
# of more than 5 % fails. valgrind counts instructions, so a loaded machine cannot hide a
# loss or fake a gain. The quick run leaves it out (a release build of the engine).
if [ "$set_" != quick ]; then
    if ! command -v valgrind >/dev/null 2>&1 || ! command -v callgrind_annotate >/dev/null 2>&1; then
        sudo_=""
        [ "$(id -u)" -eq 0 ] || sudo_="sudo"
        $sudo_ apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $sudo_ apt-get install -y -qq valgrind
    fi
    python3 scripts/instructions.py --self-test 2>&1 | tee -a "$log"
    [ "${PIPESTATUS[0]}" -eq 0 ] || status=1
    python3 scripts/instructions.py 2>&1 | tee -a "$log"
    [ "${PIPESTATUS[0]}" -eq 0 ] || status=1
    stage "instruction counts"
fi

# The Python package (crates/hydroservo-py): its wheel built by maturin into the project's
# virtual environment with the pinned packages from PyPI, then its tests (pytest: the
# CLI's results to the bit, python-control's describing function and limit cycle, the
# batches on every core, a Dask cluster of two workers). The quick run leaves it out.
if [ "$set_" != quick ]; then
    ./scripts/test-python.sh 2>&1 | tee -a "$log"
    [ "${PIPESTATUS[0]}" -eq 0 ] || status=1
    stage "Python package"
fi

if [ "$set_" = quick ]; then
    if ./scripts/build-web.sh --quick 2>&1 | tee -a "$log"; then
        stage "quick web build"
        HYDROSERVO_E2E_SET=quick ./scripts/test-e2e.sh 2>&1 | tee -a "$log"
        [ "${PIPESTATUS[0]}" -eq 0 ] || status=1
        stage "browser smoke tests"
    else
        fail web::quick_build
    fi
else
    ./scripts/test-wasm.sh 2>&1 | tee -a "$log"
    if [ "${PIPESTATUS[0]}" -ne 0 ]; then
        status=1
        grep -q '^test result: FAILED' "$log" || echo "test result: FAILED. 0 passed; 1 failed" | tee -a "$log"
    fi
    stage "wasm32 tests"
    if ./scripts/build-web.sh 2>&1 | tee -a "$log"; then
        stage "release web build"
        python3 scripts/check_dist.py dist 2>&1 | tee -a "$log"
        [ "${PIPESTATUS[0]}" -eq 0 ] || status=1
        HYDROSERVO_E2E_SET=$set_ ./scripts/test-e2e.sh 2>&1 | tee -a "$log"
        [ "${PIPESTATUS[0]}" -eq 0 ] || status=1
        stage "browser tests"
    else
        fail web::release_build
    fi
fi

passed=$(grep -E '^test result:' "$log" | sed -E 's/.* ([0-9]+) passed.*/\1/' | awk '{s+=$1} END {print s+0}')
failed=$(grep -E '^test result:' "$log" | sed -E 's/.* ([0-9]+) failed.*/\1/' | awk '{s+=$1} END {print s+0}')
if [ "$status" -ne 0 ] && [ "$failed" -eq 0 ]; then
    failed=1 # a build failed before any test could report
fi
echo "time by stage ($set_ run):"
cat "$times"
rm -f "$log" "$times"
echo "$passed passed, $failed failed"
exit "$status"
