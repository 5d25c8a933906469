"""Shared parts of the browser tests of radiant's live preview: starting
radiant and Debian's headless chromium, and a DevTools-protocol session on
its page (the `websocket-client` pip package; no driver binary)."""

import json
import subprocess
import sys
import threading
import time
import urllib.request
from pathlib import Path

import websocket


def fail(message):
    print(f"{Path(sys.argv[0]).stem}: FAIL: {message}", file=sys.stderr)
    sys.exit(1)


def start_radiant(args, workdir):
    """Starts radiant with `args` (the binary first); returns (process, preview URL,
    stderr lines so far, kept growing by a thread that drains the pipe)."""
    proc = subprocess.Popen(args, cwd=workdir, stderr=subprocess.PIPE, text=True)
    lines, url = [], None
    for line in proc.stderr:
        lines.append(line)
        if "preview at " in line:
            url = line.split("preview at ", 1)[1].strip()
            break
    if url is None:
        fail(f"radiant exited before printing the preview URL (code {proc.wait()}): {''.join(lines)}")
    # Keep draining stderr so radiant never blocks on a full pipe.
    threading.Thread(target=lambda: lines.extend(proc.stderr), daemon=True).start()
    return proc, url, lines


def start_chromium(binary, profile):
    """Starts headless chromium; returns (process, DevTools port)."""
    args = [
        binary, "--headless=new", "--no-sandbox", "--disable-gpu",
        "--disable-background-networking", "--disable-component-update",
        "--no-first-run", f"--user-data-dir={profile}", "--remote-debugging-port=0",
        "--remote-allow-origins=*", "--window-size=1200,800", "about:blank",
    ]
    proc = subprocess.Popen(args, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    port_file = Path(profile) / "DevToolsActivePort"
    for _ in range(200):
        if port_file.is_file() and port_file.read_text().strip():
            return proc, int(port_file.read_text().split()[0])
        time.sleep(0.05)
    fail("chromium did not open its DevTools port")


class Page:
    """A DevTools session on chromium's first page."""

    def __init__(self, port):
        with urllib.request.urlopen(f"http://127.0.0.1:{port}/json/list") as r:
            targets = json.load(r)
        page = next(t for t in targets if t["type"] == "page")
        self.ws = websocket.create_connection(page["webSocketDebuggerUrl"], timeout=20, suppress_origin=True)
        self.next_id = 0

    def call(self, method, **params):
        self.next_id += 1
        self.ws.send(json.dumps({"id": self.next_id, "method": method, "params": params}))
        while True:
            reply = json.loads(self.ws.recv())
            if reply.get("id") == self.next_id:
                if "error" in reply:
                    fail(f"{method}: {reply['error']}")
                return reply.get("result", {})

    def eval(self, expression):
        result = self.call("Runtime.evaluate", expression=expression, returnByValue=True)
        return result.get("result", {}).get("value")

    def wait_for(self, expression, what, deadline):
        while time.monotonic() < deadline:
            if self.eval(expression):
                return
            time.sleep(0.1)
        fail(f"timed out waiting for {what}")


ROOT = Path(__file__).resolve().parents[2]


def check_frame_gaps(page, max_ms, during):
    """Fails if a frame stayed on screen longer than `max_ms`."""
    gaps = page.eval("window.frameTimes.slice(1).map((t, k) => t - window.frameTimes[k])")
    if max(gaps) > max_ms:
        fail(f"a frame stayed on screen {max(gaps):.0f} ms during {during}")


def run_test(description, start, check, verify, screenshot, deadline_s):
    """The frame of a preview test: parses --radiant and --chromium, starts
    radiant with `start(binary, workdir)` -> (process, URL), chromium, runs
    `check(page, url, deadline)` -> screenshot PNG bytes (saved as
    target/ci-artifacts/`screenshot`), waits for radiant to exit 0 and runs
    `verify(workdir)`; cleans up whatever happens."""
    import argparse
    import shutil
    import tempfile

    parser = argparse.ArgumentParser(description=description)
    parser.add_argument("--radiant", default=str(ROOT / "target" / "release" / "radiant"))
    parser.add_argument("--chromium", default=shutil.which("chromium") or "/usr/bin/chromium")
    args = parser.parse_args()
    started = time.monotonic()
    deadline = started + deadline_s
    workdir = tempfile.mkdtemp(prefix="radiant-preview-")
    profile = tempfile.mkdtemp(prefix="radiant-chromium-")
    radiant, url = start(str(Path(args.radiant).resolve()), workdir)
    chromium = None
    try:
        chromium, port = start_chromium(args.chromium, profile)
        shot = check(Page(port), url, deadline)
        artifacts = ROOT / "target" / "ci-artifacts"
        artifacts.mkdir(parents=True, exist_ok=True)
        (artifacts / screenshot).write_bytes(shot)
        code = radiant.wait(timeout=max(1.0, deadline - time.monotonic()))
        if code != 0:
            fail(f"radiant exited with {code} after stop")
        verify(Path(workdir))
    finally:
        for proc in (radiant, chromium):
            if proc is not None and proc.poll() is None:
                proc.kill()
                proc.wait()
        shutil.rmtree(workdir, ignore_errors=True)
        shutil.rmtree(profile, ignore_errors=True)
    name = Path(sys.argv[0]).stem
    print(f"{name}: ok in {time.monotonic() - started:.1f} s; screenshot target/ci-artifacts/{screenshot}")
