#!/usr/bin/env python3
"""Checks the release web build in dist/: the page loads its script and wasm, the wasm is
a WebAssembly module, the web manifest is valid and its icons are PNGs. Prints one line per
check and a cargo-style summary line ("test result: ok. N passed; M failed")."""
import gzip
import json
import re
import sys
from pathlib import Path

dist = Path(sys.argv[1] if len(sys.argv) > 1 else "dist")
results = []


def check(name, ok, detail=""):
    results.append(ok)
    print(f"test web::{name} ... {'ok' if ok else 'FAILED'}{(' (' + detail + ')') if detail else ''}")


index = dist / "index.html"
html = index.read_text(encoding="utf-8") if index.exists() else ""
check("index_exists", bool(html))
js = re.findall(r"""['"]\.?/?([\w-]+\.js)['"]""", html)
wasm = re.findall(r"""['"]\.?/?([\w-]+_bg\.wasm)['"]""", html)
check("index_loads_script", bool(js) and all((dist / j).exists() for j in js), ", ".join(js))
check("index_loads_wasm", bool(wasm) and all((dist / w).exists() for w in wasm), ", ".join(wasm))
check("canvas_and_loading_text", 'id="the_canvas_id"' in html and 'id="loading_text"' in html)
if wasm and (dist / wasm[0]).exists():
    data = (dist / wasm[0]).read_bytes()
    check("wasm_magic", data[:4] == b"\0asm")
    gz = len(gzip.compress(data, 9))
    print(f"    wasm size: {len(data)} bytes raw, {gz} bytes gzipped")
else:
    check("wasm_magic", False)
try:
    manifest = json.loads((dist / "manifest.json").read_text(encoding="utf-8"))
    icons = manifest.get("icons", [])
    check("manifest_valid", manifest.get("name") == "hydroservo" and len(icons) >= 2)
    ok = all((dist / i["src"]).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" for i in icons)
    check("manifest_icons_are_png", ok)
except (OSError, ValueError, KeyError) as e:
    check("manifest_valid", False, str(e))
# The text face the app fetches at its start (src/main.rs): beside the page, preloaded by
# it, the same bytes as the asset, with its licence, and in the offline cache's list.
font = dist / "UbuntuLight-hydroservo.ttf"
asset = Path(__file__).resolve().parent.parent / "assets/fonts/UbuntuLight-hydroservo.ttf"
check("font_beside_the_page", font.exists() and font.read_bytes() == asset.read_bytes())
check("font_licence_beside_it", (dist / "UFL.txt").exists())
check("font_preloaded", 'rel="preload" href="UbuntuLight-hydroservo.ttf"' in html)
sw = (dist / "sw.js").read_text(encoding="utf-8") if (dist / "sw.js").exists() else ""
check("font_cached_offline", '"./UbuntuLight-hydroservo.ttf"' in sw)
# The page's frame before its wasm runs (issue 41): the skeleton with its progress bar and
# its table of names, and the page's own loader beside it, preloaded and cached offline.
check("skeleton_in_the_page", all(f'id="{i}"' in html for i in
                                  ("skeleton", "sk_top", "sk_side", "skeleton_progress", "skeleton_names")))
loader = dist / "loader.js"
check("loader_beside_the_page", loader.exists() and loader.read_bytes() ==
      (Path(__file__).resolve().parent.parent / "assets/loader.js").read_bytes())
check("loader_called", re.search(r'import \{ start \} from "/?[^"]*loader\.js"', html) is not None)
check("loader_cached_offline", '"./loader.js"' in sw)
check("favicon_linked", re.search(r'rel="icon"[^>]*href="[^"]+\.png"', html) is not None)

passed = sum(results)
failed = len(results) - passed
print(f"test result: {'ok' if failed == 0 else 'FAILED'}. {passed} passed; {failed} failed")
sys.exit(1 if failed else 0)
