"""The documentation site looked at in a real browser: headless Chromium (Debian's ``chromium``
package) loads the built home page, the env manual and one API page over HTTP, with no console
error, an uncaught exception or a failed load, finds the nav, the search box and the observation
table, and takes a screenshot of each.

Chromium is driven through the DevTools protocol on a pipe (``--remote-debugging-pipe``), with
the standard library only. Where Chromium is not installed the test skips and says why; ``make
docs`` does not need it. The screenshots land in the test's temporary directory, and also in
``$DOCS_SCREENSHOTS`` when that names a directory.
"""

from __future__ import annotations

import base64
import functools
import http.server
import json
import os
import select
import shutil
import subprocess
import threading
import time
from pathlib import Path

import pytest
from test_docs_site import _build

ROOT = Path(__file__).resolve().parents[1]
BROWSERS = ("chromium", "chromium-browser", "google-chrome")
#: page → what must be on it (a CSS selector each) once loaded.
PAGES = {
    "index.html": {"nav": "nav.md-nav--primary", "search": "input.md-search__input",
                   "figure": "img[src$='demo.png']"},
    "env/index.html": {"nav": "nav.md-nav--primary", "search": "input.md-search__input",
                       "observation table": "article table"},
    "api/gym_libration.benchmark.evaluation/index.html": {
        "nav": "nav.md-nav--primary", "search": "input.md-search__input",
        "API entry": "div.doc-function", "cross-reference": "a.autorefs-internal"},
}


def _browser() -> str | None:
    return next((shutil.which(b) for b in BROWSERS if shutil.which(b)), None)


class DevTools:
    """A headless Chromium driven over ``--remote-debugging-pipe`` (fd 3 in, fd 4 out, one JSON
    message per NUL-terminated chunk)."""

    def __init__(self, exe: str, profile: Path):
        to_child, self._w = os.pipe()
        self._r, from_child = os.pipe()

        def fds():  # the child's fd 3 reads our messages, its fd 4 writes the replies
            a, b = os.dup(to_child), os.dup(from_child)
            os.dup2(a, 3)
            os.dup2(b, 4)

        self.proc = subprocess.Popen(
            [exe, "--headless", "--no-sandbox", "--disable-gpu", "--remote-debugging-pipe",
             "--no-first-run", "--no-default-browser-check", f"--user-data-dir={profile}",
             "about:blank"],
            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, pass_fds=(3, 4),
            preexec_fn=fds)
        os.close(to_child)
        os.close(from_child)
        self._id, self._buf, self.events = 0, b"", []

    def _read(self, timeout: float) -> dict | None:
        while b"\0" not in self._buf:
            ready, _, _ = select.select([self._r], [], [], timeout)
            if not ready:
                return None
            chunk = os.read(self._r, 1 << 20)
            if not chunk:
                raise RuntimeError("chromium closed the DevTools pipe")
            self._buf += chunk
        msg, self._buf = self._buf.split(b"\0", 1)
        return json.loads(msg)

    def call(self, method: str, session: str | None = None, timeout: float = 60, **params):
        self._id += 1
        msg = {"id": self._id, "method": method, "params": params}
        if session:
            msg["sessionId"] = session
        os.write(self._w, json.dumps(msg).encode() + b"\0")
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            reply = self._read(deadline - time.monotonic())
            if reply is None:
                break
            if reply.get("id") == self._id:
                if "error" in reply:
                    raise RuntimeError(f"{method}: {reply['error']}")
                return reply.get("result", {})
            self.events.append(reply)
        raise TimeoutError(method)

    def wait_for(self, method: str, timeout: float = 60) -> None:
        deadline = time.monotonic() + timeout
        while not any(e.get("method") == method for e in self.events):
            if time.monotonic() > deadline:
                raise TimeoutError(method)
            reply = self._read(deadline - time.monotonic())
            if reply is not None:
                self.events.append(reply)

    def settle(self, seconds: float) -> None:
        """Collect events for ``seconds`` (the page's scripts, the search index)."""
        deadline = time.monotonic() + seconds
        while (left := deadline - time.monotonic()) > 0:
            reply = self._read(left)
            if reply is not None:
                self.events.append(reply)

    def close(self) -> None:
        try:
            self.call("Browser.close", timeout=10)
        except (RuntimeError, TimeoutError, OSError):
            pass
        try:
            self.proc.wait(timeout=10)
        except subprocess.TimeoutExpired:
            self.proc.kill()
        os.close(self._w)
        os.close(self._r)


