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
