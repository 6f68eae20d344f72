"""The README's picture: the release page (dist/) served on 127.0.0.1, opened in headless
Chromium at a link, and its window written as a PNG once the run is drawn.

    scripts/screenshot.sh [LINK] [OUT]

LINK is a link fragment (default: a third-order run at v = 2 % released a little above
its critical x0, so that it grows), OUT the PNG (default docs/screenshot.png).
"""

import functools
import http.server
import socketserver
import sys
import threading
import time
from pathlib import Path

from PIL import Image
from playwright.sync_api import sync_playwright

DIST = Path(sys.argv[1]).resolve()
LINK = sys.argv[2]
OUT = Path(sys.argv[3])
ARGS = ["--use-angle=swiftshader", "--enable-unsafe-swiftshader", "--disable-gpu",
        "--no-sandbox", "--disable-quic", "--no-first-run", "--disable-background-networking",
        "--disable-component-update", "--disable-sync"]


class Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def main():
    handler = functools.partial(Quiet, directory=str(DIST))
    httpd = socketserver.ThreadingTCPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=httpd.serve_forever, daemon=True).start()
    url = f"http://127.0.0.1:{httpd.server_address[1]}/#{LINK}"
    with sync_playwright() as pw:
        browser = pw.chromium.launch(executable_path="/usr/bin/chromium", args=ARGS,
                                     headless=True)
        page = browser.new_page(viewport={"width": 1280, "height": 800},
                                color_scheme="light")
        page.goto(url)
        # The run is drawn in full once it has finished and a few frames followed.
        deadline = time.time() + 60
        while time.time() < deadline:
            r = page.evaluate("() => JSON.parse(window.hydroservo.report())")
            if r.get("frames", 0) > 30 and r.get("run", {}).get("finished"):
                break
            time.sleep(0.2)
        page.mouse.move(1270, 790)
        time.sleep(1.0)
        page.screenshot(path=str(OUT))
        browser.close()
    # A palette of 256 colours is plenty for the UI's flat colours: a third of the bytes.
    Image.open(OUT).convert("RGB").quantize(256).save(OUT, optimize=True)
    httpd.shutdown()
    print(f"wrote {OUT} from {url}")


main()
