"""A small, dependency-free driver for headless Chromium (tests and tools only).

The browser is started with ``--remote-debugging-pipe``: it reads Chrome DevTools Protocol
(CDP) commands from its fd 3 and writes replies and events to its fd 4, one JSON object per
message, each terminated by a NUL byte. The driver spawns the browser with
:func:`os.posix_spawn`, whose file actions put the two pipe ends on exactly fds 3 and 4 in the
child (``subprocess`` can pass fds but not renumber them), in a new session, so that the whole
process group can be killed. Every wait has a deadline; on any error, and always on exit, the
process group is killed and reaped and the temporary profile is removed.

Example
-------
>>> with Chromium() as browser:                       # doctest: +SKIP
...     page = browser.load(Path("out/reference/report.html"))
...     page.problems()                               # [] when everything loaded
...     Path("top.png").write_bytes(browser.screenshot())

Only the standard library is used; the binary is ``chromium`` or ``chromium-browser`` on PATH
(Debian: ``apt-get install chromium``).
"""

from __future__ import annotations

import base64
import fcntl
import json
import os
import select
import shutil
import signal
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any
from urllib.parse import unquote, urlsplit

__all__ = ["BINARY_NAMES", "FLAGS", "Chromium", "ChromiumError", "PageFacts", "find_chromium",
           "png_size"]

BINARY_NAMES = ("chromium", "chromium-browser")

#: Flags for a root user in a container without a display, GPU, network or large /dev/shm.
FLAGS = (
    "--headless=new",
    "--no-sandbox",                     # the setuid/namespace sandbox fails as root in CI
    "--disable-gpu",
    "--disable-dev-shm-usage",          # /dev/shm is 64 MB in docker by default
    "--no-first-run",
    "--no-default-browser-check",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--disable-quic",
    "--disable-extensions",
    "--disable-breakpad",
    "--hide-scrollbars",
    "--mute-audio",
    "--force-color-profile=srgb",       # screenshots with the page's own colours
)

_READ_CHUNK = 1 << 20


class ChromiumError(RuntimeError):
    """The browser could not be started, died, answered with an error or timed out."""


def find_chromium() -> str | None:
    """Path of the first of :data:`BINARY_NAMES` on PATH, or None."""
    for name in BINARY_NAMES:
        path = shutil.which(name)
        if path:
            return path
    return None


def png_size(data: bytes) -> tuple[int, int]:
    """(width, height) in pixels from a PNG's IHDR chunk."""
    if data[:8] != b"\x89PNG\r\n\x1a\n" or data[12:16] != b"IHDR":
        raise ValueError("not a PNG file (no PNG signature and IHDR chunk)")
    return int.from_bytes(data[16:20], "big"), int.from_bytes(data[20:24], "big")


@dataclass(frozen=True)
class PageFacts:
    """What the browser saw after the load event of one page.

    ``images`` holds one dict per ``<img>`` (``src`` shortened, ``alt``, ``complete``,
    ``natural_width``, ``natural_height``, ``loaded`` = complete and naturalWidth > 0);
    ``links`` one dict per ``<a href>`` (absolute ``href``, ``text``); ``headings`` the
    (tag, text) of every h1-h3 in document order. ``console_errors`` collects console.error
    and console.assert calls, uncaught exceptions and browser log entries of level error;
    ``failed_requests`` every network request that failed (url and error text);
    ``missing_link_targets`` the ``file:`` links whose file does not exist (a browser does not
    fetch links while loading, so they are checked on disk).
    """

    url: str
    ready_state: str
    title: str
    images: list[dict[str, Any]]
    links: list[dict[str, str]]
    headings: list[tuple[str, str]]
    text: str
    scroll_width: int
    scroll_height: int
    viewport_width: int
    console_errors: list[str] = field(default_factory=list)
    failed_requests: list[str] = field(default_factory=list)
    missing_link_targets: list[str] = field(default_factory=list)

    @property
    def broken_images(self) -> list[dict[str, Any]]:
        return [image for image in self.images if not image["loaded"]]

    def problems(self) -> list[str]:
        """Everything that did not load, in words; empty for a good page."""
        found = []
        if self.ready_state != "complete":
            found.append(f"document.readyState is {self.ready_state!r}, not 'complete'")
        found += [f"image {i['src']!r} ({i['alt']!r}) did not load: complete={i['complete']},"
                  f" naturalWidth={i['natural_width']}" for i in self.broken_images]
        found += [f"console error: {e}" for e in self.console_errors]
        found += [f"request failed: {r}" for r in self.failed_requests]
        found += [f"link to a missing file: {u}" for u in self.missing_link_targets]
        return found


