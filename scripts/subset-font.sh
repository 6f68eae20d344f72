#!/usr/bin/env bash
# Makes assets/fonts/UbuntuLight-hydroservo.ttf, the app's one text face, from egui's
# bundled Ubuntu Light (epaint_default_fonts 0.37, 361,676 bytes) with fontTools'
# pyftsubset (PyPI `fonttools`). Kept: every glyph, outline, hint and kerning pair of the
# scripts the app and a lecturer's own words use (Latin with its extensions, Greek, Cyrillic,
# combining marks, punctuation, super- and subscripts, letterlike symbols, arrows, maths,
# box drawing and geometric shapes, the fi/fl ligatures). Dropped: polytonic Greek, the
# private-use glyphs, glyph names, and the device-metric tables (hdmx, VDMX) that egui's
# rasteriser never reads. The Ubuntu Font Licence asks a modified font to carry
# "derivative X" in its name: the family becomes "Ubuntu derivative hydroservo".
# tests/fonts.rs checks the result against the original, glyph for glyph.
set -euo pipefail
cd "$(dirname "$0")/.."
src=$(ls ~/.cargo/registry/src/*/epaint_default_fonts-0.37.*/fonts/Ubuntu-Light.ttf | head -n1)
venv=${TMPDIR:-/tmp}/hydroservo-fonttools
[ -x "$venv/bin/pyftsubset" ] || { python3 -m venv "$venv" && "$venv/bin/pip" install -q "fonttools==4.69.1"; }
out=assets/fonts/UbuntuLight-hydroservo.ttf
"$venv/bin/pyftsubset" "$src" --output-file="$out" \
    --unicodes="$(tr -d ' \n' < assets/fonts/ranges.txt)" \
    --layout-features='*' --hinting --notdef-outline --no-glyph-names \
    --drop-tables+=hdmx,VDMX --name-IDs='*' --name-languages='*'
"$venv/bin/python" - "$out" <<'PY'
import sys
from fontTools.ttLib import TTFont
path = sys.argv[1]
font = TTFont(path)
names = font["name"]
family, full, ps = "Ubuntu derivative hydroservo", "Ubuntu derivative hydroservo Light", "Ubuntuderivativehydroservo-Light"
for rec in names.names:
    if rec.nameID in (1, 16):
        rec.string = family
    elif rec.nameID in (4, 3):
        rec.string = full
    elif rec.nameID == 6:
        rec.string = ps
font.save(path)
PY
echo "$out: $(stat -c %s "$out") bytes"
