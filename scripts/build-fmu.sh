#!/usr/bin/env bash
# Builds the FMU (FMI 2.0 Co-Simulation, Linux x86-64) into target/fmu/hydroservo.fmu:
# the release cdylib of crates/hydroservo-fmu as binaries/linux64/hydroservo.so, the
# modelDescription.xml its `hydroservo-fmu-description` binary writes from the same table
# of variables, and docs/fmu.md as its documentation, zipped.
set -euo pipefail
cd "$(dirname "$0")/.."
cargo build --release --quiet -p hydroservo-fmu
out=target/fmu
stage=$out/hydroservo
rm -rf "$stage" "$out/hydroservo.fmu"
mkdir -p "$stage/binaries/linux64" "$stage/documentation"
cp target/release/libhydroservo_fmu.so "$stage/binaries/linux64/hydroservo.so"
target/release/hydroservo-fmu-description > "$stage/modelDescription.xml"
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
