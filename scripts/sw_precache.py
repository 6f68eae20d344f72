#!/usr/bin/env python3
"""Trunk post-build hook: writes into the staged sw.js the list of the page's files to
cache for offline use, and a cache name derived from their contents (so that a new build
replaces the old cache). Standard library only."""
import hashlib
import json
import os
import re
import sys
from pathlib import Path

staging = Path(os.environ.get("TRUNK_STAGING_DIR", sys.argv[1] if len(sys.argv) > 1 else "dist"))
sw = staging / "sw.js"
if not sw.exists():
    sys.exit(f"sw_precache: {sw} is missing (index.html copies assets/sw.js)")

files = sorted(
    p.relative_to(staging).as_posix()
    for p in staging.rglob("*")
    if p.is_file() and p.name != "sw.js"
)
digest = hashlib.sha256()
for name in files:
    digest.update(name.encode())
    digest.update((staging / name).read_bytes())
urls = ["./"] + [f"./{name}" for name in files]

text = sw.read_text(encoding="utf-8")
text, n_cache = re.subn(r'^const CACHE = ".*";$', f'const CACHE = "hydroservo-{digest.hexdigest()[:16]}";', text, flags=re.M)
text, n_files = re.subn(r"^const FILES = \[.*\];$", f"const FILES = {json.dumps(urls)};", text, flags=re.M)
if n_cache != 1 or n_files != 1:
    sys.exit("sw_precache: sw.js lacks its CACHE or FILES line")
sw.write_text(text, encoding="utf-8")
print(f"sw_precache: {len(urls)} files to cache offline")
