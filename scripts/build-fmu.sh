#!/usr/bin/env bash
# Builds the FMU (FMI 2.0 Co-Simulation, Linux x86-64) into target/fmu/hydroservo.fmu:
# the release cdylib of crates/hydroservo-fmu as binaries/linux64/hydroservo.so, the
# modelDescription.xml its `hydroservo-fmu-description` binary writes from the same table
# of variables, and docs/fmu.md as its documentation, zipped.
set -euo pipefail
cd "$(dirname "$0")/.."
# The FMU's binary folder names the platform: this script packs Linux x86-64 only.
if [ "$(uname -s)-$(uname -m)" != "Linux-x86_64" ]; then
    echo "build-fmu.sh packs binaries/linux64 only; this is $(uname -s)-$(uname -m)" >&2
    exit 1
fi
cargo build --release --quiet -p hydroservo-fmu
built=${CARGO_TARGET_DIR:-target}/release
out=target/fmu
stage=$out/hydroservo
rm -rf "$stage" "$out/hydroservo.fmu"
mkdir -p "$stage/binaries/linux64" "$stage/documentation"
cp "$built/libhydroservo_fmu.so" "$stage/binaries/linux64/hydroservo.so"
"$built/hydroservo-fmu-description" > "$stage/modelDescription.xml"
cp docs/fmu.md "$stage/documentation/fmu.md"
python3 - "$stage" "$out/hydroservo.fmu" <<'PY'
import os
import sys
import zipfile

stage, fmu = sys.argv[1], sys.argv[2]
with zipfile.ZipFile(fmu, "w", zipfile.ZIP_DEFLATED) as z:
    for folder, _, files in sorted(os.walk(stage)):
        for name in sorted(files):
            path = os.path.join(folder, name)
            z.write(path, os.path.relpath(path, stage).replace(os.sep, "/"))
PY
echo "FMU: $out/hydroservo.fmu, $(stat -c %s "$out/hydroservo.fmu") bytes"
