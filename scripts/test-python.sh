#!/usr/bin/env bash
# The Python package (crates/hydroservo-py) and the FMU (crates/hydroservo-fmu): the
# project's virtual environment (.venv) with the pinned packages from PyPI
# (crates/hydroservo-py/requirements-test.txt), the abi3 wheel built by maturin and
# installed there, the FMU built (scripts/build-fmu.sh), then the Python tests (pytest:
# crates/hydroservo-py/tests with the Dask cluster's, crates/hydroservo-fmu/tests with
# FMPy). Ends with a cargo-style "test result:" line that scripts/test.sh counts.
#
#   ./scripts/test-python.sh          build, install, test
#   ./scripts/test-python.sh --build  build and install only (then `.venv/bin/python`)
set -uo pipefail
cd "$(dirname "$0")/.."
venv=.venv
reqs=crates/hydroservo-py/requirements-test.txt
failed() {
    echo "test python::$1 ... FAILED"
    echo "test result: FAILED. 0 passed; 1 failed"
    exit 1
}
if [ ! -x "$venv/bin/python" ]; then
    if ! python3 -m venv "$venv"; then
        # Debian's Python makes virtual environments with its python3-venv package.
        rm -rf "$venv"
        sudo_=""
        [ "$(id -u)" -eq 0 ] || sudo_="sudo"
        $sudo_ apt-get update -qq
        DEBIAN_FRONTEND=noninteractive $sudo_ apt-get install -y -qq python3-venv
        python3 -m venv "$venv" || failed venv
    fi
fi
# The pinned packages, again only when the list changed.
if ! cmp -s "$reqs" "$venv/.requirements"; then
    "$venv/bin/pip" install --quiet --disable-pip-version-check -r "$reqs" || failed pip_install
    cp "$reqs" "$venv/.requirements"
fi
# The wheel, as a user's `pip install` builds it (release, one abi3 wheel for CPython
# 3.9 and later), then installed over any earlier one.
rm -f target/wheels/hydroservo-*.whl
"$venv/bin/maturin" build --release --quiet -m crates/hydroservo-py/Cargo.toml \
    -o target/wheels --compatibility linux || failed wheel_build
"$venv/bin/pip" install --quiet --disable-pip-version-check --force-reinstall --no-deps \
    target/wheels/hydroservo-*.whl || failed wheel_install
./scripts/build-fmu.sh || failed fmu_build
[ "${1:-}" = "--build" ] && exit 0
# The command line the tests compare with (the tests' own build of it).
cargo build --quiet -p hydroservo-cli || failed cli_build
export HYDROSERVO_CLI="$PWD/target/debug/hydroservo-cli"
export HYDROSERVO_FMU="$PWD/target/fmu/hydroservo.fmu"
junit=target/pytest.xml
"$venv/bin/python" -m pytest crates/hydroservo-py/tests crates/hydroservo-fmu/tests -q \
    -p no:cacheprovider --junitxml="$junit"
status=$?
"$venv/bin/python" - "$junit" <<'PY'
import sys
import xml.etree.ElementTree as ET
try:
    root = ET.parse(sys.argv[1]).getroot()
except (OSError, ET.ParseError):
    print("test python::pytest ... FAILED")
    print("test result: FAILED. 0 passed; 1 failed")
    sys.exit(0)
suites = [root] if root.tag == "testsuite" else root.findall("testsuite")
tests = sum(int(s.get("tests", 0)) for s in suites)
bad = sum(int(s.get("failures", 0)) + int(s.get("errors", 0)) for s in suites)
skipped = sum(int(s.get("skipped", 0)) for s in suites)
passed = tests - bad - skipped
word = "ok" if bad == 0 else "FAILED"
print(f"test result: {word}. {passed} passed; {bad} failed; {skipped} ignored (pytest)")
PY
exit $status
