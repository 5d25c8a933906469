#!/usr/bin/env python3
"""Browser test of `radiant render --integrator radiosity --serve`.

Drives Debian's headless chromium over the DevTools protocol (the
`websocket-client` pip package; no driver binary): opens the preview page,
waits until the image has changed at least twice during the radiosity pass
(with no gap over a second between frames), clicks "interrupt radiosity",
waits for the camera pass, saves a screenshot to
target/ci-artifacts/preview.png, clicks "stop and save" and checks that
radiant exits 0 with its images written. Exits non-zero on any failure.

Usage: tests/browser/preview_test.py [--radiant target/release/radiant]
       [--chromium /usr/bin/chromium]
"""

import base64

from devtools import check_frame_gaps, fail, run_test, start_radiant

DEADLINE_S = 50.0
# Longest time between two frames on screen while the solver runs (issue 6).
MAX_FRAME_GAP_MS = 1000.0


def start_render(binary, workdir):
    """Starts the render and returns (process, preview URL)."""
    args = [
        str(binary), "render", "--integrator", "radiosity", "--stop", "0",
        "--width", "160", "--height", "120", "--spp", "4096",
        "--output", "box", "--serve", "127.0.0.1:0",
    ]
    proc, url, _ = start_radiant(args, workdir)
    return proc, url


def check_preview(page, url, deadline):
    """The page's part of the test; returns the screenshot's PNG bytes."""
    page.call("Page.navigate", url=url)
    pass_js = "document.getElementById('pass').dataset.pass"
    page.wait_for(f"{pass_js} === 'radiosity' && window.framesShown >= 3", "three radiosity frames", deadline)
    check_frame_gaps(page, MAX_FRAME_GAP_MS, "the radiosity pass")
    shown = page.eval("window.framesShown")
    page.eval("document.getElementById('interrupt').click()")
    page.wait_for(f"{pass_js} === 'camera'", "the camera pass", deadline)
    page.wait_for(f"window.framesShown > {shown}", "a camera-pass frame", deadline)
    page.eval("document.getElementById('frame').dispatchEvent(new MouseEvent('mousemove', {clientX: 200, clientY: 200}))")
    page.wait_for("document.getElementById('readout').textContent.includes('final')", "the pixel readout", deadline)
    shot = base64.b64decode(page.call("Page.captureScreenshot", format="png")["data"])
    page.eval("document.getElementById('stop').click()")
    return shot


def verify(workdir):
    for name in ("box.exr", "box.png"):
        if not (workdir / name).is_file():
            fail(f"{name} was not written")


if __name__ == "__main__":
    run_test(__doc__.splitlines()[0], start_render, check_preview, verify, "preview.png", DEADLINE_S)
