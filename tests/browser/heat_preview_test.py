#!/usr/bin/env python3
"""Browser test of `radiant heat --serve`.

Solves the test box (hot floor, cold ceiling, re-radiating walls; 600
patch nodes, sweeps well under a second) by Gauss-Seidel, converging
slowly (see CASE), opens the preview page in headless chromium and checks
that the field drawn on the geometry changes at least twice during the sweeps
(no gap between frames over a second or two sweeps), that the residual is plotted and
the temperature and heat-flux layers and their colour range are shown,
that the pixel readout gives the temperature, that "pause" stops the
sweeps and "resume" restarts them; saves a screenshot to
target/ci-artifacts/heat_preview.png, clicks "stop and save" and checks
that radiant exits 0 with the CSV written and says the result is not
converged. Exits non-zero on any failure.

Usage: tests/browser/heat_preview_test.py [--radiant target/release/radiant]
       [--chromium /usr/bin/chromium]
"""

import base64
import json
import shutil
import time
import urllib.request
from pathlib import Path

from devtools import ROOT, check_frame_gaps, fail, run_test, start_radiant

FIXTURES = ROOT / "crates" / "radiant-cli" / "tests" / "fixtures"
DEADLINE_S = 60.0
MAX_FRAME_GAP_MS = 1000.0
# Seconds the sweep count must stand still while paused.
PAUSE_S = 1.5
# radiant's stderr lines (the list start_heat's drain thread fills).
STDERR = []


# The test box with nearly reflecting hot and cold walls: the sweeps then
# converge slowly (about 3 % of the error per sweep), so the solve runs
# well past the test's end on any machine.
CASE = """mesh = "box.obj"
[defaults]
emissivity = 0.5
heat_flux = 0.0
[[surface]]
name = "hot"
emissivity = 0.03
temperature = 1000.0
[[surface]]
name = "cold"
emissivity = 0.03
temperature = 300.0
"""


def status(url):
    with urllib.request.urlopen(url + "status") as r:
        return json.load(r)


def check_pause(page, url, deadline, sweep_s):
    """Pause holds the sweep count; resume lets it grow again."""
    page.eval("document.getElementById('pause').click()")
    page.wait_for("document.getElementById('pass').textContent.includes('paused')", "the paused state", deadline)
    # The sweep under way when the pause came still ends.
    time.sleep(max(0.5, 1.5 * sweep_s))
    held = status(url)["sweeps"]
    time.sleep(PAUSE_S)
    if status(url)["sweeps"] != held:
        fail("the sweeps went on while paused")
    page.eval("document.getElementById('pause').click()")
    while time.monotonic() < deadline:
        if status(url)["sweeps"] > held:
            return
        time.sleep(0.1)
    fail("the sweeps did not resume")


def check_preview(page, url, deadline):
    """The page's part of the test; returns the screenshot's PNG bytes."""
    page.call("Page.navigate", url=url)
    pass_js = "document.getElementById('pass').dataset.pass"
    page.wait_for(f"{pass_js} === 'heat' && window.framesShown >= 3", "three frames of the sweeps", deadline)
    s = status(url)
    # A frame per sweep (at most four a second): the gaps follow the
    # sweeps, which take longer on a loaded machine.
    sweep_ms = 1000.0 * s["elapsed_s"] / max(1, s["sweeps"])
    check_frame_gaps(page, max(MAX_FRAME_GAP_MS, 2.0 * sweep_ms), f"the sweeps ({sweep_ms:.0f} ms each)")
    if s["layers"] != ["temperature", "heat_flux"] or len(s["legend"]) != 2:
        fail(f"layers {s['layers']}, legend {s['legend']}")
    if len(s["history"]) < 2 or not all(p[1] > 0 for p in s["history"]):
        fail(f"the residual plot has {s['history']}")
    progress = page.eval("document.getElementById('progress').textContent")
    if "residual" not in progress or "temperature:" not in progress:
        fail(f"the progress box says {progress!r}")
    check_pause(page, url, deadline, sweep_ms / 1000.0)
    page.eval("document.getElementById('frame').dispatchEvent(new MouseEvent('mousemove', {clientX: 240, clientY: 200}))")
    page.wait_for("document.getElementById('readout').textContent.includes('temperature (K)')", "the readout", deadline)
    page.eval("document.getElementById('layer').value = 'heat_flux'; document.getElementById('layer').dispatchEvent(new Event('change'))")
    page.wait_for("document.getElementById('frame').src.includes('layer=heat_flux')", "the heat-flux layer", deadline)
    shot = base64.b64decode(page.call("Page.captureScreenshot", format="png")["data"])
    page.eval("document.getElementById('stop').click()")
    return shot


def start_heat(binary, workdir):
    """Starts the solve and returns (process, preview URL)."""
    shutil.copy(FIXTURES / "box.obj", workdir)
    (Path(workdir) / "slow.toml").write_text(CASE)
    args = [
        binary, "heat", "slow.toml", "--subdivide", "10", "--method", "gauss-seidel",
        "--ff-method", "hemicube", "-r", "30", "--tolerance", "1e-14", "--output", "h.csv",
        "--serve", "127.0.0.1:0",
    ]
    proc, url, lines = start_radiant(args, workdir)
    STDERR.append(lines)
    return proc, url


def verify(workdir):
    time.sleep(0.2)  # the stderr thread's last lines
    if not (workdir / "h.csv").is_file():
        fail("h.csv was not written")
    lines = STDERR[0]
    if not any("stopped from the preview" in line and "NOT converged" in line for line in lines):
        fail(f"radiant did not say the result is not converged: {''.join(lines)}")


if __name__ == "__main__":
    run_test(__doc__.splitlines()[0], start_heat, check_preview, verify, "heat_preview.png", DEADLINE_S)
