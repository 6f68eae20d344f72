#!/usr/bin/env bash
# The README's picture (docs/screenshot.png): the release page in headless Chromium at a
# link. Builds the page first if dist/ is missing. Not part of the tests.
#   ./scripts/screenshot.sh [LINK] [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/browser-tools.sh
[ -f dist/index.html ] || ./scripts/build-web.sh
link="${1:-order=3&h=2e-5&v=0.02&x0=1.2e-4&mode=instant&duration=0.03}"
out="${2:-docs/screenshot.png}"
home=$(mktemp -d)
trap 'rm -rf "$home"' EXIT
HOME="$home" "$E2E_PYTHON" scripts/screenshot.py dist "$link" "$out"
