"""Headless Chromium driven over the DevTools protocol on a pipe (--remote-debugging-pipe), with the
standard library only: the browser reads commands from its fd 3 and writes replies to its fd 4,
each one JSON message ended by a NUL byte."""
import base64
import io
import json
import os
import shutil
import subprocess
import tempfile
import threading
import time

# As root, Debian's chromium needs --no-sandbox; --disable-gpu gives software WebGL (SwiftShader),
# which --enable-unsafe-swiftshader allows without a deprecation warning in the console.
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--enable-unsafe-swiftshader", "--disable-quic",
         "--no-first-run", "--disable-background-networking", "--disable-component-update",
         "--disable-sync", "--disable-extensions", "--disable-default-apps", "--mute-audio",
         "--hide-scrollbars"]


def find_chromium():
    for name in ("chromium", "chromium-browser", "google-chrome"):
        path = shutil.which(name)
        if path:
            return path
    return None


class Browser:
    def __init__(self, chromium, width=1280, height=800, log_path=None):
        self.profile = tempfile.mkdtemp(prefix="refshape-chromium-")
        to_child_r, self._to_child = os.pipe()
        self._from_child, from_child_w = os.pipe()

        def wire():  # in the child: the pipes on fds 3 and 4, inheritable
            a, b = os.dup(to_child_r), os.dup(from_child_w)
            os.dup2(a, 3)
            os.dup2(b, 4)
            os.set_inheritable(3, True)
            os.set_inheritable(4, True)

        self._log = open(log_path or os.devnull, "wb")
        self.proc = subprocess.Popen(
            [chromium] + FLAGS + ["--remote-debugging-pipe", "--user-data-dir=" + self.profile,
                                  "--window-size=%d,%d" % (width, height), "about:blank"],
            stdin=subprocess.DEVNULL, stdout=self._log, stderr=self._log, preexec_fn=wire,
            pass_fds=(3, 4), close_fds=True)
        os.close(to_child_r)
        os.close(from_child_w)
        self._next_id = 0
        self._replies = {}
        self.events = []
        self._cv = threading.Condition()
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()
        self.session = None
        self.width, self.height = width, height

    def _read(self):
        buf = b""
        while True:
            try:
                chunk = os.read(self._from_child, 1 << 20)
            except OSError:
                chunk = b""
            if not chunk:
                with self._cv:
                    self._cv.notify_all()
                return
            buf += chunk
            while b"\0" in buf:
                raw, buf = buf.split(b"\0", 1)
                msg = json.loads(raw)
                with self._cv:
                    if "id" in msg:
                        self._replies[msg["id"]] = msg
                    else:
                        self.events.append(msg)
                    self._cv.notify_all()

    def send(self, method, params=None, session=True, timeout=60.0):
        self._next_id += 1
        mid = self._next_id
        msg = {"id": mid, "method": method, "params": params or {}}
        if session and self.session:
            msg["sessionId"] = self.session
        os.write(self._to_child, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        with self._cv:
            while mid not in self._replies:
                left = deadline - time.monotonic()
                if left <= 0 or self.proc.poll() is not None:
                    raise RuntimeError("chromium did not answer %s within %.0f s" % (method, timeout))
                self._cv.wait(min(left, 0.5))
            reply = self._replies.pop(mid)
        if "error" in reply:
            raise RuntimeError("%s: %s" % (method, reply["error"]))
        return reply.get("result", {})

    def open_page(self):
        targets = self.send("Target.getTargets", session=False)["targetInfos"]
        page = next(t for t in targets if t["type"] == "page")
        self.session = self.send("Target.attachToTarget", {"targetId": page["targetId"], "flatten": True},
                                 session=False)["sessionId"]
        for domain in ("Runtime.enable", "Log.enable", "Page.enable"):
            self.send(domain)
        # A page in the background gets no animation frames: make it the focused, visible one.
        self.send("Page.bringToFront")
        self.send("Emulation.setFocusEmulationEnabled", {"enabled": True})
        self.send("Emulation.setDeviceMetricsOverride",
                  {"width": self.width, "height": self.height, "deviceScaleFactor": 1, "mobile": False})

    def navigate(self, url, ready_expr, timeout=60.0):
        """Loads `url` afresh (a new hash alone would not reload the page) and waits until
        `ready_expr` is true in it."""
        self.send("Page.navigate", {"url": "about:blank"})
        self.send("Page.navigate", {"url": url})
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            try:
                if self.evaluate(ready_expr):
                    return
            except RuntimeError:
                pass
            time.sleep(0.1)
        raise RuntimeError("the page was not ready within %.0f s: %s" % (timeout, url))

    def wait_until(self, expression, timeout=60.0):
        """Evaluates `expression` every 20 ms until it is true; its value. The timeout is a guard
        against a page that never gets there, not a measure: a loaded host only delays it."""
        deadline = time.monotonic() + timeout
        while True:
            value = self.evaluate(expression)
            if value:
                return value
            if time.monotonic() > deadline:
                raise RuntimeError("not true within %.0f s: %s" % (timeout, expression))
            time.sleep(0.02)

    def evaluate(self, expression, await_promise=False, timeout=60.0):
        r = self.send("Runtime.evaluate", {"expression": expression, "returnByValue": True,
                                            "awaitPromise": await_promise}, timeout=timeout)
        if "exceptionDetails" in r:
            raise RuntimeError("evaluate %r: %s" % (expression, r["exceptionDetails"]))
        return r["result"].get("value")

    def screenshot(self):
        data = base64.b64decode(self.send("Page.captureScreenshot", {"format": "png"})["data"])
        return data, decode_png(data)

    def errors(self):
        """Console errors, uncaught exceptions and error log entries so far, one line each."""
        out = []
        with self._cv:
            events = list(self.events)
        for e in events:
            m, p = e.get("method"), e.get("params", {})
            if m == "Runtime.exceptionThrown":
                d = p.get("exceptionDetails", {})
                out.append("exception: %s %s" % (d.get("text"), d.get("exception", {}).get("description", "")))
            elif m == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
                out.append("console.%s: %s" % (p["type"], " ".join(str(a.get("value", a.get("description")))
                                                                  for a in p.get("args", []))))
            elif m == "Log.entryAdded" and p.get("entry", {}).get("level") == "error":
                out.append("log: %s (%s)" % (p["entry"].get("text"), p["entry"].get("url", "")))
        return out

    def close(self):
        try:
            self.send("Browser.close", session=False, timeout=10)
        except Exception:
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            self.proc.wait()
        for fd in (self._to_child, self._from_child):
            try:
                os.close(fd)
            except OSError:
                pass
        self._log.close()
        shutil.rmtree(self.profile, ignore_errors=True)


def decode_png(data):
    """PNG bytes -> an RGB image with .pixel(x, y) and .width, .height (Debian's python3-pil)."""
    from PIL import Image as PilImage
    img = PilImage.open(io.BytesIO(data)).convert("RGB")

    class Pixels:
        width, height = img.size

        @staticmethod
        def pixel(x, y):
            x, y = int(round(x)), int(round(y))
            if not (0 <= x < img.size[0] and 0 <= y < img.size[1]):
                return None
            return img.getpixel((x, y))

    return Pixels
