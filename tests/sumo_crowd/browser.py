"""Open a page in a real headless Chromium and report what a reader would meet: console errors,
images that did not load, and a full-page screenshot.

Talks the Chrome DevTools Protocol over ``--remote-debugging-pipe`` (JSON messages separated by NUL
on file descriptors 3 and 4), so it needs no driver and no Python package beyond the standard library.
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import select
import shutil
import subprocess
import tempfile
import time
from pathlib import Path

BROWSERS = ("chromium", "chromium-browser", "google-chrome", "google-chrome-stable")
MAX_SHOT_PX = 16000  # Chromium's largest capture


def find_browser() -> str | None:
    for name in BROWSERS:
        path = shutil.which(name)
        if path:
            return path
    return None


class _Pipe:
    def __init__(self, browser: str, profile: str):
        to_r, to_w = os.pipe()  # we write commands -> browser's fd 3
        from_r, from_w = os.pipe()  # browser's fd 4 -> we read
        # the browser's ends go above 10 first, so that moving them onto 3 and 4 cannot clobber them
        high = [fcntl.fcntl(fd, fcntl.F_DUPFD, 10) for fd in (to_r, from_w)]
        os.close(to_r)
        os.close(from_w)
        to_r, from_w = high
        cmd = [browser, "--headless", "--remote-debugging-pipe", "--no-sandbox", "--disable-gpu",
               "--no-first-run", "--no-default-browser-check", "--disable-extensions", "--hide-scrollbars",
               f"--user-data-dir={profile}", "about:blank"]
        # put the two pipe ends on fds 3 and 4 of the browser (bash does the dup2s before exec)
        shell = f'exec 3<&{to_r} 4>&{from_w} {to_r}<&- {from_w}>&-; exec "$@"'
        self.proc = subprocess.Popen(["bash", "-c", shell, "browser", *cmd], pass_fds=(to_r, from_w),
                                     stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        os.close(to_r)
        os.close(from_w)
        self.w, self.r = to_w, from_r
        self.buf = b""
        self.next_id = 0
        self.events: list[dict] = []

    def send(self, method: str, params: dict | None = None, session: str | None = None, timeout: float = 30.0) -> dict:
        self.next_id += 1
        msg = {"id": self.next_id, "method": method, "params": params or {}}
        if session:
            msg["sessionId"] = session
        os.write(self.w, json.dumps(msg).encode() + b"\0")
        want = self.next_id
        deadline = time.monotonic() + timeout
        while True:
            m = self._read(deadline)
            if m.get("id") == want:
                if "error" in m:
                    raise RuntimeError(f"{method}: {m['error']}")
                return m.get("result", {})
            self.events.append(m)

    def wait_event(self, method: str, timeout: float = 30.0) -> dict:
        for i, m in enumerate(self.events):
            if m.get("method") == method:
                return self.events.pop(i)
        deadline = time.monotonic() + timeout
        while True:
            m = self._read(deadline)
            if m.get("method") == method:
                return m
            self.events.append(m)

    def _read(self, deadline: float) -> dict:
        while b"\0" not in self.buf:
            left = deadline - time.monotonic()
            if left <= 0:
                raise TimeoutError("the browser did not answer in time")
            ready, _, _ = select.select([self.r], [], [], left)
            if ready:
                chunk = os.read(self.r, 1 << 20)
                if not chunk:
                    raise RuntimeError("the browser closed its DevTools pipe")
                self.buf += chunk
        msg, self.buf = self.buf.split(b"\0", 1)
        return json.loads(msg)

    def close(self):
        try:
            self.send("Browser.close", timeout=5.0)
        except Exception:  # noqa: BLE001 - it may already be gone
            pass
        for fd in (self.w, self.r):
            try:
                os.close(fd)
            except OSError:
                pass
        try:
            self.proc.wait(5.0)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()


def check_page(page: Path, screenshot: Path, *, width: int = 1280, browser: str | None = None,
               timeout: float = 60.0) -> dict:
    """Load ``page``; return ``{"errors": [...], "images": [{"alt", "complete", "width"}], "height"}``
    and write a full-page PNG screenshot (up to MAX_SHOT_PX tall) to ``screenshot``."""
    browser = browser or find_browser()
    if browser is None:
        raise FileNotFoundError("no Chromium / Chrome on PATH")
    with tempfile.TemporaryDirectory(prefix="sumo-crowd-browser-") as profile:
        cdp = _Pipe(browser, profile)
        try:
            target = cdp.send("Target.createTarget", {"url": "about:blank"}, timeout=timeout)["targetId"]
            session = cdp.send("Target.attachToTarget", {"targetId": target, "flatten": True})["sessionId"]
            for domain in ("Runtime", "Log", "Page"):
                cdp.send(f"{domain}.enable", session=session)
            cdp.send("Emulation.setDeviceMetricsOverride",
                     {"width": width, "height": 900, "deviceScaleFactor": 1, "mobile": False}, session=session)
            cdp.send("Page.navigate", {"url": Path(page).resolve().as_uri()}, session=session)
            cdp.wait_event("Page.loadEventFired", timeout=timeout)
            images = json.loads(cdp.send("Runtime.evaluate", {
                "expression": "JSON.stringify(Array.from(document.images).map(i => ({alt: i.alt, "
                              "complete: i.complete, width: i.naturalWidth})))",
                "returnByValue": True}, session=session)["result"]["value"])
            height = int(cdp.send("Runtime.evaluate", {"expression": "document.documentElement.scrollHeight",
                                                       "returnByValue": True}, session=session)["result"]["value"])
            shot_h = min(height, MAX_SHOT_PX)
            cdp.send("Emulation.setDeviceMetricsOverride",
                     {"width": width, "height": shot_h, "deviceScaleFactor": 1, "mobile": False}, session=session)
            data = cdp.send("Page.captureScreenshot", {"format": "png", "captureBeyondViewport": True,
                                                       "clip": {"x": 0, "y": 0, "width": width, "height": shot_h,
                                                                "scale": 1}}, session=session, timeout=timeout)["data"]
            Path(screenshot).write_bytes(base64.b64decode(data))
            errors = []
            for m in cdp.events:
                p = m.get("params", {})
                if m.get("method") == "Runtime.exceptionThrown":
                    errors.append(p.get("exceptionDetails", {}).get("text", "exception"))
                elif m.get("method") == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                    errors.append(" ".join(str(a.get("value", a.get("description", ""))) for a in p.get("args", [])))
                elif m.get("method") == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                    errors.append(p["entry"].get("text", "error"))
            return {"errors": errors, "images": images, "height": height}
        finally:
            cdp.close()
