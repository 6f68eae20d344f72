#!/usr/bin/env bash
# Sourced by the browser test scripts: makes sure Debian's Chromium and chromedriver are
# installed (apt, when missing) and a Python environment with playwright and Pillow (PyPI)
# exists. playwright drives /usr/bin/chromium: its own browser download is not used.
# Afterwards: E2E_PYTHON is that environment's python.
set -euo pipefail

PLAYWRIGHT_VERSION=1.66.0
PILLOW_VERSION=13.0.0
VENV="${HYDROSERVO_VENV:-$HOME/.cache/hydroservo/venv}"

if ! command -v chromium >/dev/null 2>&1 || ! command -v chromedriver >/dev/null 2>&1; then
    echo "installing chromium and chromium-driver (Debian)" >&2
    sudo_=""
    [ "$(id -u)" -eq 0 ] || sudo_="sudo"
    $sudo_ apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo_ apt-get install -y -qq chromium chromium-driver
fi

if ! "$VENV/bin/python" -c "import playwright, PIL" >/dev/null 2>&1; then
    echo "installing playwright $PLAYWRIGHT_VERSION and Pillow into $VENV (PyPI, once)" >&2
    if ! python3 -m venv "$VENV" >/dev/null 2>&1; then
        sudo_=""
        [ "$(id -u)" -eq 0 ] || sudo_="sudo"
        DEBIAN_FRONTEND=noninteractive $sudo_ apt-get install -y -qq python3-venv
        python3 -m venv "$VENV"
    fi
    "$VENV/bin/pip" install -q "playwright==$PLAYWRIGHT_VERSION" "pillow==$PILLOW_VERSION"
fi
export E2E_PYTHON="$VENV/bin/python"

# axe-core (npm), the accessibility checker that the browser tests run in the page.
AXE_VERSION=4.14.1
AXE_DIR="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)/.tools"
if ! grep -q "\"version\": \"$AXE_VERSION\"" "$AXE_DIR/node_modules/axe-core/package.json" 2>/dev/null; then
    echo "installing axe-core $AXE_VERSION (npm, once)" >&2
    mkdir -p "$AXE_DIR"
    npm install --silent --prefix "$AXE_DIR" "axe-core@$AXE_VERSION" >/dev/null
fi
export HYDROSERVO_AXE_JS="$AXE_DIR/node_modules/axe-core/axe.min.js"
