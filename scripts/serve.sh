#!/usr/bin/env bash
# Builds the release web page and serves it on http://127.0.0.1:${PORT:-8080}/,
# installing the tools it lacks. Ctrl-C stops the server.
set -euo pipefail
"$(dirname "$0")/build-web.sh"
cd "$(dirname "$0")/../dist"
port=${PORT:-8080}
echo
echo "hydroservo is served at http://127.0.0.1:$port/  (Ctrl-C to stop)"
exec python3 -m http.server "$port" --bind 127.0.0.1
