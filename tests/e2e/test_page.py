#!/usr/bin/env python3
"""Browser end-to-end tests of the release page, as a browser runs it.

Serves dist/ on 127.0.0.1, drives Debian's headless Chromium with playwright, and reads the
app's test hook `window.hydroservo.report()` (src/ui/hook.rs), since eframe does not
expose its widgets to the DOM. Numbers are compared with the native CLI's, run as a
process. Run by scripts/test-e2e.sh:

    python test_page.py DIST CLI

Prints one line per test and a cargo-style summary ("test result: ok. N passed; M failed").
"""
import contextlib
import gzip
import http.server
import io
import json
import math
import os
import random
import socketserver
import subprocess
import tempfile
import sys
import threading
import time
import traceback
import urllib.parse
from pathlib import Path

from PIL import Image, ImageStat
from playwright.sync_api import sync_playwright

DIST = Path(sys.argv[1] if len(sys.argv) > 1 else "dist").resolve()
CLI = sys.argv[2] if len(sys.argv) > 2 else "target/debug/hydroservo-cli"
CHROMIUM = "/usr/bin/chromium"
# Software rendering (no GPU on CI), as in TOOLCHAIN.md.
ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-gpu",
        "--no-sandbox", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]
VIEWPORT = {"width": 1280, "height": 800}
# The budgets (issue 6). The wasm budget was 4,000,000 bytes until the
# identification (issue 16: the fit core, the least-squares solver, the CSV reader and the
# Fit to data view) added about 180 KB (3,938,329 -> 4,116,984 bytes; putting the solver's
# and the CSV reader's crates at opt-level z changed nothing, their code being generic and
# built in this crate): 4,200,000 then. The commands (issue 24: the command's solution in
# the exact method, the forced describing function, the frequency-response view, the
# tracking readouts, lesson 5) added about 117 KB (4,139,963 -> 4,256,928). Tried:
# egui_plot, eframe and the GL painter at opt-level s, 4,243,037 (14 KB: not worth the
# plots' frame time); fat LTO,
# 4,547,717 (larger: inlining across crates at level 3); vello_cpu, vello_common,
# fearless_simd and kurbo at z, 6,146,881 (their SIMD fallbacks rely on inlining); this
# crate at s, 3,995,137, but the core 1.9-3.0x slower in the page (exact run of 20
# periods 1.90 ms against 0.63 ms): not taken. 4,300,000 now, again a step for a
# capability. Issue 28 asks for the page under 4,000,000; the lead is the core in a crate
# of its own at level 3 with the UI at s (this whole crate at s gives 3,995,137).
# Issue 28 asked for 4,000,000 again: the text face (270 KB) is now a file beside the page
# that the app fetches at its start (cached across releases), 4,271,023 -> 4,037,889.
# Tried beside it: this crate at opt-level 2, 4,034,847 (3 KB); wasm-opt -Oz --converge,
# 4,034,841 (3 KB, twice the build time); read-fonts, skrifa and harfrust at s instead of
# z, 4,112,182 (74 KB more, and the first frame no quicker within the noise). The budget
# is what is reached; the lead for the rest is the core in a crate of its own at level 3
# with the UI at s (this whole crate at s was 262 KB smaller). The log crate's records
# below info are compiled out of the page (release_max_level_info): 4,037,878 -> 4,030,032.
# The accessibility tree (issue 25: the DOM mirror and egui's AccessKit nodes, now built
# every frame) added 38.6 KB (4,069,529). The simulation core and the session became a
# crate of their own (hydroservo-core, at opt-level 3) and the UI is built at s:
# 3,998,438, the core as fast as before (wasm/native 0.94-1.15) and the drag's frames too
# (median 3.4-3.6 ms against 3.5-3.7). The live region, the named dialogs and the keys'
# list took it to 4,005,611; the UI at z, the PNG, image and CSV crates at z: 3,924,785
# (drag frames median 3.7-4.1 ms). 4,000,000 again, as issue 28 asked. The
# identification lab (issue 26: the joint fit, profiles, design, delays, the mystery servo
# and their views) took it from 3,987,005 to 4,181,577; one Levenberg–Marquardt problem
# type instead of two, 4,172,166 (1,716,976 gzipped): the budget is what that reached, with
# 8 KB over it; issue 28's 4.0 MB is lost again until code is cut. The engine became a
# crate of its own (hydroservo-sim, at level 3) and the session and the fit above it are
# built at z: 3,991,749 (1,655,276 gzipped), the engine as fast as before (wasm/native
# 1.05-1.25) and the drag's frames too (median 3.4-3.7 ms). 4,000,000 again.
FIRST_FRAME_BUDGET_MS = 1500.0
# What the tests fail on: twice the aim. The first frame is a wall-clock time of a
# multi-process start (V8's compilation on three threads, SwiftShader's raster, the
# compositor) on a 2-core virtual machine whose speed wanders: on 22 December 2026 one
# build's best of three went from 1,144 ms to 1,942 ms within the hour, stop 44's build
# from 1,465 to 1,798 ms, a fixed Python loop from 0.91 s to 1.69 s in one minute, and
# CI's run of stop 45 measured 1,875 ms where the machine had measured 1,103-1,228 ms
# that morning. Neither a JavaScript loop nor a page that compiles the same wasm and draws
# one frame slowed with it (tried as calibrations: 0.86x and 1.0x while the first frame
# took 1.6x), so the aim is a figure printed beside the bound, and the bound catches a
# start that really became slower (docs/testing.md).
FIRST_FRAME_BOUND_MS = 2 * FIRST_FRAME_BUDGET_MS
# Issue 41: the page's frame (its skeleton) painted within 300 ms of navigation.
FIRST_CONTENTFUL_PAINT_BUDGET_MS = 300.0
WASM_BUDGET_BYTES = 4_000_000
# Equality with the CLI: both run the same Rust code, natively and in wasm.
REL_TOL = 1e-9


class QuietServer(socketserver.ThreadingTCPServer):
    """A server that says nothing of a browser that went away mid-file (a test that holds
    the wasm back closes its page before the file is sent)."""

    def handle_error(self, request, client_address):
        if not isinstance(sys.exc_info()[1], ConnectionError):
            super().handle_error(request, client_address)


class Server:
    """dist/ over HTTP on 127.0.0.1 (python's server sends application/wasm)."""

    def __init__(self):
        handler = lambda *a, **k: Quiet(*a, directory=str(DIST), **k)  # noqa: E731
        self.httpd = QuietServer(("127.0.0.1", 0), handler)
        self.httpd.daemon_threads = True
        self.port = self.httpd.server_address[1]
        self.thread = threading.Thread(target=self.httpd.serve_forever, daemon=True)
        self.thread.start()

    def url(self, fragment=""):
        return f"http://127.0.0.1:{self.port}/" + (f"#{fragment}" if fragment else "")

    def stop(self):
        self.httpd.shutdown()
        self.httpd.server_close()


class Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass

    def copyfile(self, source, outputfile):
        """The file; the wasm in 256 KB parts 50 ms apart while the server is throttled
        (as a slow network gives it: the page's progress bar then has bytes to count)."""
        if not (getattr(self.server, "throttle", False) and self.path.endswith("_bg.wasm")):
            return super().copyfile(source, outputfile)
        while part := source.read(256 * 1024):
            outputfile.write(part)
            outputfile.flush()
            time.sleep(0.05)


results = []
figures = {}


def check(cond, message):
    if not cond:
        raise AssertionError(message)


def rel(a, b):
    return abs(a - b) / abs(b) if b != 0 else abs(a)


def cli_at(program, *args):
    out = subprocess.run([program, *args], capture_output=True, text=True, timeout=300)
    check(out.returncode == 0, f"{program} {' '.join(args)}: {out.stderr}")
    return out.stdout


def cli(*args):
    out = subprocess.run([CLI, *args], capture_output=True, text=True, timeout=120)
    check(out.returncode == 0, f"hydroservo-cli {' '.join(args)}: {out.stderr}")
    return out.stdout


class Page:
    """One fresh browser context (no cache, no stored settings) at one URL."""

    def __init__(self, browser, url, offline_ok=False, before=None):
        """`before(page)`, if given, runs before the page is opened (to route requests)."""
        self.context = browser.new_context(viewport=VIEWPORT, service_workers="allow")
        self.page = self.context.new_page()
        self.errors = []
        self.page.on("console", lambda m: m.type == "error" and self.errors.append(m.text))
        self.page.on("pageerror", lambda e: self.errors.append(str(e)))
        if before:
            before(self.page)
        self.page.goto(url)

    def report(self):
        text = self.page.evaluate(
            "() => window.hydroservo && window.hydroservo.report ? window.hydroservo.report() : null")
        return json.loads(text) if text else {"frames": 0}

    def wait(self, predicate, what, timeout=30.0):
        """Waits until predicate(report) holds; returns that report."""
        end = time.monotonic() + timeout
        last = None
        while time.monotonic() < end:
            last = self.report()
            if last.get("frames", 0) > 0 and predicate(last):
                return last
            time.sleep(0.05)
        raise AssertionError(f"timed out waiting for {what}; last report: {json.dumps(last)[:600]}")

    def started(self):
        # Two frames: the first has been painted. (A page with nothing moving draws no
        # third until it is touched: frames are egui's, not its passes.)
        return self.wait(lambda r: r["frames"] >= 2, "the app's first frames")

    def drag(self, start, end, steps=12):
        """A drag at a hand's pace: each event gets its own frames. (Sent all at once to an
        idle page, the press, moves and release land in one egui frame, which reads them as
        a click, not a drag.)"""
        m = self.page.mouse
        m.move(*start)
        self.next_frames()
        m.down()
        self.next_frames()
        for i in range(1, steps + 1):
            f = i / steps
            m.move(start[0] + f * (end[0] - start[0]), start[1] + f * (end[1] - start[1]))
            self.next_frames()
        m.up()
        self.next_frames()

    def press(self, pos):
        """A click at a hand's pace: the pointer arrives, is pressed and released, each in
        its own frames (an egui button takes a press only where the pointer already is)."""
        m = self.page.mouse
        m.move(*pos)
        self.next_frames()
        m.down()
        self.next_frames()
        m.up()
        self.next_frames()

    def next_frames(self):
        """Waits for two animation frames: the browser's next paint after an event."""
        self.page.evaluate(
            "() => new Promise((r) => requestAnimationFrame(() => requestAnimationFrame(r)))")

    def close(self):
        self.context.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def centre(rect):
    return ((rect[0] + rect[2]) / 2, (rect[1] + rect[3]) / 2)


def test(name):
    def wrap(f):
        def run(*a):
            start = time.monotonic()
            try:
                f(*a)
                results.append(True)
                print(f"test e2e::{name} ... ok ({time.monotonic() - start:.1f} s)", flush=True)
            except Exception as e:  # noqa: BLE001 - a failed test, reported
                results.append(False)
                print(f"test e2e::{name} ... FAILED ({time.monotonic() - start:.1f} s)\n    {e}",
                      flush=True)
                traceback.print_exc(limit=3)
        run.test_name = name
        return run
    return wrap


