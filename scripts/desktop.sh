#!/usr/bin/env bash
# The desktop app in a native window (the README's alternative to the page): installs the
# ALSA headers its audio output builds against when they are missing, then builds and runs
# it in release. Arguments go to the app.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/native-deps.sh
exec cargo run --release -- "$@"
