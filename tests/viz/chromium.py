"""Drive headless Chromium through the DevTools protocol (for the ``browser`` tests).

Playwright is not available; Chromium's remote-debugging websocket and the ``websockets``
package are enough: open a page, evaluate JavaScript, click, take a screenshot.
WebGL without a GPU runs on SwiftShader (``--use-angle=swiftshader
--enable-unsafe-swiftshader``).
"""

from __future__ import annotations

import base64
import itertools
import json
import os
import re
import shutil
import subprocess
import tempfile
import time
from pathlib import Path
from typing import Any

CHROMIUM = shutil.which("chromium") or "/usr/bin/chromium"


def chromium_available() -> bool:
    return Path(CHROMIUM).is_file() and os.access(CHROMIUM, os.X_OK)


class Browser:
    """One headless Chromium with one page, driven over the DevTools websocket."""

    def __init__(self, width: int = 1300, height: int = 850) -> None:
        from websockets.sync.client import connect

        self._profile = tempfile.mkdtemp(prefix="mantra-chromium-")
        self.proc = subprocess.Popen(
            [CHROMIUM, "--headless", "--no-sandbox", "--disable-gpu",
             "--disable-background-networking", "--disable-component-update",
             "--disable-sync", "--no-first-run", "--use-angle=swiftshader",
             "--enable-unsafe-swiftshader", f"--user-data-dir={self._profile}",
             f"--window-size={width},{height}", "--remote-debugging-port=0",
             "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        url = self._devtools_url()
        self._ids = itertools.count(1)
        self.ws = connect(url, max_size=None, open_timeout=20)
        target = self.call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self.session = self.call("Target.attachToTarget",
                                 {"targetId": target, "flatten": True})["sessionId"]
        self.console: list[str] = []
        self.requests: list[str] = []
        self.call("Page.enable", session=True)
        self.call("Runtime.enable", session=True)
        self.call("Network.enable", session=True)
        self.resize(width, height)

    def resize(self, width: int, height: int) -> None:
        """Set the page's viewport (CSS pixels)."""
        self.call("Emulation.setDeviceMetricsOverride",
                  {"width": width, "height": height, "deviceScaleFactor": 1,
                   "mobile": False}, session=True)

    def _devtools_url(self, timeout: float = 30.0) -> str:
        assert self.proc.stderr is not None
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            line = self.proc.stderr.readline()
            m = re.search(r"DevTools listening on (ws://\S+)", line)
            if m:
                return m.group(1)
            if not line and self.proc.poll() is not None:
                break
        raise RuntimeError("Chromium did not start its DevTools server")

    def call(self, method: str, params: dict[str, Any] | None = None, *,
             session: bool = False, timeout: float = 60.0) -> dict[str, Any]:
        msg_id = next(self._ids)
        msg: dict[str, Any] = {"id": msg_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = self.session
        self.ws.send(json.dumps(msg))
        t0 = time.monotonic()
        while True:
            left = timeout - (time.monotonic() - t0)
            if left <= 0:
                raise TimeoutError(f"no answer to {method} in {timeout} s")
            reply = json.loads(self.ws.recv(timeout=left))
            if reply.get("method") == "Network.requestWillBeSent":
                self.requests.append(reply["params"]["request"]["url"])
            if reply.get("method") == "Runtime.consoleAPICalled":
                args = reply["params"].get("args", [])
                self.console.append(" ".join(str(a.get("value", "")) for a in args))
            if reply.get("id") == msg_id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return dict(reply.get("result", {}))

    def offline(self, offline: bool = True) -> None:
        """Cut the page off the network (a page that needs it then fails to load)."""
        self.call("Network.emulateNetworkConditions",
                  {"offline": offline, "latency": 0, "downloadThroughput": -1,
                   "uploadThroughput": -1}, session=True)

    def open(self, url: str) -> None:
        self.call("Page.navigate", {"url": url}, session=True)

    def evaluate(self, expression: str) -> Any:
        r = self.call("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                           "awaitPromise": True}, session=True)
        if "exceptionDetails" in r:
            raise RuntimeError(f"JavaScript error: {r['exceptionDetails']}")
        return r["result"].get("value")

    def wait_for(self, expression: str, timeout: float = 60.0, interval: float = 0.25) -> Any:
        """Poll ``expression`` until it is truthy; returns its value."""
        t0 = time.monotonic()
        while time.monotonic() - t0 < timeout:
            v = self.evaluate(expression)
            if v:
                return v
            time.sleep(interval)
        raise TimeoutError(f"{expression!r} stayed falsy for {timeout} s; console: "
                           f"{self.console[-5:]}")

    def screenshot(self, path: str | Path) -> Path:
        data = self.call("Page.captureScreenshot", {"format": "png"}, session=True)["data"]
        p = Path(path)
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_bytes(base64.b64decode(data))
        return p

    def close(self) -> None:
        try:
            self.ws.close()
        finally:
            self.proc.terminate()
            try:
                self.proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
            shutil.rmtree(self._profile, ignore_errors=True)

    def __enter__(self) -> Browser:
        return self

    def __exit__(self, *exc: Any) -> None:
        self.close()


#: JavaScript: the names of the scene-tree rows of a viser page (opening the scene-tree
#: panel of a static page and expanding every row, level by level)
SCENE_TREE_JS = """
(async () => {
  const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
  const btn = document.querySelector('[aria-label="Show scene tree"]');
  if (btn) { btn.click(); await sleep(300); }
  const seen = new Set();
  for (let depth = 0; depth < 6; depth++) {
    const rows = [...document.querySelectorAll('[data-scene-node]')];
    let clicked = 0;
    for (const r of rows) {
      const name = r.getAttribute('data-scene-node');
      if (seen.has(name)) continue;
      seen.add(name);
      r.click(); clicked++;
    }
    if (!clicked) break;
    await sleep(200);
  }
  return [...document.querySelectorAll('[data-scene-node]')]
    .map((r) => r.getAttribute('data-scene-node'));
})()
"""