@test("page_starts_without_console_errors")
def page_starts(browser, server):
    with Page(browser, server.url()) as p:
        r = p.started()
        loading = p.page.evaluate("() => document.getElementById('loading_text') !== null")
        check(not loading, "the loading text is still there")
        time.sleep(0.5)
        check(not p.errors, f"console errors: {p.errors}")
        check(r["readouts"].get("Ok") is not None, f"no readouts: {r['readouts']}")


@test("first_frame_within_budget")
def first_frame(browser, server):
    # Navigation to the first painted frame, from a cold context (nothing cached).
    times = []
    for _ in range(3):
        with Page(browser, server.url()) as p:
            r = p.wait(lambda r: r.get("first_paint_ms") is not None, "the first painted frame")
            times.append(r["first_paint_ms"])
            figures["first_frame_layout_ms"] = r["first_frame_ms"]
    best, worst = min(times), max(times)
    figures["first_frame_ms"] = times
    print(f"    first frame painted after {', '.join(f'{t:.0f}' for t in times)} ms "
          f"(aim {FIRST_FRAME_BUDGET_MS:.0f} ms on a quiet machine, bound {FIRST_FRAME_BOUND_MS:.0f} ms)")
    check(best <= FIRST_FRAME_BOUND_MS, f"first frame at {best:.0f} ms at best")
    check(worst <= 2 * FIRST_FRAME_BOUND_MS, f"first frame at {worst:.0f} ms at worst")


@test("wasm_within_size_budget")
def wasm_size(browser, server):
    wasm = next(DIST.glob("*_bg.wasm"))
    data = wasm.read_bytes()
    gz = len(gzip.compress(data, 9))
    figures["wasm_raw"] = len(data)
    figures["wasm_gzip"] = gz
    print(f"    {wasm.name}: {len(data)} bytes raw, {gz} gzipped (budget {WASM_BUDGET_BYTES} raw)")
    check(len(data) <= WASM_BUDGET_BYTES, f"{len(data)} bytes")


@test("a_missing_font_is_said_in_words")
def missing_font(browser, server):
    """The text face is fetched at the start: when it cannot be had, the page says so in
    place of the loading text (no frozen spinner, no panic)."""
    def no_font(page):
        page.route("**/UbuntuLight-hydroservo.ttf", lambda route: route.fulfill(status=404))

    with Page(browser, server.url(), before=no_font) as p:
        p.page.wait_for_function(
            "() => (document.getElementById('loading_text') || {}).innerText?.includes('font')",
            timeout=30000)
        text = p.page.inner_text("#loading_text")
        check("could not load its font" in text and "404" in text, f"the page says: {text}")
        # The console has the 404 and the app's own line; nothing else.
        others = [e for e in p.errors if "404" not in e and "could not load its font" not in e]
        check(not others, f"errors: {others}")


# The skeleton's status lines as they change, and whether its frame and progress were
# there when the document was parsed (index.html; the page's loader, assets/loader.js).
WATCH_SKELETON = """
window.__statusSeen = [];
new MutationObserver((_, watcher) => {
    const el = document.getElementById("loading_text");
    if (!el) { return; }
    watcher.disconnect();
    const note = () => window.__statusSeen.push(el.textContent);
    note();
    new MutationObserver(note).observe(el, { childList: true, characterData: true, subtree: true });
}).observe(document, { childList: true, subtree: true });
// The responses compiled as they stream, by their addresses (a response with its address
// is one the browser can keep the compiled code of).
window.__streamed = [];
const streaming = WebAssembly.instantiateStreaming;
WebAssembly.instantiateStreaming = function (source, imports) {
    Promise.resolve(source).then((r) => window.__streamed.push(r.url));
    return streaming.call(WebAssembly, source, imports);
};
document.addEventListener("DOMContentLoaded", () => {
    window.__skeletonAtLoad = ["sk_top", "sk_side", "sk_plots", "sk_phase", "skeleton_progress"]
        .every((id) => document.getElementById(id) !== null);
});
"""


def paint_ms(page, name="first-contentful-paint"):
    """The paint timing API's entry `name` (ms from navigation), once there."""
    page.wait_for_function(
        f"() => performance.getEntriesByType('paint').some((e) => e.name === '{name}')",
        timeout=30000)
    return page.evaluate(
        f"() => performance.getEntriesByType('paint').find((e) => e.name === '{name}').startTime")


@test("first_contentful_paint_within_budget")
def first_contentful_paint(browser, server):
    """Issue 41: the page shows its frame (index.html's skeleton, in HTML and CSS) before
    its wasm runs: first contentful paint within 300 ms of navigation, best of three cold
    visits; the frame and the progress bar are in the document from its start; the
    status line counts the wasm's bytes (sent in parts, as a slow network does) up to its
    size, then says "Starting", and the skeleton is gone once the app's first frame is
    painted; the wasm is compiled by instantiateStreaming from the network's response
    itself (its address kept)."""
    wasm = next(DIST.glob("*_bg.wasm")).stat().st_size
    times = []
    server.httpd.throttle = True
    try:
        for _ in range(3):
            with Page(browser, server.url(),
                      before=lambda pg: pg.add_init_script(WATCH_SKELETON)) as p:
                times.append(paint_ms(p.page))
                p.started()
                check(p.page.evaluate("() => window.__skeletonAtLoad === true"),
                      "the skeleton's frame or progress bar was not in the document")
                check(p.page.evaluate("() => document.getElementById('skeleton') === null"),
                      "the skeleton is still there after the first frame")
                seen = p.page.evaluate("() => window.__statusSeen")
                streamed = p.page.evaluate("() => window.__streamed")
                check(len(streamed) == 1 and streamed[0].endswith("_bg.wasm"),
                      f"the wasm was not compiled from its own response as it streamed: {streamed}")
    finally:
        server.httpd.throttle = False
    counted = [s for s in seen if s.startswith("Loading hydroservo… ") and " of " in s]
    total = f"of {wasm / 1e6:.1f} MB"
    check(len(counted) >= 4 and all(total in s for s in counted),
          f"the bytes were not counted towards {total}: {seen[:6]}")
    got = [float(s.split("… ")[1].split(" of")[0]) for s in counted]
    check(got == sorted(got) and got[-1] == round(wasm / 1e6, 1), f"counted {got}")
    check(seen[-1] == "Starting hydroservo…", f"the last status: {seen[-1]!r}")
    best = min(times)
    figures["first_contentful_paint_ms"] = times
    print(f"    first contentful paint after {', '.join(f'{t:.0f}' for t in times)} ms "
          f"(budget {FIRST_CONTENTFUL_PAINT_BUDGET_MS:.0f} ms); the status said "
          f"{len(counted)} counts, then {seen[-1]!r}")
    check(best <= FIRST_CONTENTFUL_PAINT_BUDGET_MS, f"first contentful paint at {best:.0f} ms at best")


def separators(shot, line):
    """Where the frame's separators are in a screenshot (1280 × 800, light look): the
    control panel's right edge (x, on the row y = 400), the top bar's bottom and the status
    bar's top (y, on the column x = 150), each the first pixel of the line's colour."""
    near = lambda p: all(abs(a - b) <= 14 for a, b in zip(p, line))  # noqa: E731
    first = lambda pts: next((v for v, p in pts if near(p)), None)  # noqa: E731
    return (first((x, shot.getpixel((x, 400))) for x in range(300, 372)),
            first((y, shot.getpixel((150, y))) for y in range(10, 45)),
            first((y, shot.getpixel((150, y))) for y in range(740, 790)))


@test("the_skeleton_gives_way_without_a_jump")
def skeleton_without_a_jump(browser, server):
    """Issue 41: the skeleton's frame is where the app's first frame draws its own: the
    control panel's edge, the top bar's and the status bar's within a pixel, the panel in
    the same colour; a wasm that cannot be fetched is said in place, large."""
    def held(page):
        page.route("**/*_bg.wasm", lambda route: None)  # never answered: the skeleton stays
    with Page(browser, server.url(), before=held) as p:
        paint_ms(p.page)
        time.sleep(0.3)
        skeleton = Image.open(io.BytesIO(p.page.screenshot())).convert("RGB")
    with Page(browser, server.url()) as p:
        p.started()
        p.next_frames()
        app = Image.open(io.BytesIO(p.page.screenshot())).convert("RGB")
    line = (190, 190, 190)  # the light look's separators (index.html's --line)
    a, b = separators(skeleton, line), separators(app, line)
    print(f"    separators (panel x, top y, status y): skeleton {a}, first frame {b}")
    check(None not in a and None not in b, "a separator was not found")
    check(all(abs(u - v) <= 1 for u, v in zip(a, b)), f"the frame jumps: {a} -> {b}")
    panel = lambda im: im.getpixel((200, 700))  # noqa: E731
    check(panel(skeleton) == panel(app), f"the panel turns {panel(skeleton)} -> {panel(app)}")

    def missing(page):
        page.route("**/*_bg.wasm", lambda route: route.fulfill(status=404))
    with Page(browser, server.url(), before=missing) as p:
        p.page.wait_for_function(
            "() => document.getElementById('skeleton')?.classList.contains('failed')",
            timeout=30000)
        text = p.page.inner_text("#loading_text")
        check("could not be loaded" in text and "404" in text, f"the page says: {text}")


@test("a_second_visit_starts_from_the_cache")
def second_visit(browser, server):
    """A second visit in the same browser (its HTTP cache, the offline cache, and the
    compiled code that instantiateStreaming lets it keep): its first contentful paint and
    first frame beside the first visit's, as figures; the second frame must come within the
    first-frame budget too."""
    context = browser.new_context(viewport=VIEWPORT, service_workers="allow")
    try:
        visits = []
        for _ in range(3):
            page = context.new_page()
            page.goto(server.url())
            fcp = paint_ms(page)
            end = time.monotonic() + 30
            report = {}
            while time.monotonic() < end:
                text = page.evaluate("() => window.hydroservo?.report ? window.hydroservo.report() : null")
                report = json.loads(text) if text else {}
                if report.get("first_paint_ms") is not None:
                    break
                time.sleep(0.05)
            visits.append((fcp, report.get("first_paint_ms")))
            page.close()
        figures["visits_fcp_and_first_frame_ms"] = visits
        print("    visits (first contentful paint, first frame, ms): "
              + ", ".join(f"({f:.0f}, {g:.0f})" for f, g in visits if g is not None)
)
        check(all(g is not None for _, g in visits), f"a visit had no first frame: {visits}")
        check(min(g for _, g in visits[1:]) <= FIRST_FRAME_BOUND_MS,
              f"a repeat visit's first frame at {visits[1:]}")
    finally:
        context.close()


@test("canvas_is_drawn")
def canvas_drawn(browser, server):
    with Page(browser, server.url("order=3&h=2e-5&v=0.02&x0=1.4e-4&duration=0.05")) as p:
        p.wait(lambda r: r["run"]["samples"] > 100, "a run with samples")
        shot = Image.open(io.BytesIO(p.page.screenshot())).convert("RGB")
        stat = ImageStat.Stat(shot)
        colours = len(shot.getcolors(1 << 24) or [])
        spread = sum(stat.stddev) / 3
        print(f"    screenshot: {colours} colours, mean {[round(m) for m in stat.mean]}, "
              f"std {spread:.1f}")
        check(colours >= 200, f"only {colours} colours: the canvas looks blank")
        check(spread >= 10, f"pixel spread {spread:.1f}: the canvas looks blank")
        # The 3D view's area has the trail: more than its background colour.
        rect = p.report()["widgets"]["Phase space view"]
        box = tuple(int(v) for v in rect)
        view = shot.crop(box)
        check(len(view.getcolors(1 << 24) or []) >= 50, "the 3D view is empty")


