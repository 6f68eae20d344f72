"""Where a frame's time goes in the page: Chrome's sampling profiler (CDP) while the v
slider is dragged in the instant view, as the browser test instant_drag_frame_times drags
it. Prints the functions with the most time of their own, the wasm time by crate, and the
app's main functions with what they and their callees took. Run by scripts/profile-web.sh
on a build that keeps the wasm's function names:

    python scripts/profile_drag.py DIST [DURATION_S]
"""

import collections
import re
import sys
from pathlib import Path

DIST, DURATION = sys.argv[1], (sys.argv[2] if len(sys.argv) > 2 else "2")
sys.argv = [sys.argv[0], DIST, "-"]  # test_page reads DIST from its arguments
sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "e2e"))
import test_page as T  # noqa: E402
from cpu_profile import tally  # noqa: E402
from playwright.sync_api import sync_playwright  # noqa: E402

# The app's functions whose inclusive time is printed (a part of the name).
WATCHED = ["AppRunner::logic", "AppRunner::paint", "tessellate_shapes", "App as eframe::epi::App>::ui",
           "time_view", "phase_space_ui", "controls::show", "controls::readouts",
           "Session::set_settings", "bars::top_bar", "bars::status_bar", "GalleyCache::layout",
           "Plot::show_dyn", "PlotItem>::shapes", "decimate::min_max", "Thinned::"]


def main():
    server = T.Server()
    link = f"order=3&h=2e-5&v=0.01&x0=1e-4&duration={DURATION}&mode=instant"
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=T.CHROMIUM, args=T.ARGS, headless=True)
        with T.Page(browser, server.url(link)) as p:
            r = p.wait(lambda q: q.get("frame_ms") is not None, "frame times")
            rect = r["widgets"]["Air volume ratio v (%)"]
            y = (rect[1] + rect[3]) / 2
            lo, hi = rect[0] + 12, rect[0] + 28
            m = p.page.mouse
            m.move(lo, y)
            p.next_frames()
            m.down()
            cdp = p.context.new_cdp_session(p.page)
            cdp.send("Profiler.enable")
            cdp.send("Profiler.setSamplingInterval", {"interval": 500})
            cdp.send("Profiler.start")
            for i in range(160):
                f = abs((i % 40) / 20 - 1)
                m.move(lo + f * (hi - lo), y)
                p.next_frames()
            prof = cdp.send("Profiler.stop")["profile"]
            r2 = p.report()
            m.up()
        browser.close()
    server.stop()
    print(f"{DURATION} s run: frame ms {r2['frame_ms']}, the app's part {r2['app_ms']}")
    own, incl, _ = tally(prof)
    # The entry into wasm: "js-to-wasm::…" in older Chromium, "js-to-wasm" in 156.
    js = max((t for n, t in incl.items() if n.startswith("js-to-wasm")), default=0) or 1
    print("\nOwn time (% of the time in wasm):")
    for name, t in own.most_common(40):
        if name not in ("(program)", "(idle)", "(root)"):
            print(f"  {100 * t / js:5.1f} %  {name[:110]}")
    crates = collections.Counter()
    for name, t in own.items():
        m = re.match(r"<*([a-z_0-9]+)(\[|::)", name)
        if m:
            crates[m.group(1)] += t
    print("\nOwn time by crate (% of the time in wasm):")
    for name, t in crates.most_common(15):
        print(f"  {100 * t / js:5.1f} %  {name}")
    print("\nWith callees (% of the time in wasm):")
    for name, t in incl.most_common():
        if any(w in name for w in WATCHED):
            print(f"  {100 * t / js:5.1f} %  {name[:110]}")


main()
