#!/usr/bin/env bash
# Sourced by the scripts that build the native app (.ci/run, scripts/test.sh,
# scripts/desktop.sh): Debian's ALSA headers and pkg-config, which the desktop app's audio
# output (cpal, for Listen) builds against, installed when they are missing.
if ! pkg-config --exists alsa 2>/dev/null; then
    sudo_=""
    [ "$(id -u)" -eq 0 ] || sudo_="sudo"
    $sudo_ apt-get update -qq
    DEBIAN_FRONTEND=noninteractive $sudo_ apt-get install -y -qq pkg-config libasound2-dev
fi