@test("link_opens_its_scenario")
def link_opens(browser, server):
    with Page(browser, server.url("order=2&h=3.5e-5&v=0.01&x0=-2e-4&duration=0.3&tab=time")) as p:
        r = p.started()
        s = r["scenario"]
        check((s["order"], s["h"], s["v"], s["x0"], s["duration"]) == (2, 3.5e-5, 0.01, -2e-4, 0.3),
              f"scenario {s}")
        check(r["tab"] == "time", f"tab {r['tab']}")
        check(r["notice"] is None, f"notice {r['notice']}")
        link = {k: v[0] for k, v in urllib.parse.parse_qs(r["link"]).items()}
        check(float(link["h"]) == 3.5e-5 and link["order"] == "2" and float(link["x0"]) == -2e-4,
              r["link"])
        # The address bar follows the app's link.
        check(p.page.evaluate("() => location.hash").lstrip("#") == r["link"], "address bar")


@test("bad_link_is_a_notice")
def bad_link(browser, server):
    with Page(browser, server.url("order=7&h=abc")) as p:
        r = p.started()
        check(r["notice"] and "order" in r["notice"], f"notice {r['notice']}")
        check(r["scenario"]["order"] in (2, 3), "the app runs a valid scenario")
        check(not p.errors, f"console errors: {p.errors}")


@test("slider_drag_changes_h")
def slider_drag(browser, server):
    with Page(browser, server.url("order=3&h=2e-5&v=0.02&x0=1e-4")) as p:
        r = p.started()
        rect = r["widgets"]["Backlash h (µm)"]
        y = (rect[1] + rect[3]) / 2
        # The rail is the slider's left part: from a quarter of it to three quarters.
        p.drag((rect[0] + 25, y), (rect[0] + 75, y))
        r2 = p.wait(lambda q: q["scenario"]["h"] != r["scenario"]["h"], "h to change")
        check(r2["scenario"]["h"] > 0, f"h = {r2['scenario']['h']}")
        check(r2["run"]["time"] >= 0, "the run restarted")
        link = {k: v[0] for k, v in urllib.parse.parse_qs(r2["link"]).items()}
        check(float(link["h"]) == r2["scenario"]["h"], f"the link says h = {link['h']}")


@test("view_drag_turns_the_camera")
def view_drag(browser, server):
    with Page(browser, server.url("order=3&h=2e-5&v=0.02&x0=1e-4")) as p:
        r = p.started()
        c = centre(r["widgets"]["Phase space view"])
        p.drag(c, (c[0] + 80, c[1] + 30))
        r2 = p.wait(lambda q: q["camera"][:2] != r["camera"][:2], "the camera to turn")
        dyaw = r2["camera"][0] - r["camera"][0]
        dpitch = r2["camera"][1] - r["camera"][1]
        check(abs(dyaw) > 0.05, f"yaw moved {dyaw}")
        check(abs(dpitch) > 0.01, f"pitch moved {dpitch}")


def ms_text(t):
    """Frame times {median, p95, max} (ms) as text."""
    if not t:
        return "none"
    return f"median {t['median']:.1f}, p95 {t['p95']:.1f}, max {t['max']:.1f}"


def instant_drag_frame_times(browser, server):
    """Figures, not a pass/fail on time (issue 14): eframe's frame CPU time while the v
    slider is dragged to and fro between about 0.6 % and 1.4 % in the instant view, for a
    short run and a long one, beside the same pointer path hovered without a drag."""
    for duration in ("0.2", "2"):
        link = f"order=3&h=2e-5&v=0.01&x0=1e-4&duration={duration}&mode=instant"
        with Page(browser, server.url(link)) as p:
            r = p.wait(lambda q: q.get("frame_ms") is not None, "frame times")
            check(r["mode"] == "instant", f"mode {r['mode']} from {link}")
            rect = r["widgets"]["Air volume ratio v (%)"]
            y = (rect[1] + rect[3]) / 2
            # The rail is 100 points wide from the slider's left edge, 0 to 5 %.
            lo, hi = rect[0] + 12, rect[0] + 28
            m = p.page.mouse

            def to_and_fro():
                for i in range(160):
                    f = abs((i % 40) / 20 - 1)  # a triangle wave: 1 → 0 → 1, four times
                    m.move(lo + f * (hi - lo), y)
                    p.next_frames()

            # The same pointer path without the button: the page's frames when nothing is
            # recomputed, the floor the drag's figures stand on.
            to_and_fro()
            hover = p.report()["frame_ms"]
            m.move(lo, y)
            p.next_frames()
            m.down()
            frames0 = p.report()["frames"]
            to_and_fro()
            r2 = p.report()
            m.up()
            check(r2["frames"] - frames0 >= 120, f"only {r2['frames'] - frames0} frames drawn")
            drawn = r2["run"]["samples"]
            # The drag's runs are coarse; the whole run follows when the button is let go.
            r3 = p.wait(lambda q: q["run"]["finished"] and q["run"]["samples"] > drawn,
                        "the whole run after the drag")
            samples = r3["run"]["samples"]
            # The address bar is not written during the drag, and follows once it ends.
            p.wait(lambda q: p.page.evaluate("() => location.hash").lstrip("#") == q["link"],
                   "the address bar on the link after the drag")
            figures[f"instant_drag_{duration}s"] = {"samples": samples, "drawn": drawn,
                                                   **r2["frame_ms"], "app": r2.get("app_ms"),
                                                   "hook": r2.get("hook_ms"), "hover": hover,
                                                   "a11y": (r2.get("a11y") or {}).get("ms")}
            print(f"    instant drag, {duration} s run ({samples} samples, {drawn} drawn while "
                  f"dragged): frame ms {ms_text(r2['frame_ms'])}; the app's part "
                  f"{ms_text(r2.get('app_ms'))}; the report's {ms_text(r2.get('hook_ms'))}; "
                  f"the accessibility tree's {ms_text((r2.get('a11y') or {}).get('ms'))}; "
                  f"the same path hovered, not dragged: frame ms {ms_text(hover)}", flush=True)


# How long the session of random use lasts (s): five minutes in the tests; scripts/soak.sh
# sets an hour.
SESSION_SECONDS = float(os.environ.get("HYDROSERVO_SESSION_SECONDS", "300"))
SLIDERS = ["Backlash h (µm)", "Air volume ratio v (%)", "Initial displacement x0 (µm)"]
TABS = ["Time + phase", "Time plots", "Phase space", "Projections", "Motion", "Analysis"]


@test("memory_is_bounded_over_a_session")
def session_memory(browser, server):
    """Issue 14: a session of use for SESSION_SECONDS: a tour of every tab, then one
    random script of slider drags, presets, tabs, modes and restarts, played again and
    again. The wasm memory's size is its high-water
    mark, and a frame of a heavy drawing raises it once; played again, the same script
    must not raise it further: after the first minute's cycles it grows by less than 5 %,
    and nothing is logged as an error. The memory's curve is printed, every 10 s."""
    rng = random.Random(14)
    log = os.environ.get("HYDROSERVO_SESSION_LOG")
    with Page(browser, server.url("order=3&h=2e-5&v=0.01&x0=1e-4")) as p:
        p.started()
        start = time.monotonic()
        w = p.report()["widgets"]
        p.press(centre(w["mode Instant"]))
        p.press(centre(w["Preset"]))
        presets = sorted(k for k in p.report()["widgets"] if k.startswith("preset "))
        p.page.keyboard.press("Escape")
        p.next_frames()
        check(len(presets) >= 3, f"presets {presets}")
        for tab in TABS:
            p.press(centre(p.report()["widgets"]["tab " + tab]))
        script = []
        for _ in range(16):
            kind = rng.choice(["slider", "slider", "slider", "tab", "mode", "preset", "key"])
            if kind == "slider":
                step = (kind, rng.choice(SLIDERS), rng.random(), rng.random(), rng.randint(3, 12))
            elif kind == "tab":
                step = (kind, rng.choice(TABS))
            elif kind == "mode":
                step = (kind, rng.choice(["Live", "Instant"]))
            elif kind == "preset":
                step = (kind, rng.choice(presets))
            else:
                step = (kind, "r")
            script.append((step, rng.randint(1, 8)))
        curve = [(round(time.monotonic() - start), p.report()["wasm_memory_bytes"])]
        cycles = []  # (end time, memory) of each pass of the script
        next_sample = curve[0][0] + 10.0
        # Passes go on while another fits in SESSION_SECONDS (from the page's start).
        while not cycles or 2 * cycles[-1][0] - (cycles[-2][0] if len(cycles) > 1 else
                                                 curve[0][0]) <= SESSION_SECONDS:
            # Every pass starts from the same state (tab, mode, scenario), so that a pass
            # played again meets the same drawings: the state a pass ends in is not the
            # state the first began in, and a heavy run shown first in another tab would
            # raise the high-water mark once, late, without any leak.
            for step in (("tab", TABS[-1]), ("mode", "Instant"), ("preset", presets[0])):
                w = p.report()["widgets"]
                if step[0] == "preset":
                    p.press(centre(w["Preset"]))
                    p.press(centre(p.report()["widgets"][step[1]]))
                else:
                    p.press(centre(w[f"{step[0]} {step[1]}"]))
                p.next_frames()
            for step, frames in script:
                w = p.report()["widgets"]
                kind = step[0]
                if kind == "slider":
                    rect = w[step[1]]
                    y = (rect[1] + rect[3]) / 2
                    # The rail is 100 points wide from the slider's left edge.
                    a, b = rect[0] + 2 + 96 * step[2], rect[0] + 2 + 96 * step[3]
                    p.drag((a, y), (b, y), steps=step[4])
                elif kind in ("tab", "mode"):
                    p.press(centre(w[f"{kind} {step[1]}"]))
                elif kind == "preset":
                    p.press(centre(w["Preset"]))
                    p.press(centre(p.report()["widgets"][step[1]]))
                else:
                    p.page.keyboard.press(step[1])
                for _ in range(frames):
                    p.next_frames()
                t = time.monotonic() - start
                if t >= next_sample:
                    curve.append((round(t), p.report()["wasm_memory_bytes"]))
                    next_sample += 10.0
                if log:
                    q = p.report()
                    print(f"      {t:6.1f} s {kind:7} tab {q['tab']:12} mode {q['mode']:8} "
                          f"samples {q['run']['samples']:7} "
                          f"memory {q['wasm_memory_bytes'] / 2**20:6.1f} MB {q['link'][:80]}",
                          flush=True)
            cycles.append((time.monotonic() - start, p.report()["wasm_memory_bytes"]))
        check(not p.errors, f"errors in the page: {p.errors[:3]}")
        check(len(cycles) >= 3, f"{len(cycles)} passes of the script in {SESSION_SECONDS} s")
        # The memory after the passes that end in the first minute (at least one pass).
        first = [m for t, m in cycles if t <= 60] or [cycles[0][1]]
        growth = cycles[-1][1] / first[-1] - 1
        mb = [(t, round(m / 2**20, 1)) for t, m in curve]
        figures["session_memory_mb"] = mb
        figures["session_cycles"] = [(round(t), round(m / 2**20, 1)) for t, m in cycles]
        print(f"    session of {round(cycles[-1][0])} s, {len(cycles)} passes of a "
              f"{len(script)}-step script: wasm memory (MB) {mb}; after each pass "
              f"{figures['session_cycles']}; growth after the first minute "
              f"{100 * growth:.1f} %", flush=True)
        check(growth < 0.05, f"the wasm memory grew by {100 * growth:.1f} % after the first "
                             f"minute: {figures['session_cycles']}")


