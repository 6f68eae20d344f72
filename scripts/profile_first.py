"""Where the page's first frame goes: Chrome's sampling profiler (CDP) from the navigation
to the app's first painted frame, on a cold context. Prints the functions with the most
time of their own and the app's main functions with what they and their callees took.
Run by `FIRST=1 scripts/profile-web.sh`, on a build that keeps the wasm's function names:

    python scripts/profile_first.py DIST
"""

import json
import os
import sys
from pathlib import Path

DIST = sys.argv[1]
sys.argv = [sys.argv[0], DIST, "-"]  # test_page reads DIST from its arguments
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "e2e"))
import test_page as T  # noqa: E402
from cpu_profile import tally  # noqa: E402
from playwright.sync_api import sync_playwright  # noqa: E402


def main():
    server = T.Server()
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=T.CHROMIUM, args=T.ARGS, headless=True)
        context = browser.new_context(viewport=T.VIEWPORT)
        page = context.new_page()
        cdp = context.new_cdp_session(page)
        cdp.send("Profiler.enable")
        cdp.send("Profiler.setSamplingInterval", {"interval": 200})
        cdp.send("Profiler.start")
        page.goto(server.url())
        r = None
        page.wait_for_function("() => !document.getElementById('skeleton')", timeout=30000)
        r = json.loads(page.evaluate("() => window.hydroservo.report()"))
        prof = cdp.send("Profiler.stop")["profile"]
        context.close()
        browser.close()
    server.stop()
    print(f"first frame laid out {r['first_frame_ms']:.0f} ms, painted {r['first_paint_ms']:.0f} ms")
    own, incl, total = tally(prof)
    print(f"\nprofiled {total / 1e3:.0f} ms; own time (ms):")
    for name, t in own.most_common(45):
        print(f"  {t / 1e3:7.1f}  {name[:120]}")
    print("\nwith callees (ms):")
    for name, t in incl.most_common(int(os.environ.get("TOP", "80"))):
        print(f"  {t / 1e3:7.1f}  {name[:120]}")


main()