# The facts are gathered in the page; decode() waits until every image is decoded (a broken
# one rejects, which is caught: its naturalWidth stays 0).
_FACTS_JS = """
(async () => {
  const images = Array.from(document.images);
  await Promise.all(images.map((img) => img.decode().catch(() => null)));
  const short = (s) => s.length > 80 ? s.slice(0, 77) + '...' : s;
  return {
    url: location.href,
    ready_state: document.readyState,
    title: document.title,
    images: images.map((img) => ({
      src: short(img.currentSrc || img.getAttribute('src') || ''),
      alt: img.alt,
      complete: img.complete,
      natural_width: img.naturalWidth,
      natural_height: img.naturalHeight,
      loaded: img.complete && img.naturalWidth > 0,
    })),
    links: Array.from(document.querySelectorAll('a[href]')).map((a) => ({
      href: a.href, text: a.textContent.trim()})),
    headings: Array.from(document.querySelectorAll('h1, h2, h3')).map((h) => [
      h.tagName.toLowerCase(), h.textContent.trim()]),
    text: document.body ? document.body.innerText : '',
    scroll_width: document.documentElement.scrollWidth,
    scroll_height: document.documentElement.scrollHeight,
    viewport_width: window.innerWidth,
  };
})()
"""


class Chromium:
    """One headless Chromium process with one page, driven over the DevTools pipe.

    Parameters
    ----------
    binary
        Browser executable; default :func:`find_chromium`.
    width, height
        Viewport in CSS pixels (device scale factor 1: one CSS pixel is one image pixel).
    timeout
        Seconds allowed for any single step (start, one command, one page load).
    total_timeout
        Seconds the whole session may take; past it every call raises and the browser is
        killed on exit.
    """

    def __init__(self, binary: str | None = None, *, width: int = 1280, height: int = 900,
                 timeout: float = 30.0, total_timeout: float = 60.0) -> None:
        binary = binary or find_chromium()
        if binary is None:
            raise ChromiumError(f"no Chromium on PATH (looked for {', '.join(BINARY_NAMES)});"
                                " Debian: apt-get install chromium")
        self.binary = binary
        self.width, self.height = int(width), int(height)
        self.timeout = float(timeout)
        self.total_timeout = float(total_timeout)
        self.version = ""                 # "Chrome/<version>" once started
        self._pid: int | None = None
        self._profile: str | None = None
        self._log: Any = None
        self._to_browser: int | None = None
        self._from_browser: int | None = None
        self._buffer = b""
        self._next_id = 0
        self._events: list[dict[str, Any]] = []
        self._session: str | None = None
        self._end = 0.0
        self._hung = False

    # -- process ----------------------------------------------------------------------------

    def __enter__(self) -> "Chromium":
        try:
            self._start()
        except BaseException:
            self.close()
            raise
        return self

    def __exit__(self, *exc_info: object) -> None:
        self.close()

    def _start(self) -> None:
        self._end = time.monotonic() + self.total_timeout
        self._profile = tempfile.mkdtemp(prefix="strainwave-chromium-")
        self._log = tempfile.TemporaryFile(prefix="strainwave-chromium-", suffix=".log")
        cmd_read, cmd_write = os.pipe()          # we write commands, the browser reads fd 3
        out_read, out_write = os.pipe()          # the browser writes fd 4, we read
        # The child's ends go above 9 first, so that the dup2 onto 3 and 4 cannot clobber
        # them; the high copies are close-on-exec, the dup2 targets are not.
        child_read, child_write = _dup_high(cmd_read), _dup_high(out_write)
        os.close(cmd_read)
        os.close(out_write)
        self._to_browser, self._from_browser = cmd_write, out_read
        os.set_blocking(cmd_write, False)
        os.set_blocking(out_read, False)
        argv = [self.binary, *FLAGS, f"--user-data-dir={self._profile}",
                f"--window-size={self.width},{self.height}",
                "--remote-debugging-pipe", "about:blank"]
        actions = [(os.POSIX_SPAWN_OPEN, 0, os.devnull, os.O_RDONLY, 0),
                   (os.POSIX_SPAWN_DUP2, self._log.fileno(), 1),
                   (os.POSIX_SPAWN_DUP2, self._log.fileno(), 2),
                   (os.POSIX_SPAWN_DUP2, child_read, 3),
                   (os.POSIX_SPAWN_DUP2, child_write, 4)]
        try:
            self._pid = os.posix_spawn(self.binary, argv, os.environ, file_actions=actions,
                                       setsid=True)
        except OSError as err:
            raise ChromiumError(f"cannot start {self.binary}: {err}") from err
        finally:
            os.close(child_read)
            os.close(child_write)
        version = self._call("Browser.getVersion")
        self.version = version.get("product", "")
        target = self._call("Target.createTarget", {"url": "about:blank"})["targetId"]
        self._session = self._call("Target.attachToTarget",
                                   {"targetId": target, "flatten": True})["sessionId"]
        for domain in ("Page", "Runtime", "Network", "Log"):
            self._call(f"{domain}.enable", session=True)
        self._call("Page.setLifecycleEventsEnabled", {"enabled": True}, session=True)
        self._call("Emulation.setDeviceMetricsOverride",
                   {"width": self.width, "height": self.height, "deviceScaleFactor": 1,
                    "mobile": False}, session=True)

    def close(self) -> None:
        """Ask the browser to quit, then kill its process group and reap it; remove the
        temporary profile. Safe to call more than once."""
        if self._pid is not None and self._to_browser is not None:
            try:
                self._send("Browser.close", {}, deadline=time.monotonic() + 1.0)
            except (OSError, ChromiumError):
                pass
        for fd in (self._to_browser, self._from_browser):
            if fd is not None:
                os.close(fd)              # a browser on the pipe also quits at EOF
        self._to_browser = self._from_browser = None
        if self._pid is not None:
            # Wait for the exit without reaping: the zombie keeps the process group id ours
            # while the group (renderers, GPU and utility processes) is killed.
            _wait_exit(self._pid, 0.0 if self._hung else 3.0)
            try:
                os.killpg(self._pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            _reap(self._pid, 10.0)
            self._pid = None
        if self._log is not None:
            self._log.close()
            self._log = None
        if self._profile is not None:
            shutil.rmtree(self._profile, ignore_errors=True)
            self._profile = None

    def _stderr_tail(self, limit: int = 2000) -> str:
        if self._log is None:
            return ""
        self._log.seek(0)
        text = self._log.read().decode("utf-8", "replace")
        return text[-limit:]

    # -- protocol -----------------------------------------------------------------------------

    def _send(self, method: str, params: dict[str, Any], session: bool = False,
              deadline: float | None = None) -> int:
        self._next_id += 1
        message: dict[str, Any] = {"id": self._next_id, "method": method, "params": params}
        if session:
            message["sessionId"] = self._session
        data = json.dumps(message).encode("utf-8") + b"\0"
        deadline = self._deadline(None) if deadline is None else deadline
        while data:
            left = deadline - time.monotonic()
            if left <= 0:
                self._hung = True
                raise ChromiumError(f"{method}: timed out writing to Chromium")
            _, ready, _ = select.select([], [self._to_browser], [], left)
            if ready:
                try:
                    data = data[os.write(self._to_browser, data):]
                except BrokenPipeError:
                    raise ChromiumError(f"{method}: Chromium closed the DevTools pipe"
                                        f" (exited?); its output:\n{self._stderr_tail()}"
                                        ) from None
        return self._next_id

    def _deadline(self, timeout: float | None) -> float:
        return min(time.monotonic() + (self.timeout if timeout is None else timeout), self._end)

    def _receive(self, deadline: float) -> dict[str, Any]:
        """The next message; events are also kept in ``self._events``."""
        while b"\0" not in self._buffer:
            left = deadline - time.monotonic()
            if left <= 0:
                self._hung = True
                raise ChromiumError("timed out waiting for Chromium")
            ready, _, _ = select.select([self._from_browser], [], [], left)
            if not ready:
                continue
            chunk = os.read(self._from_browser, _READ_CHUNK)
            if not chunk:
                raise ChromiumError(f"Chromium closed the DevTools pipe (exited?);"
                                    f" its output:\n{self._stderr_tail()}")
            self._buffer += chunk
        raw, self._buffer = self._buffer.split(b"\0", 1)
        message = json.loads(raw)
        if "method" in message:
            self._events.append(message)
        return message

    def _call(self, method: str, params: dict[str, Any] | None = None, *,
              session: bool = False, timeout: float | None = None) -> dict[str, Any]:
        if self._pid is None or self._to_browser is None:
            raise ChromiumError("Chromium is not running (use it as a context manager)")
        deadline = self._deadline(timeout)
        sent = self._send(method, params or {}, session, deadline)
        while True:
            try:
                message = self._receive(deadline)
            except ChromiumError as err:
                raise ChromiumError(f"{method}: {err}") from None
            if message.get("id") == sent:
                if "error" in message:
                    raise ChromiumError(f"{method} failed: {message['error']}")
                return message.get("result", {})

    def _wait_event(self, match, deadline: float) -> dict[str, Any]:
        seen = 0
        while True:
            for event in self._events[seen:]:
                if match(event):
                    return event
            seen = len(self._events)
            self._receive(deadline)

    # -- page ---------------------------------------------------------------------------------

    def load(self, page: Path | str, timeout: float | None = None) -> PageFacts:
        """Navigate to ``page`` (a path or a URL), wait for its load event and return what the
        browser saw, with the console errors and failed requests of this navigation."""
        url = _as_url(page)
        deadline = self._deadline(timeout)
        self._events.clear()
        result = self._call("Page.navigate", {"url": url}, session=True, timeout=timeout)
        if result.get("errorText"):
            raise ChromiumError(f"cannot open {url}: {result['errorText']}")
        frame, loader = result.get("frameId"), result.get("loaderId")

        def main_frame_loaded(event: dict[str, Any]) -> bool:
            params = event.get("params", {})
            return (event.get("method") == "Page.lifecycleEvent" and params.get("name") == "load"
                    and params.get("frameId") == frame
                    and (loader is None or params.get("loaderId") == loader))

        try:
            self._wait_event(main_frame_loaded, deadline)
        except ChromiumError as err:
            raise ChromiumError(f"{url}: no load event: {err}") from None
        value = self.evaluate(_FACTS_JS, timeout=max(1.0, deadline - time.monotonic()))
        value["headings"] = [tuple(h) for h in value["headings"]]
        missing = [link["href"] for link in value["links"] if link["href"].startswith("file:")
                   and not Path(unquote(urlsplit(link["href"]).path)).exists()]
        return PageFacts(**value, console_errors=self._console_errors(),
                         failed_requests=self._failed_requests(), missing_link_targets=missing)

    def evaluate(self, expression: str, timeout: float | None = None) -> Any:
        """The JSON value of a JavaScript expression in the page (promises are awaited)."""
        result = self._call("Runtime.evaluate",
                            {"expression": expression, "returnByValue": True,
                             "awaitPromise": True}, session=True, timeout=timeout)
        if "exceptionDetails" in result:
            details = result["exceptionDetails"]
            text = details.get("exception", {}).get("description") or details.get("text")
            raise ChromiumError(f"JavaScript error: {text}")
        return result["result"].get("value")

    def screenshot(self, full_page: bool = False, timeout: float | None = None) -> bytes:
        """PNG of the viewport (``width`` x ``height`` pixels, the page top) or of the whole
        page."""
        params: dict[str, Any] = {"format": "png"}
        if full_page:
            size = self._call("Page.getLayoutMetrics", session=True)["cssContentSize"]
            params["clip"] = {"x": 0, "y": 0, "width": max(1, round(size["width"])),
                              "height": max(1, round(size["height"])), "scale": 1}
            params["captureBeyondViewport"] = True
        data = self._call("Page.captureScreenshot", params, session=True, timeout=timeout)
        return base64.b64decode(data["data"])

    def _console_errors(self) -> list[str]:
        errors = []
        for event in self._events:
            method, params = event.get("method"), event.get("params", {})
            if method == "Runtime.consoleAPICalled" and params.get("type") in ("error", "assert"):
                args = params.get("args", [])
                errors.append(" ".join(str(a.get("value", a.get("description", "")))
                                       for a in args))
            elif method == "Runtime.exceptionThrown":
                details = params.get("exceptionDetails", {})
                errors.append(details.get("exception", {}).get("description")
                              or details.get("text", "exception"))
            elif method == "Log.entryAdded" and params.get("entry", {}).get("level") == "error":
                entry = params["entry"]
                errors.append(f"{entry.get('text', '')} ({entry.get('url', '')})".strip())
        return errors

    def _failed_requests(self) -> list[str]:
        urls = {}
        failed = []
        for event in self._events:
            method, params = event.get("method"), event.get("params", {})
            if method == "Network.requestWillBeSent":
                urls[params["requestId"]] = params["request"]["url"]
            elif method == "Network.loadingFailed" and not params.get("canceled"):
                url = urls.get(params["requestId"], "?")
                failed.append(f"{url[:100]}: {params.get('errorText', '')}")
            elif method == "Network.responseReceived":
                status = params.get("response", {}).get("status", 200)
                if status >= 400:
                    failed.append(f"{params['response'].get('url', '?')[:100]}: HTTP {status}")
        return failed


def _dup_high(fd: int) -> int:
    """A close-on-exec duplicate of ``fd`` numbered 10 or above."""
    return fcntl.fcntl(fd, fcntl.F_DUPFD_CLOEXEC, 10)


def _as_url(page: Path | str) -> str:
    text = str(page)
    if isinstance(page, str) and text.startswith(("file:", "http:", "https:", "data:", "about:")):
        return text
    return Path(page).resolve().as_uri()


def _wait_exit(pid: int, timeout: float) -> bool:
    """Whether child ``pid`` exited within ``timeout`` seconds; it is left unreaped."""
    end = time.monotonic() + timeout
    while True:
        try:
            if os.waitid(os.P_PID, pid, os.WEXITED | os.WNOHANG | os.WNOWAIT) is not None:
                return True
        except ChildProcessError:
            return True
        if time.monotonic() >= end:
            return False
        time.sleep(0.02)


def _reap(pid: int, timeout: float) -> None:
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        try:
            if os.waitpid(pid, os.WNOHANG)[0]:
                return
        except ChildProcessError:
            return
        time.sleep(0.02)
    raise ChromiumError(f"Chromium (pid {pid}) did not die after SIGKILL")