@test("core_speed_in_the_page")
def core_speed(browser, server):
    """Figures, not a pass/fail on time (issue 14): the core's speed cases
    (hydroservo::sim::speed) timed by the page's clock in the release build, beside the
    native figures of a release CLI when there is one (scripts/speed.sh builds it; the
    debug CLI's would mean nothing), with their ratio."""
    with Page(browser, server.url("order=3&h=2e-5&v=0.01&x0=1e-4")) as p:
        p.started()
        text = p.page.evaluate("() => window.hydroservo.speed(1.0)")
        wasm = json.loads(text)
        check(isinstance(wasm, list) and len(wasm) == 4, f"the page's speed(): {text[:300]}")
        for f in wasm:
            check(math.isfinite(f["seconds"]) and f["seconds"] > 0 and f["runs"] >= 5, f"{f}")
    native_cli = os.environ.get("HYDROSERVO_NATIVE_CLI", "target/release/hydroservo-cli")
    native = {}
    if Path(native_cli).exists():
        native = {f["name"]: f for f in json.loads(cli_at(native_cli, "speed", "--json"))}
        check(set(native) == {f["name"] for f in wasm}, f"cases {sorted(native)}")
    rows = []
    for f in wasm:
        n = native.get(f["name"])
        row = {"wasm_us": round(f["seconds"] * 1e6, 1)}
        line = f"    {f['name']:<26} wasm {f['seconds'] * 1e6:10.1f} µs"
        if n:
            row["native_us"] = round(n["seconds"] * 1e6, 1)
            row["ratio"] = round(f["seconds"] / n["seconds"], 2)
            line += f"   native {n['seconds'] * 1e6:10.1f} µs   wasm/native {row['ratio']:.2f}"
        rows.append((f["name"], row))
        print(line, flush=True)
    if not native:
        print(f"    (no native figures: {native_cli} is not built; scripts/speed.sh builds it)",
              flush=True)
    figures["core_speed"] = dict(rows)


@test("critical_values_equal_the_cli")
def critical_equal(browser, server):
    with Page(browser, server.url("order=3&h=2e-5&v=0.02&x0=1e-4")) as p:
        r = p.started()
        v = r["readouts"]["Ok"]
        native = json.loads(cli("critical", "--v", "0.02", "--h", "2e-5", "--tol", "1e-6", "--json"))
        page = {"x0_critical": v["x0_critical"], "amplitude": v["critical_orbit"][0],
                "period": v["critical_orbit"][1]}
        cli_v = {"x0_critical": native["x0_critical"], "amplitude": native["orbit"]["amplitude"],
                 "period": native["orbit"]["period"]}
        for k in page:
            check(rel(page[k], cli_v[k]) <= REL_TOL, f"{k}: page {page[k]!r}, CLI {cli_v[k]!r}")
        figures["critical"] = page
        print(f"    x0_c = {page['x0_critical']!r} m (page) vs {cli_v['x0_critical']!r} (CLI)")


@test("limit_cycle_equals_the_cli")
def cycle_equal(browser, server):
    with Page(browser, server.url("order=2&h=2e-5&x0=1e-4&manual=1&k=2014&t=0.01")) as p:
        r = p.started()
        v = r["readouts"]["Ok"]
        check(v["cycle"] is not None, f"no limit cycle: {v}")
        native = json.loads(cli("limit-cycle", "--order", "2", "--k", "2014", "--t", "0.01",
                                "--h", "2e-5", "--json"))
        for i, k in enumerate(["amplitude", "period"]):
            check(rel(v["cycle"][i], native[k]) <= REL_TOL,
                  f"{k}: page {v['cycle'][i]!r}, CLI {native[k]!r}")
        print(f"    A = {v['cycle'][0]!r} m (page) vs {native['amplitude']!r} (CLI)")


# Counts the audio contexts the page makes (wasm-bindgen's `new AudioContext()` finds the
# global at the call), before any of the page's scripts run.
COUNT_AUDIO_CONTEXTS = """
window.__audioContexts = 0;
const Original = window.AudioContext;
window.AudioContext = class extends Original {
    constructor(...a) { super(...a); window.__audioContexts += 1; }
};
"""


@test("listen_starts_at_the_press_and_hums_at_the_cycles_frequency")
def listen_in_the_page(browser, server):
    """Issue 40: no audio context before the press in the page, one after it (made by the
    press on Listen), no console error; report().audio says what is heard, and a
    second-order limit cycle's hum is at the CLI's 1/period within 0.5 %."""
    link = "order=2&manual=1&k=6000&t=0.001&h=0.00001&x0=0.00005&duration=0.3"
    with Page(browser, server.url(link),
              before=lambda page: page.add_init_script(COUNT_AUDIO_CONTEXTS)) as p:
        r = p.started()
        a = r["audio"]
        check(not a["on"] and a["context"] == "none", f"Listen before the press: {a}")
        time.sleep(0.3)
        check(p.page.evaluate("() => window.__audioContexts") == 0,
              "an audio context before the press")
        # Pressed with the pointer, as a lecturer does (the browser's user activation for
        # its autoplay rule); turned off below through the accessibility tree, as a screen
        # reader presses it.
        x0, y0, x1, y1 = r["widgets"]["Listen"]
        p.page.mouse.click((x0 + x1) / 2, (y0 + y1) / 2)
        r = p.wait(lambda q: q["audio"]["on"] and q["audio"]["seconds"] > 0
                   and q["audio"]["frequency"] is not None, "the sound after the press")
        a = r["audio"]
        check(p.page.evaluate("() => window.__audioContexts") == 1,
              f"{p.page.evaluate('() => window.__audioContexts')} audio contexts after the press")
        check(a["context"] in ("running", "suspended"), f"the context: {a['context']}")
        native = json.loads(cli("limit-cycle", "--order", "2", "--k", "6000", "--t", "0.001",
                                "--h", "1e-5", "--json"))
        f0 = 1.0 / native["period"]
        check(rel(a["frequency"], f0) <= 5e-3,
              f"heard {a['frequency']} Hz, the CLI's cycle {f0} Hz")
        check((a["quantity"], a["speed"]) == ("x", 1.0), f"{a}")
        check(a["sample_rate"] >= 8000 and 0.45 <= a["peak"] <= 0.5 + 1e-6, f"{a}")
        check(abs(a["seconds"] - 0.5) < 1e-3, f"{a['seconds']} s of sound")
        # The link keeps Listen; off again, the page fades out and makes no new context.
        check("listen=x" in r["link"], f"link {r['link']}")
        p.page.locator("#a11y_layer").get_by_role("button", name="Listen", exact=True).dispatch_event("click", timeout=5000)
        p.wait(lambda q: not q["audio"]["on"], "Listen off")
        check(p.page.evaluate("() => window.__audioContexts") == 1, "a second audio context")
        check(not p.errors, f"console errors: {p.errors}")
        print(f"    heard {a['frequency']:.3f} Hz against the cycle's {f0:.3f} Hz; "
              f"{a['seconds']} s at {a['sample_rate']} Hz, peak {a['peak']:.3f}, "
              f"context {a['context']}")


def tab_until_focused(page, target, limit):
    """Presses Tab until `target` (a locator) has the focus, at most `limit` times;
    returns how many presses it took."""
    presses = 0
    while presses < limit and not target.evaluate("e => e === document.activeElement"):
        page.keyboard.press("Tab")
        presses += 1
    return presses


@test("every_time_plot_is_heard_from_the_keyboard")
def plots_heard_by_keyboard(browser, server):
    """Issue 40 (Listen to a plot): Tab reaches each time plot's Listen button and Enter
    plays the plot as pitch: one audio context, made by that press; the run's extremes at
    the ends of the pitch range; a tick per reversal; no console error. The plot's
    description in the accessibility tree says what the sound will show."""
    link = "order=2&manual=1&k=6000&t=0.001&h=0.00001&x0=0.00005&duration=0.03&mode=instant"
    with Page(browser, server.url(link),
              before=lambda page: page.add_init_script(COUNT_AUDIO_CONTEXTS)) as p:
        p.started()
        layer = p.page.locator("#a11y_layer")
        described = layer.get_by_role("img", name="x(t): position against time")
        words = described.get_attribute("aria-description") or ""
        check("Listening plays x(t) as pitch over 4 s" in words, f"the description: {words!r}")
        presses = 0
        heard = []
        for name, key in [("x(t)", "x"), ("y(t)", "v"), ("z(t)", "a")]:
            button = layer.get_by_role("button", name=f"Listen to {name}")
            presses += tab_until_focused(p.page, button, 150 - presses)
            check(button.evaluate("e => e === document.activeElement"),
                  f"Listen to {name} not reached in {presses} presses of Tab")
            p.page.keyboard.press("Enter")
            r = p.wait(lambda q, key=key: (q["audio"].get("plot") or {}).get("plot") == key,
                       f"{name} to be heard")
            a = r["audio"]["plot"]
            check(a["playing"] and abs(a["seconds"] - 4.0) < 1e-3, f"{name}: {a}")
            low, high = a["pitch_range"]
            check(rel(low, a["low"]) < 5e-3 and rel(high, a["high"]) < 5e-3,
                  f"{name}: pitch {low}-{high} Hz for the range {a['low']}-{a['high']} Hz")
            check(a["ticks"] >= 10, f"{name}: {a['ticks']} ticks for a limit cycle")
            heard.append(f"{name} {a['ticks']} ticks")
        check(p.page.evaluate("() => window.__audioContexts") == 1,
              f"{p.page.evaluate('() => window.__audioContexts')} audio contexts")
        check(not p.errors, f"console errors: {p.errors}")
        print(f"    heard {', '.join(heard)}; first reached by {presses} presses of Tab in all")


@test("final_state_equals_the_cli")
def final_equal(browser, server):
    # A short run, live at the default speed, to its end.
    with Page(browser, server.url("order=3&h=2e-5&v=0.02&x0=1e-4&duration=0.004")) as p:
        r = p.wait(lambda q: q["run"]["finished"], "the run to finish", timeout=60)
        s = r["scenario"]
        out = cli("simulate", "--order", "3", "--v", repr(s["v"]), "--h", repr(s["h"]),
                  "--x0", repr(s["x0"]), "--t-end", repr(s["duration"]),
                  "--sample", repr(s["sample_interval"]), "--format", "csv")
        last = [float(x) for x in out.strip().splitlines()[-1].split(",")[:4]]
        page = r["run"]["last"]
        check(len(out.strip().splitlines()) - 1 == r["run"]["samples"],
              f"{r['run']['samples']} samples on the page, {len(out.strip().splitlines()) - 1} from the CLI")
        for name, a, b in zip(["t", "x", "dx/dt", "d2x/dt2"], page, last):
            check(rel(a, b) <= REL_TOL, f"{name}: page {a!r}, CLI {b!r}")
        print(f"    last sample {page} (page) vs {last} (CLI)")


