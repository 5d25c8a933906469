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

import argparse
import base64
import os
import shutil
import tempfile
import time
from pathlib import Path

from devtools import Page, fail, start_chromium, start_radiant

ROOT = Path(__file__).resolve().parents[2]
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
    gaps = page.eval("window.frameTimes.slice(1).map((t, k) => t - window.frameTimes[k])")
    if max(gaps) > MAX_FRAME_GAP_MS:
        fail(f"a frame stayed on screen {max(gaps):.0f} ms during the radiosity pass")
    shown = page.eval("window.framesShown")
    page.eval("document.getElementById('interrupt').click()")
    page.wait_for(f"{pass_js} === 'camera'", "the camera pass", deadline)
    page.wait_for(f"window.framesShown > {shown}", "a camera-pass frame", deadline)
    page.eval("document.getElementById('frame').dispatchEvent(new MouseEvent('mousemove', {clientX: 200, clientY: 200}))")
    page.wait_for("document.getElementById('readout').textContent.includes('final')", "the pixel readout", deadline)
    shot = base64.b64decode(page.call("Page.captureScreenshot", format="png")["data"])
    page.eval("document.getElementById('stop').click()")
    return shot


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--radiant", default=str(ROOT / "target" / "release" / "radiant"))
    parser.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    args = parser.parse_args()
    started = time.monotonic()
    deadline = started + DEADLINE_S
    workdir = tempfile.mkdtemp(prefix="radiant-preview-")
    profile = tempfile.mkdtemp(prefix="radiant-chromium-")
    radiant, url = start_render(os.path.abspath(args.radiant), workdir)
    chromium = None
    try:
        chromium, port = start_chromium(args.chromium, profile)
        shot = check_preview(Page(port), url, deadline)
        artifacts = ROOT / "target" / "ci-artifacts"
        artifacts.mkdir(parents=True, exist_ok=True)
        (artifacts / "preview.png").write_bytes(shot)
        code = radiant.wait(timeout=max(1.0, deadline - time.monotonic()))
        if code != 0:
            fail(f"radiant exited with {code} after stop")
        for name in ("box.exr", "box.png"):
            if not (Path(workdir) / name).is_file():
                fail(f"{name} was not written")
    finally:
        for proc in (radiant, chromium):
            if proc is not None and proc.poll() is None:
                proc.kill()
                proc.wait()
        shutil.rmtree(workdir, ignore_errors=True)
        shutil.rmtree(profile, ignore_errors=True)
    print(f"preview_test: ok in {time.monotonic() - started:.1f} s; screenshot target/ci-artifacts/preview.png")


if __name__ == "__main__":
    main()