def errors(events: list[dict]) -> list[str]:
    """The console errors, uncaught exceptions and failed loads among DevTools events."""
    out = []
    for e in events:
        p = e.get("params", {})
        if e.get("method") == "Runtime.consoleAPICalled" and p.get("type") in ("error", "assert"):
            out.append("console: " + " ".join(str(a.get("value", a.get("description")))
                                             for a in p.get("args", [])))
        elif e.get("method") == "Runtime.exceptionThrown":
            d = p.get("exceptionDetails", {})
            out.append("exception: " + d.get("exception", {}).get("description", d.get("text", "")))
        elif e.get("method") == "Log.entryAdded" and p["entry"].get("level") == "error":
            out.append(f"log: {p['entry'].get('text')} {p['entry'].get('url', '')}")
    return out


@pytest.fixture(scope="module")
def served(tmp_path_factory):
    site = tmp_path_factory.mktemp("site")
    r = _build(ROOT / "mkdocs.yml", site)
    assert r.returncode == 0, r.stderr[-3000:]
    handler = functools.partial(type("Quiet", (http.server.SimpleHTTPRequestHandler,),
                                     {"log_message": lambda *a: None}), directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    yield f"http://127.0.0.1:{server.server_address[1]}/"
    server.shutdown()


def test_the_site_in_a_real_browser(served, tmp_path):
    exe = _browser()
    if exe is None:
        pytest.skip("no Chromium on PATH (Debian: apt-get install chromium): the site was not "
                    "looked at in a browser")
    shots = [tmp_path]
    if os.environ.get("DOCS_SCREENSHOTS"):
        shots.append(Path(os.environ["DOCS_SCREENSHOTS"]))
        shots[-1].mkdir(parents=True, exist_ok=True)
    browser = DevTools(exe, tmp_path / "profile")
    try:
        target = browser.call("Target.createTarget", url="about:blank")["targetId"]
        session = browser.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        for method in ("Page.enable", "Runtime.enable", "Log.enable"):
            browser.call(method, session)
        browser.call("Emulation.setDeviceMetricsOverride", session, width=1280, height=900,
                     deviceScaleFactor=1, mobile=False)
        for page, wanted in PAGES.items():
            browser.events.clear()
            browser.call("Page.navigate", session, url=served + page)
            browser.wait_for("Page.loadEventFired")
            browser.settle(1.5)
            found = browser.call("Runtime.evaluate", session, returnByValue=True, expression=(
                "JSON.stringify(Object.fromEntries(Object.entries(%s).map(([k, s]) => "
                "[k, document.querySelectorAll(s).length])))" % json.dumps(wanted)))
            counts = json.loads(found["result"]["value"])
            assert all(counts.values()), f"{page}: missing {[k for k, n in counts.items() if not n]}"
            if page.startswith("env/"):
                rows = browser.call("Runtime.evaluate", session, returnByValue=True, expression=(
                    "document.querySelector('article table').querySelectorAll('tr').length"))
                assert rows["result"]["value"] == 1 + 15  # header, 0..13, the 14–17 block
            assert not errors(browser.events), f"{page}: {errors(browser.events)}"
            png = base64.b64decode(browser.call("Page.captureScreenshot", session,
                                                format="png")["data"])
            assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 10_000
            name = (page.removesuffix("index.html").strip("/").replace("/", "_") or "home") + ".png"
            for d in shots:
                (d / name).write_bytes(png)
    finally:
        browser.close()


def test_a_console_error_is_seen(tmp_path):
    """The check above can fail: a page that logs an error and throws is caught."""
    exe = _browser()
    if exe is None:
        pytest.skip("no Chromium on PATH (Debian: apt-get install chromium)")
    page = tmp_path / "bad.html"
    page.write_text("<script>console.error('boom'); throw new Error('uncaught');</script>")
    browser = DevTools(exe, tmp_path / "profile")
    try:
        target = browser.call("Target.createTarget", url="about:blank")["targetId"]
        session = browser.call("Target.attachToTarget", targetId=target, flatten=True)["sessionId"]
        browser.call("Runtime.enable", session)
        browser.call("Page.enable", session)
        browser.call("Page.navigate", session, url=page.as_uri())
        browser.wait_for("Page.loadEventFired")
        browser.settle(0.5)
        found = errors(browser.events)
        assert any("boom" in e for e in found) and any("uncaught" in e for e in found), found
    finally:
        browser.close()