@test("sine_response_equals_the_cli")
def sine_equal(browser, server):
    # A sine command on the v = 1 % loop, computed whole: the page's steady state read off
    # its run against the CLI's frequency response (a run to 600 periods at 64 samples a
    # period: another sample grid, so the fundamental agrees to its quadrature, 1e-5).
    link = "order=3&h=2e-5&v=0.01&x0=0&command=sine:4e-5:100&duration=0.2&mode=instant"
    with Page(browser, server.url(link)) as p:
        r = p.wait(lambda q: q["run"]["finished"] and q["response"] and q["response"]["settled"],
                   "the sine's steady state", timeout=60)
        c = r["command"]
        check(c["kind"] == "sine" and c["amplitude"] == 4e-5 and c["frequency"] == 100.0,
              f"command {c}")
        page = r["response"]
        native = json.loads(cli("bode", "--v", "0.01", "--h", "2e-5", "--amplitude", "4e-5",
                                "--from", "100", "--to", "200", "--points", "2", "--json"))
        row = native[0]
        check(row["f"] == 100.0, f"the CLI's first row is at {row['f']} Hz")
        check(row["steady"] == "periodic" and page["steady"] == "periodic",
              f"page {page['steady']}, CLI {row['steady']}")
        check(rel(page["gain"], row["gain"]) <= 1e-5,
              f"gain: page {page['gain']!r}, CLI {row['gain']!r}")
        check(abs(page["phase_deg"] - row["phase_deg"]) <= 1e-3,
              f"phase: page {page['phase_deg']!r}°, CLI {row['phase_deg']!r}°")
        print(f"    gain {page['gain']!r} (page) vs {row['gain']!r} (CLI), phase "
              f"{page['phase_deg']:.4f}° vs {row['phase_deg']:.4f}°")


@test("events_equal_the_cli")
def events_equal(browser, server):
    # The run's switchings, as the page's event log has them, against the CLI's JSON.
    with Page(browser, server.url("order=3&h=2e-5&v=0.02&x0=1.4e-4&duration=0.006&tab=motion")) as p:
        r = p.wait(lambda q: q["run"]["finished"], "the run to finish", timeout=60)
        s = r["scenario"]
        out = json.loads(cli("simulate", "--order", "3", "--v", repr(s["v"]), "--h", repr(s["h"]),
                             "--x0", repr(s["x0"]), "--t-end", repr(s["duration"]),
                             "--sample", repr(s["sample_interval"]), "--format", "json"))
        page, native = r["events"], out["events"]
        check(len(page) == len(native) and len(page) > 3,
              f"{len(page)} events on the page, {len(native)} from the CLI")
        kinds = {"Reversal": "reversal", "GapReversal": "gap_reversal", "Closure": "closure"}
        for i, (a, b) in enumerate(zip(page, native)):
            kind = b["kind"] if isinstance(b["kind"], str) else next(iter(b["kind"]))
            check(a["kind"] == kinds[kind], f"event {i}: {a['kind']} against {kind}")
            for k in ["t", "x", "xk"]:
                check(rel(a[k], b[k]) <= REL_TOL or abs(a[k] - b[k]) < 1e-15,
                      f"event {i} {k}: page {a[k]!r}, CLI {b[k]!r}")
        print(f"    {len(page)} events equal the CLI's")


@test("unstable_run_stops_and_recovers")
def recovers(browser, server):
    # In the instant view: the run is computed at once (live, at its 0.01 s/s, it took a
    # minute of the suite to reach its end), and stops as the live one does.
    with Page(browser, server.url("order=3&h=2e-5&v=0.02&x0=4e-4&duration=0.2&mode=instant")) as p:
        r = p.wait(lambda q: q["run"]["finished"], "the unstable run to stop", timeout=60)
        check("unstable" in r["run"]["status"] or "diverg" in r["run"]["status"],
              f"status {r['run']['status']}")
        check(all(math.isfinite(x) for x in r["run"]["last"]), "finite last state")
        # Dragging x0 to the middle of its rail (about 0) starts a run that decays.
        rect = r["widgets"]["Initial displacement x0 (µm)"]
        y = (rect[1] + rect[3]) / 2
        p.drag((rect[0] + 90, y), (rect[0] + 50, y))
        r2 = p.wait(lambda q: abs(q["scenario"]["x0"]) < 4e-4 and not q["run"]["finished"]
                    or "unstable" not in q["run"]["status"], "a new run")
        check(r2["notice"] is None, f"notice {r2['notice']}")
        check(not p.errors, f"console errors: {p.errors}")


LESSON_FILES = sorted(
    (Path(__file__).resolve().parents[2] / "crates" / "hydroservo-core" / "lessons").glob("*.json")
)
# Screenshots of every lesson step, to look at (not compared): target/e2e-lessons/.
SHOTS = Path(__file__).resolve().parents[2] / "target" / "e2e-lessons"


def blank(png):
    """Whether a screenshot looks blank (few colours, little spread)."""
    shot = Image.open(io.BytesIO(png)).convert("RGB")
    colours = len(shot.getcolors(1 << 24) or [])
    return colours < 100 or sum(ImageStat.Stat(shot).stddev) / 3 < 8, shot


@test("every_lesson_step_opens_from_its_link")
def lesson_steps(browser, server):
    SHOTS.mkdir(parents=True, exist_ok=True)
    lessons = [json.loads(f.read_text()) for f in LESSON_FILES]
    check(len(lessons) >= 4, f"{len(lessons)} lessons")
    opened = 0
    for lesson in lessons:
        for n, scene in enumerate(lesson["scenes"], start=1):
            link = f"lesson={lesson['id']}&step={n}"
            with Page(browser, server.url(link)) as p:
                r = p.wait(lambda q: q.get("lesson") and q["lesson"]["step"] == n
                           and q["frames"] >= 2, f"{link} to open")
                check(r["lesson"]["id"] == lesson["id"], f"{link}: {r['lesson']}")
                check(r["lesson"]["step_title"] == scene["title"], f"{link}: {r['lesson']}")
                check(r["lesson"]["steps"] == len(lesson["scenes"]), f"{link}: {r['lesson']}")
                check(r["link"] == link, f"{link}: the page's link is {r['link']}")
                check(r["outcome_hidden"] == ("question" in scene), f"{link}: outcome_hidden")
                check(r["notice"] is None, f"{link}: notice {r['notice']}")
                time.sleep(0.3)
                png = p.page.screenshot()
                is_blank, _ = blank(png)
                check(not is_blank, f"{link}: the page looks blank")
                (SHOTS / f"{lesson['id']}-{n}.png").write_bytes(png)
                check(not p.errors, f"{link}: console errors {p.errors}")
                # The same step in the projector look, as a lecturer would show it: its
                # key (P) in the same page (projector_look_from_a_link opens it by link).
                p.page.keyboard.press("p")
                r = p.wait(lambda q: q["projector"] is True, f"{link}: the projector look")
                check(r["lesson"]["step"] == n, f"{link}: the step became {r['lesson']}")
                p.next_frames()
                time.sleep(0.3)
                png = p.page.screenshot()
                is_blank, _ = blank(png)
                check(not is_blank, f"{link} projected: the page looks blank")
                white = white_fraction(png)
                check(white >= 0.5, f"{link} projected: only {white:.0%} of the page white")
                (SHOTS / f"{lesson['id']}-{n}-projector.png").write_bytes(png)
                check(not p.errors, f"{link} projected: console errors {p.errors}")
            opened += 1
    figures["lesson_steps"] = opened
    print(f"    {opened} steps opened, each also in the projector look; screenshots in {SHOTS}")


def white_fraction(png):
    """The part of a screenshot that is white (grey level 250 or more)."""
    shot = Image.open(io.BytesIO(png)).convert("L")
    levels = getattr(shot, "get_flattened_data", shot.getdata)()
    return sum(1 for v in levels if v >= 250) / (shot.width * shot.height)


@test("projector_look_from_a_link")
def projector(browser, server):
    with Page(browser, server.url("lesson=paper&step=7&projector=1")) as p:
        r = p.wait(lambda q: q.get("lesson") and q["frames"] >= 2, "the projector look")
        check(r["projector"] is True, f"projector {r['projector']}")
        check(r["link"].endswith("&projector=1"), r["link"])
        time.sleep(0.5)
        png = p.page.screenshot()
        (SHOTS / "projector-paper-7.png").write_bytes(png)
        white = white_fraction(png)
        print(f"    projector look: {white:.0%} of the page white")
        check(white >= 0.5, f"only {white:.0%} of the page is white in the projector look")
        check(not p.errors, f"console errors {p.errors}")


@test("a_question_is_answered_in_the_page")
def question(browser, server):
    with Page(browser, server.url("lesson=third-order&step=2")) as p:
        r = p.wait(lambda q: q.get("lesson") and q["frames"] >= 2, "the question")
        check(r["outcome_hidden"], "the run is shown before the answer")
        card = r["widgets"]["Question"]
        shot = p.page.screenshot()
        (SHOTS / "question-third-order-2.png").write_bytes(shot)
        # The three fate buttons sit under the prompt, in the card's middle column: the
        # first ("dies out") is the right answer at v = 1 % (below v*), which the CLI says.
        out = cli("critical", "--v", "0.01", "--h", "2e-5")
        check("every x0 decays" in out, out)
        x = (card[0] + card[2]) / 2
        hit = None
        for y in range(int(card[1]) + 150, int(card[1]) + 450, 6):
            p.page.mouse.click(x, y)
            p.next_frames()
            q = p.report()
            if not q["outcome_hidden"]:
                hit = q
                break
        check(hit is not None, "no answer button was found in the card")
        check(hit["lesson"]["right"] is True, f"the first answer was judged {hit['lesson']}")
        # The verdict is said in the page's live region (a screen reader hears it).
        said = ""
        end = time.monotonic() + 10
        while time.monotonic() < end and not said.startswith("Right."):
            said = p.page.locator("#a11y_status").text_content() or ""
            time.sleep(0.1)
        check(said.startswith("Right."), f"the live region said {said!r}")
        # The run's words are given once the answer is in, not before.
        check(hit["described"] is not None and "Position x" in hit["described"]["x"],
              f"described {hit.get('described')}")
        check(r["described"] is None, "the words were given while the question hid the run")
        check(not p.errors, f"console errors {p.errors}")


@test("a_record_is_fitted_in_the_page")
def fit_in_page(browser, server):
    """Issue 16 in the page: a record opened through the browser's file chooser (the
    "Open CSV" button) and then one dropped on the canvas, each read; the fit run across
    frames gives what the CLI's fit gives on the same file (same Rust code, natively and
    in wasm); "Load into the controls" sets the scenario; a bad file is refused by line."""
    tmp = Path(tempfile.mkdtemp(prefix="hydroservo-fit-"))
    record = tmp / "record.csv"
    record.write_text(cli("simulate", "--v", "0.013", "--h", "15e-6", "--x0", "8e-5",
                          "--t-end", "0.03", "--sample", "2e-5"))
    expected = json.loads(cli("fit", "--data", str(record), "--json"))
    with Page(browser, server.url("tab=analysis&view=fit")) as p:
        r = p.wait(lambda q: "Open CSV" in q["widgets"], "the Open CSV button")
        with p.page.expect_file_chooser() as chooser:
            p.press(centre(r["widgets"]["Open CSV"]))
        chooser.value.set_files(str(record))
        r = p.wait(lambda q: q["fit"]["record"] and "Fit" in q["widgets"], "the record read")
        rows = len(record.read_text().strip().splitlines()) - 1
        check(r["fit"]["record"][1] == rows, f"samples {r['fit']['record']}, file {rows}")
        p.press(centre(r["widgets"]["Fit"]))
        r = p.wait(lambda q: q["fit"]["estimates"] or q["fit"]["error"], "the fit", timeout=60)
        check(r["fit"]["error"] is None, r["fit"]["error"])
        for key in ["h", "v", "x0"]:
            got, want = r["fit"]["estimates"][key], expected[key]
            check(rel(got, want) < 1e-6, f"{key}: page {got}, CLI {want}")
        figures["fit_frame_ms"] = r.get("frame_ms")
        figures["fit_longest_step_ms"] = r["fit"]["longest_step_ms"]
        figures["fit_preparing_ms"] = r["fit"]["preparing_ms"]
        # The button where it rests (read after the results' first frames), pressed again
        # if a press did not take. Once on a loaded CI machine one press left the scenario
        # unchanged; the cause is not known (perhaps a press held past egui's 0.8 s click
        # limit), and the test says when it had to press again.
        for attempt in range(3):
            p.next_frames()
            r = p.wait(lambda q: "Load into the controls" in q["widgets"], "the load button")
            p.press(centre(r["widgets"]["Load into the controls"]))
            try:
                r = p.wait(lambda q: rel(q["scenario"]["h"], expected["h"]) < 1e-9,
                           "the fitted scenario", timeout=10)
                break
            except AssertionError:
                if attempt == 2:
                    raise
                print(f"    the load button's press {attempt + 1} did not take; pressed again")
        check(rel(r["scenario"]["v"], expected["v"]) < 1e-9, f"scenario {r['scenario']}")
        # A bad file dropped on the canvas: refused with its line, the record stays.
        drop(p, "bad.csv", "text", "t_s,x_m\n0,1e-4\n1e-4,oops\n")
        r = p.wait(lambda q: q["fit"]["refused"], "the dropped file refused")
        check("line 3" in r["fit"]["refused"], r["fit"]["refused"])
        check(r["fit"]["record"][0] == "record.csv", f"record {r['fit']['record']}")
        check(not p.errors, f"console errors {p.errors}")


# A file dropped on the canvas, as the browser delivers one: made in the page from a spec
# (so that large files need not cross from Python): "text" (a string), "b64" (bytes),
# "repeat" (a string n times), "utf16" (a string as UTF-16 LE with its byte-order mark),
# "rows" (n rows of a release record in t_s,x_m).
DROP_JS = """([name, kind, a, n]) => {
    let body;
    if (kind === "text") body = [a];
    else if (kind === "b64") body = [Uint8Array.from(atob(a), (c) => c.charCodeAt(0))];
    else if (kind === "repeat") body = [a.repeat(n)];
    else if (kind === "utf16") {
        const u = new Uint16Array(a.length + 1);
        u[0] = 0xfeff;
        for (let i = 0; i < a.length; i++) u[i + 1] = a.charCodeAt(i);
        body = [u];
    } else if (kind === "rows") {
        const lines = ["t_s,x_m"];
        for (let i = 0; i < n; i++) {
            const t = i * 2e-5;
            lines.push(`${t},${(1e-4 * Math.exp(-t / 0.01) * Math.cos(2000 * t)).toExponential(9)}`);
        }
        body = [lines.join("\\n") + "\\n"];
    }
    const dt = new DataTransfer();
    dt.items.add(new File(body, name));
    const canvas = document.querySelector("canvas");
    for (const type of ["dragenter", "dragover", "drop"]) {
        canvas.dispatchEvent(new DragEvent(type, {dataTransfer: dt, bubbles: true, cancelable: true}));
    }
}"""


def drop(p, name, kind, a="", n=0):
    p.page.evaluate(DROP_JS, [name, kind, a, n])


def scene_file(titles, crlf=False):
    text = json.dumps({"format": "hydroservo-scenes/1", "id": "lecture", "title": "Fuzz lecture",
                       "scenes": [{"title": t, "caption": f"The scene {t}.",
                                   "link": "order=3&h=2e-5&v=0.01&x0=1e-4"} for t in titles]},
                      indent=2)
    return text.replace("\n", "\r\n") if crlf else text


@test("a_panic_shows_a_notice_and_loses_nothing")
def crash_notice(browser, server):
    """Issue 28: a panic while running (made by the test hook, which only a page served
    from the loopback address honours) shows a notice over the canvas in words, with the
    link of the scenario that was open and a reload button; the settings and the scenes,
    saved as they changed, are there again after the reload."""
    with Page(browser, server.url("order=3&h=2e-5&v=0.01&x0=1e-4")) as p:
        r = p.started()
        rect = r["widgets"]["Backlash h (µm)"]
        y = (rect[1] + rect[3]) / 2
        p.drag((rect[0] + 25, y), (rect[0] + 60, y))
        p.wait(lambda q: q["scenario"]["h"] != 2e-5, "h to change")
        # Then the scenes (their dialog opens over the controls).
        drop(p, "lecture.json", "text", scene_file(["First look", "Second look"]))
        r = p.wait(lambda q: q["lecture"]["scenes"] == ["First look", "Second look"], "the scenes")
        link = r["link"]
        time.sleep(1.0)  # the store follows within AUTOSAVE_S (0.5 s)
        stored = p.page.evaluate("() => localStorage.getItem('hydroservo')")
        check(stored and "Second look" in stored, f"the store: {str(stored)[:200]}")
        check(p.page.evaluate("() => hydroservo.panicForTest()") is True, "the hook refused")
        p.page.wait_for_selector("#crash", timeout=10000)
        text = p.page.inner_text("#crash")
        check("stopped" in text and "Reload" in text, f"the notice says: {text[:300]}")
        check(p.page.get_attribute("#crash", "role") == "alertdialog", "the notice's role")
        href = p.page.get_attribute("#crash_link", "href")
        check(href.endswith("#" + link), f"the notice's link {href}, the app's {link}")
        message = p.page.text_content("#crash_message")
        check("panicForTest" in message, f"the message: {message}")
        frames = p.report()["frames"]
        time.sleep(0.3)
        check(p.report()["frames"] == frames, "the app still draws after the panic")
        p.errors.clear()  # the panic is logged as an error, as it should be
        p.page.click("#crash_reload")
        r = p.wait(lambda q: q["frames"] >= 2 and q["lecture"]["scenes"], "the reloaded app")
        check(r["lecture"]["scenes"] == ["First look", "Second look"], f"scenes {r['lecture']}")
        check(r["link"] == link, f"link {r['link']} against {link}")
        check(rel(r["scenario"]["h"], float(dict(urllib.parse.parse_qsl(link))["h"])) < 1e-12,
              f"scenario {r['scenario']}")
        check(p.page.query_selector("#crash") is None, "the notice is still there")
        check(not p.errors, f"console errors after the reload: {p.errors}")


@test("hostile_files_are_refused_in_words")
def hostile_files(browser, server):
    """Issue 28: malformed scene files and records dropped on the canvas (random bytes,
    mutated scene files, files too large, deep JSON, 100,000 rows, UTF-16, a BOM, CRLF) and
    malformed lesson links: each is read or refused in words; none panics, freezes the
    page or loses what was loaded before."""
    rng = random.Random(28)
    good = scene_file(["Kept one", "Kept two"])
    counts = {"read": 0, "refused": 0}
    with Page(browser, server.url("order=3&h=2e-5&v=0.01&x0=1e-4")) as p:
        p.started()
        drop(p, "base.json", "text", good)
        p.wait(lambda q: q["lecture"]["scenes"] == ["Kept one", "Kept two"], "the lecture")
        drop(p, "base.csv", "rows", n=2000)
        p.wait(lambda q: q["fit"]["record"] and q["fit"]["record"][0] == "base.csv", "the record")
        scenes, record = ["Kept one", "Kept two"], ["base.csv", 2000]

        def outcome(name, is_record, timeout=30.0):
            """Waits for the app's word on `name`: True read, False refused."""
            def said(q):
                if is_record:
                    rec, refused = q["fit"]["record"], q["fit"]["refused"] or ""
                    return (rec and rec[0] == name) or name in refused
                msg = q["scenes_message"]
                return msg is not None and name in msg[1]
            q = p.wait(said, f"a word on {name}", timeout=timeout)
            if is_record:
                read = q["fit"]["record"][0] == name
                words = q["fit"]["refused"]
            else:
                read = not q["scenes_message"][0]
                words = q["scenes_message"][1]
            check(read or (words and len(words) > len(name) + 10), f"{name}: no reason: {words}")
            return q, read

        def check_kept(q, name):
            check(q["lecture"]["scenes"] == scenes, f"{name}: the scenes became {q['lecture']}")
            check(q["fit"]["record"] == record, f"{name}: the record became {q['fit']['record']}")
            check(p.page.query_selector("#crash") is None, f"{name}: the page panicked")
            check(not p.errors, f"{name}: console errors {p.errors[:2]}")

        def scene_case(name, kind, a="", n=0, expect=None):
            nonlocal scenes
            drop(p, name, kind, a, n)
            q, read = outcome(name, False)
            if expect is not None:
                check(read == expect, f"{name}: read {read}, expected {expect}: "
                                      f"{q['scenes_message']}")
            counts["read" if read else "refused"] += 1
            if read:
                scenes = q["lecture"]["scenes"]
            check_kept(q, name)

        def record_case(name, kind, a="", n=0, expect=None, timeout=30.0):
            nonlocal record
            drop(p, name, kind, a, n)
            q, read = outcome(name, True, timeout)
            if expect is not None:
                check(read == expect, f"{name}: read {read}, expected {expect}: {q['fit']}")
            counts["read" if read else "refused"] += 1
            if read:
                record = q["fit"]["record"]
            check_kept(q, name)

        b64 = lambda data: __import__("base64").b64encode(data).decode()  # noqa: E731
        for i in range(12):
            size = rng.choice([1, 7, 100, 4096, 65536])
            scene_case(f"random{i}.json", "b64", b64(rng.randbytes(size)), expect=False)
            record_case(f"random{i}.csv", "b64", b64(rng.randbytes(size)), expect=False)
        raw = bytearray(good.encode())
        for i in range(24):
            m = bytearray(raw)
            for _ in range(rng.randint(1, 6)):
                j = rng.randrange(len(m))
                m[j] = rng.choice([rng.randrange(256), ord('"'), ord("{"), ord("]"), 0])
            scene_case(f"mutated{i}.json", "b64", b64(bytes(m)))
        scene_case("empty.json", "text", "", expect=False)
        scene_case("truncated.json", "text", good[: len(good) // 2], expect=False)
        scene_case("deep.json", "repeat", "[", 200000, expect=False)
        scene_case("deep-object.json", "repeat", '{"a":', 100000, expect=False)
        scene_case("huge.json", "repeat", " ", 9 << 20, expect=False)
        scene_case("other-format.json", "text", '{"format": "something-else/1"}', expect=False)
        scene_case("many.json", "text", scene_file([f"s{i}" for i in range(65)]), expect=False)
        scene_case("long-title.json", "text", scene_file(["x" * 5000]), expect=False)
        scene_case("utf16.json", "utf16", scene_file(["UTF-16 one"]), expect=True)
        scene_case("bom.json", "text", "\ufeff" + scene_file(["BOM one"]), expect=True)
        scene_case("crlf.json", "text", scene_file(["CRLF one", "CRLF two"], crlf=True),
                   expect=True)
        check(scenes == ["CRLF one", "CRLF two"], f"the last lecture read: {scenes}")
        csv = cli("simulate", "--v", "0.01", "--h", "2e-5", "--x0", "1e-4", "--t-end", "0.01",
                  "--sample", "2e-5")
        record_case("rows.csv", "rows", n=100000, expect=True, timeout=60)
        check(record == ["rows.csv", 100000], f"record {record}")
        record_case("utf16.csv", "utf16", csv, expect=True)
        record_case("bom.csv", "text", "\ufeff" + csv, expect=True)
        record_case("crlf.csv", "text", csv.replace("\n", "\r\n"), expect=True)
        record_case("nan.csv", "text", "t_s,x_m\n" + "".join(f"{i}e-5,NaN\n" for i in range(50)),
                    expect=False)
        record_case("one-line.csv", "repeat", "1,", 3 << 20, expect=False)
        record_case("huge.csv", "repeat", "0,0\n", 17 << 20, expect=False)
        record_case("header-only.csv", "text", "t_s,x_m\n", expect=False)
        print(f"    {counts['read']} files read, {counts['refused']} refused in words; "
              f"the lecture and the record kept through each refusal")
        figures["hostile_files"] = counts
    # Malformed lesson and scene links: each opens a valid scenario with a notice.
    links = ["lesson=nosuch&step=1", "lesson=backlash&step=999", "lesson=backlash&step=-1",
             "scenes=!!!notbase64", "scenes=" + "A" * 5000, "lesson=backlash&step=1&h=oops",
             "%ZZ%", "&&&==&", "x0=1e308&h=-1", "order=3&order=2"]
    for link in links:
        with Page(browser, server.url(link)) as p:
            r = p.started()
            check(r["scenario"]["order"] in (2, 3), f"{link}: scenario {r['scenario']}")
            check(r["notice"], f"{link}: no notice")
            check(not p.errors, f"{link}: console errors {p.errors[:2]}")
    figures["hostile_links"] = len(links)
    print(f"    {len(links)} malformed links opened a valid scenario with a notice")


@test("works_offline_after_the_first_visit")
def offline(browser, server):
    with Page(browser, server.url("order=3&h=2e-5&v=0.02&x0=1e-4")) as p:
        page = p.page
        page.wait_for_function("() => navigator.serviceWorker.controller !== null", timeout=30000)
        page.wait_for_function(
            """async () => {
                const keys = await caches.keys();
                for (const k of keys) {
                    const c = await caches.open(k);
                    const reqs = await c.keys();
                    if (reqs.some((r) => r.url.endsWith('_bg.wasm'))) return true;
                }
                return false;
            }""", timeout=30000)
        server.stop()
        # The server is gone: a request for a file the cache does not have now fails.
        gone = page.evaluate("() => fetch('/not-cached-probe').then(() => false, () => true)")
        check(gone, "the server still answers")
        p.errors.clear()  # the probe's failed load is logged as an error
        page.reload()
        page.wait_for_function(
            "() => window.hydroservo && JSON.parse(window.hydroservo.report()).frames >= 2",
            timeout=30000)
        r = p.report()
        check(page.evaluate("() => document.getElementById('loading_text') === null"),
              "the loading text is still there")
        check(r["scenario"]["x0"] == 1e-4, f"scenario {r['scenario']}")
        check(not p.errors, f"console errors: {p.errors}")

# The controls panel's controls, by role and accessible name, as a screen reader finds
# them in the page's accessibility tree (src/ui/a11y).
PANEL_CONTROLS = [
    ("combobox", "Preset"), ("radio", "2nd (incompressible)"), ("radio", "3rd (compressible)"),
    ("slider", "Backlash h (µm)"), ("spinbutton", "Backlash h (µm)"),
    ("slider", "Air volume ratio v (%)"), ("spinbutton", "Air volume ratio v (%)"),
    ("slider", "Initial displacement x0 (µm)"), ("spinbutton", "Initial displacement x0 (µm)"),
    ("combobox", "Initial backlash"), ("combobox", "Command"),
    ("checkbox", "Set K, T, ζ by hand"), ("combobox", "Integrator"),
    ("spinbutton", "Duration (ms)"), ("button", "Reset to defaults"),
]
INTERACTIVE = ("button", "slider", "spinbutton", "checkbox", "radio", "combobox", "textbox",
               "tab", "link", "switch", "menuitem")


@test("screen_readers_find_every_control")
def screen_readers_find_every_control(browser, server):
    with Page(browser, server.url()) as p:
        p.started()
        time.sleep(0.3)
        r = p.report()
        tree = p.page.locator("#a11y_layer").aria_snapshot()
        lines = [line.strip() for line in tree.splitlines()]
        for role, name in PANEL_CONTROLS:
            check(f'- {role} "{name}"' in " ".join(lines) or
                  any(line.startswith(f'- {role} "{name}"') for line in lines),
                  f"no {role} named {name!r} in the tree:\n{tree[:1500]}")
        unnamed = [line for line in lines
                   if any(line == f"- {role}" or line.startswith(f"- {role} [")
                          or line == f"- {role}:" for role in INTERACTIVE)]
        check(not unnamed, f"controls without a name: {unnamed}")
        named = sum(1 for line in lines
                    if any(line.startswith(f'- {role} "') for role in INTERACTIVE))
        # The values are the app's: v in %, h in µm.
        v = p.page.get_by_role("slider", name="Air volume ratio v (%)")
        now = float(v.get_attribute("aria-valuenow"))
        check(abs(now - r["scenario"]["v"] * 100) < 1e-9, f"v slider at {now}, v = {r['scenario']['v']}")
        h = p.page.get_by_role("slider", name="Backlash h (µm)")
        check(abs(float(h.get_attribute("aria-valuenow")) - r["scenario"]["h"] * 1e6) < 1e-6,
              "h slider's value")
        # A readout is text a screen reader reads.
        check(any(line.startswith("- text:") and "Fate" in line for line in lines),
              "the fate readout is not text in the tree")
        figures["a11y_named_controls"] = named
        figures["a11y_nodes"] = r["a11y"]["nodes"]
        print(f"    {named} named controls, {r['a11y']['nodes']} nodes mirrored")
        check(not p.errors, f"console errors: {p.errors}")


@test("keyboard_alone_reaches_and_changes_v")
def keyboard_alone_reaches_and_changes_v(browser, server):
    with Page(browser, server.url()) as p:
        r0 = p.started()
        v = p.page.get_by_role("slider", name="Air volume ratio v (%)")
        presses = tab_until_focused(p.page, v, 80)
        check(v.evaluate("e => e === document.activeElement"),
              f"the v slider not reached in {presses} presses of Tab")
        p.page.keyboard.press("ArrowRight")
        r1 = p.wait(lambda r: r["scenario"]["v"] != r0["scenario"]["v"], "v to change by a key")
        check(r1["scenario"]["v"] > r0["scenario"]["v"], f"ArrowRight: v {r1['scenario']['v']}")
        p.page.keyboard.press("PageDown")
        r2 = p.wait(lambda r: r["scenario"]["v"] < r1["scenario"]["v"], "v to step down by ten")
        up = r1["scenario"]["v"] - r0["scenario"]["v"]
        down = r1["scenario"]["v"] - r2["scenario"]["v"]
        # Ten of egui's steps (each rounded to the slider's precision): far more than one.
        check(8 * up < down < 12 * up, f"Page Down moved {down}, one step {up}")
        check(p.page.get_by_role("slider", name="Air volume ratio v (%)")
              .get_attribute("aria-valuenow") == f"{r2['scenario']['v'] * 100:g}"
              or abs(float(v.get_attribute("aria-valuenow")) - r2["scenario"]["v"] * 100) < 1e-9,
              "the tree says the new value")
        figures["a11y_presses_to_v"] = presses + 1
        print(f"    v reached by {presses} presses of Tab and changed by one more")
        # On to x0 (past v's typed field), to its far end: the run that died out in the play
        # now does not, which the live region says once (it said nothing at the start).
        status = p.page.locator("#a11y_status")
        check(status.count() == 0 or not status.text_content(), "the live region spoke at the start")
        x0 = p.page.get_by_role("slider", name="Initial displacement x0 (µm)")
        for _ in range(4):
            if x0.evaluate("e => e === document.activeElement"):
                break
            p.page.keyboard.press("Tab")
        check(x0.evaluate("e => e === document.activeElement"), "Tab did not go on to x0")
        p.page.keyboard.press("End")
        p.wait(lambda r: r["scenario"]["x0"] > 1e-3, "x0 at its end")
        said = ""
        end = time.monotonic() + 10
        while time.monotonic() < end and not said:
            said = (status.text_content() or "") if status.count() else ""
            time.sleep(0.1)
        check(said.startswith("Fate: ") and "dies out" not in said,
              f"the live region says {said!r}")
        print(f"    the live region said {said!r}")
        check(status.get_attribute("aria-live") == "polite", "the live region is not polite")
        check(not p.errors, f"console errors: {p.errors}")

# The page's main states for axe-core: each tab, a lesson step with its question, a dialog.
AXE_STATES = [
    ("default page", ""),
    ("Time plots tab", "#tab=time"),
    ("Phase space tab", "#tab=phase"),
    ("Projections tab", "#tab=projections"),
    ("Motion tab", "#tab=motion"),
    ("Analysis tab", "#tab=analysis"),
    ("stability map", "#order=3&h=0.00004&v=0.02&x0=0.0001&duration=0.1&tab=analysis&view=map"),
    ("lesson step", "#lesson=second-order&step=2"),
]


def axe_violations(page):
    """axe-core's serious and critical violations on the page, as (rule, count, example)."""
    path = os.environ.get("HYDROSERVO_AXE_JS", "")
    check(path and Path(path).is_file(),
          "axe-core is missing (scripts/browser-tools.sh installs it: HYDROSERVO_AXE_JS)")
    page.add_script_tag(content=Path(path).read_text())
    found = page.evaluate("""async () => {
        const r = await axe.run(document, {resultTypes: ['violations']});
        return r.violations.map(v => [v.id, v.impact, v.nodes.length,
                                      v.nodes[0].html.slice(0, 160)]);
    }""")
    return [(rule, n, html) for rule, impact, n, html in found
            if impact in ("serious", "critical")], len(found)


@test("axe_finds_no_serious_violation")
def axe_finds_no_serious_violation(browser, server):
    summary = {}
    bad = []
    for name, fragment in AXE_STATES + [("keyboard shortcuts dialog", None)]:
        with Page(browser, server.url() + (fragment or "")) as p:
            p.started()
            if fragment is None:
                p.page.locator("canvas").focus()
                p.page.keyboard.type("?")
                p.wait(lambda r: True, "a frame")
                time.sleep(0.3)
            time.sleep(0.3)
            if fragment is None:
                check(p.page.get_by_role("dialog").count() >= 1, "the dialog did not open")
            if "lesson=" in (fragment or ""):
                check(p.report().get("lesson"), "the lesson did not open")
            serious, total = axe_violations(p.page)
            summary[name] = {"serious_or_critical": len(serious), "all": total}
            bad += [f"{name}: {rule} x{n} ({html})" for rule, n, html in serious]
    figures["axe"] = summary
    print(f"    axe-core per state (serious or critical / all rules violated): "
          + "; ".join(f"{k} {v['serious_or_critical']}/{v['all']}" for k, v in summary.items()))
    check(not bad, "serious or critical violations:\n  " + "\n  ".join(bad))


@test("a_parent_page_drives_two_embedded_instances")
def embedded_instances(browser, server):
    # assets/embed-example.html: two instances (v = 1 % and 3 %) in iframes, driven by the
    # page through postMessage (crates/hydroservo-core/src/session/embed.rs).
    with Page(browser, server.url().rstrip("/") + "/embed-example.html") as p:
        page = p.page

        def received(pred, what, timeout=60.0):
            end = time.monotonic() + timeout
            while time.monotonic() < end:
                got = [m for m in page.evaluate("() => window.received") if pred(m)]
                if got:
                    return got
                time.sleep(0.1)
            brief = [(m["from"], m["message"].get("event") or m["message"].get("id"),
                      m["message"].get("ok"),
                      m["message"].get("report", {}).get("run", {}).get("status"))
                     for m in page.evaluate("() => window.received")]
            raise AssertionError(f"timed out waiting for {what}: {brief}")

        def both_ready(m):
            ready = [x for x in page.evaluate("() => window.received")
                     if x["message"].get("event") == "ready"]
            return len({x["from"] for x in ready}) == 2 and m in ready
        ready = received(both_ready, "both instances ready")
        vs = {m["from"]: m["message"]["report"]["scenario"]["v"] for m in ready}
        check(vs == {"low": 0.01, "high": 0.03}, f"the ready reports' v: {vs}")
        frames = {n: page.frame_locator(f"#{n}") for n in ("low", "high")}

        def frame_report(name):
            return json.loads(frames[name].locator("canvas").evaluate(
                "() => window.hydroservo.report()"))

        for name, f in frames.items():
            r = frame_report(name)
            check(r["embed"] == {"controls": False}, f"{name}: embed {r.get('embed')}")
            check(r["tab"] == "time", f"{name}: tab {r['tab']}")
            # Compact: the time controls, no menus, no tab bar, no control panel.
            check(f.get_by_role("button", name="Lessons").count() == 0, f"{name}: a Lessons menu")
            check(f.get_by_role("slider", name="Air volume ratio v (%)").count() == 0,
                  f"{name}: the control panel is shown")
            check(f.get_by_role("button", name="Phase space").count() == 0, f"{name}: a tab bar")
            check(f.get_by_role("link", name="Open the whole page").count() == 1,
                  f"{name}: no link to the whole page")
        # The page sets x0 = 40 µm in both (below the 3 % loop's critical 64 µm).
        page.fill("#x0", "40")
        page.click("#set")
        replies = received(lambda m: m["message"].get("ok")
                           and abs(m["message"]["report"]["scenario"]["x0"] - 4e-5) < 1e-12,
                           "the replies")
        check(all(m["message"]["ok"] for m in replies), f"replies {replies}")
        check({m["from"] for m in replies} == {"low", "high"}, "a reply from each")
        high = frame_report("high")
        check(abs(high["scenario"]["x0"] - 4e-5) < 1e-12, f"x0 {high['scenario']['x0']}")
        check("embed=1" in high["link"], f"link {high['link']}")
        # The 3 % run's fate changed from growth to decay: the page is told.
        fate = received(lambda m: m["from"] == "high" and m["message"].get("event") == "fate",
                        "the fate event")
        check(fate[-1]["message"]["fate"] == "converged", f"fate {fate[-1]}")
        # A bad value is refused in words, with the request's id; nothing changes.
        page.evaluate("""() => document.getElementById('low').contentWindow.postMessage(
            {hydroservo: 'set', id: 'bad', settings: {v: 'abc'}}, '*')""")
        bad = received(lambda m: m["message"].get("id") == "bad", "the refusal")[0]["message"]
        check(bad["ok"] is False and "abc" in bad["error"], f"refusal {bad}")
        low = frame_report("low")
        check(low["scenario"]["v"] == 0.01, f"v changed to {low['scenario']['v']}")
        # Restart both and pause them from the page (a live run of this length is over in
        # a few seconds, and a finished run is not paused but completed).
        page.click("#restart")
        page.click("#pause")
        received(lambda m: m["message"].get("hydroservo") == "reply"
                 and m["message"].get("ok")
                 and m["message"]["report"]["run"]["status"] == "paused", "paused")
        figures["embed_messages"] = len(page.evaluate("() => window.received"))
        check(not p.errors, f"console errors: {p.errors}")


@test("the_3d_view_turns_by_the_keyboard_in_the_page")
def view_by_keyboard(browser, server):
    # The 3D view's element in the page's tree takes the arrows, + and Home (the layer
    # gives them to egui as keys).
    with Page(browser, server.url("tab=phase")) as p:
        r0 = p.started()
        view = p.page.get_by_role("img", name="Phase space view")
        if view.count() == 0:
            view = p.page.locator("[aria-label='Phase space view']")
        check(view.count() == 1, "no element for the 3D view")
        view.first.focus()
        p.next_frames()
        p.page.keyboard.press("ArrowRight")
        r1 = p.wait(lambda r: r["camera"][0] != r0["camera"][0], "the view turned")
        p.page.keyboard.press("+")
        r2 = p.wait(lambda r: r["camera"][2] > r1["camera"][2], "the view zoomed")
        p.page.keyboard.press("Home")
        p.wait(lambda r: r["camera"] == r0["camera"], "the view back to isometric")
        check(r2["tab"] == "phase", f"tab {r2['tab']}")
        check(not p.errors, f"console errors {p.errors}")


@test("the_page_follows_the_systems_contrast_and_motion")
def system_preferences(browser, server):
    # prefers-contrast: more opens the high-contrast look; prefers-reduced-motion: reduce
    # opens the live run paused. Without either, neither.
    for contrast, motion, high, paused in [("more", "reduce", True, True),
                                           ("no-preference", "no-preference", False, False)]:
        context = browser.new_context(viewport=VIEWPORT, contrast=contrast, reduced_motion=motion)
        try:
            page = context.new_page()
            page.goto(server.url())
            end = time.monotonic() + 30
            r = {"frames": 0}
            while time.monotonic() < end and r.get("frames", 0) < 2:
                text = page.evaluate(
                    "() => window.hydroservo && window.hydroservo.report ? window.hydroservo.report() : null")
                r = json.loads(text) if text else {"frames": 0}
                time.sleep(0.05)
            check(r.get("frames", 0) >= 2, "the page did not start")
            check(r["high_contrast"] is high, f"contrast {contrast}: high_contrast {r['high_contrast']}")
            check((r["run"]["status"] == "paused") is paused,
                  f"motion {motion}: the run is {r['run']['status']}")
            # White on black: most of the page is black in the high-contrast look.
            shot = Image.open(io.BytesIO(page.screenshot())).convert("L")
            levels = getattr(shot, "get_flattened_data", shot.getdata)()
            black = sum(1 for v in levels if v <= 5) / (shot.width * shot.height)
            check((black > 0.5) is high, f"contrast {contrast}: {black:.2f} of the page black")
        finally:
            context.close()


# The quick set (scripts/test.sh --quick): the page starts, draws, opens a link, takes a
# drag, equals the CLI, shows the crash notice, and is read and operated without a pointer. No budget: its page is not optimised.
QUICK = {"page_starts_without_console_errors", "canvas_is_drawn", "link_opens_its_scenario",
         "slider_drag_changes_h", "critical_values_equal_the_cli",
         "a_panic_shows_a_notice_and_loses_nothing", "screen_readers_find_every_control",
         "keyboard_alone_reaches_and_changes_v", "axe_finds_no_serious_violation",
         "a_parent_page_drives_two_embedded_instances",
         "the_3d_view_turns_by_the_keyboard_in_the_page",
         "the_page_follows_the_systems_contrast_and_motion"}
# The long set, run by scripts/test.sh --long (and by CI): the five-minute session.
LONG = {"memory_is_bounded_over_a_session"}


def main():
    check(DIST.joinpath("index.html").exists(), f"{DIST} has no index.html: build the page first")
    server = Server()
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path=CHROMIUM, args=ARGS, headless=True)
        try:
            # The tests that measure time first, before the browser has run anything else
            # for long.
            tests = [page_starts, first_frame, first_contentful_paint, skeleton_without_a_jump,
                     second_visit, instant_drag_frame_times, core_speed,
                     wasm_size, missing_font, canvas_drawn, link_opens, bad_link,
                     slider_drag, view_drag, critical_equal, cycle_equal, listen_in_the_page,
                     plots_heard_by_keyboard, final_equal,
                     sine_equal, events_equal, recovers, lesson_steps, projector, question,
                     fit_in_page, crash_notice, hostile_files, screen_readers_find_every_control,
                     keyboard_alone_reaches_and_changes_v, axe_finds_no_serious_violation,
                     embedded_instances, view_by_keyboard, system_preferences,
                     session_memory, offline]  # offline last: it stops the server
            # HYDROSERVO_E2E_ONLY: a comma-separated list of the tests to run (the scripts
            # speed.sh and soak.sh run one each); else HYDROSERVO_E2E_SET: "full" (all but
            # LONG), "long" (all) or "quick" (QUICK, on an unoptimised page).
            only = [n for n in os.environ.get("HYDROSERVO_E2E_ONLY", "").split(",") if n]
            chosen = os.environ.get("HYDROSERVO_E2E_SET", "full")
            check(chosen in ("full", "long", "quick"), f"HYDROSERVO_E2E_SET={chosen}")
            for t in tests:
                name = getattr(t, "test_name", t.__name__)
                if only:
                    run = name in only
                elif chosen == "quick":
                    run = name in QUICK
                else:
                    run = chosen == "long" or name not in LONG
                if run:
                    t(browser, server)
        finally:
            browser.close()
            with contextlib.suppress(Exception):
                server.stop()
    print(f"    figures: {json.dumps(figures)}")
    passed = sum(results)
    failed = len(results) - passed
    print(f"test result: {'ok' if failed == 0 else 'FAILED'}. {passed} passed; {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
