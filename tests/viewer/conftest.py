"""A headless Chromium for the viewer's tests: the system's browser driven by Playwright's API, loopback only.

Nothing is downloaded: Playwright drives the executable at ``MJWS_CHROMIUM`` (default: ``chromium`` on
the PATH, Debian's package, which ``.ci/run`` installs). Without Playwright or a browser the tests are
skipped saying which and how to get it; ``MJWS_REQUIRE_BROWSER=1`` (set by ``.ci/run``) turns that skip
into a failure, so that CI cannot pass without having run them.
"""

from __future__ import annotations

import os
import shutil
import tempfile
from collections.abc import Iterator
from typing import Any

import pytest

# The flags of a browser that talks to nothing but the page it is given; software WebGL (SwiftShader).
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
    "--disable-background-networking", "--disable-component-update", "--disable-sync",
    "--use-angle=swiftshader", "--enable-unsafe-swiftshader",
]  # fmt: skip


def _unavailable(why: str) -> None:
    if os.environ.get("MJWS_REQUIRE_BROWSER", "") not in ("", "0"):
        pytest.fail(f"{why} (MJWS_REQUIRE_BROWSER is set: CI must run the browser tests)")
    pytest.skip(why)


@pytest.fixture(scope="session")
def chromium() -> Iterator[Any]:
    """A Playwright ``BrowserContext`` of the system Chromium (a fresh, empty profile; deleted after)."""
    try:
        from playwright.sync_api import Error, sync_playwright
    except ImportError:
        _unavailable("no Playwright: pip install 'mjws[test]' (the browser tests drive the system Chromium)")
    exe = os.environ.get("MJWS_CHROMIUM") or shutil.which("chromium") or shutil.which("chromium-browser")
    if not exe:
        _unavailable("no Chromium on the PATH: sudo apt-get install chromium (or set MJWS_CHROMIUM)")
    profile = tempfile.mkdtemp(prefix="mjws-chromium-")
    try:
        with sync_playwright() as p:
            try:
                ctx = p.chromium.launch_persistent_context(profile, executable_path=exe, args=FLAGS, headless=True,
                                                           viewport={"width": 1280, "height": 800})  # fmt: skip
            except Error as exc:
                _unavailable(f"{exe} does not start headless: {str(exc).splitlines()[0]}")
            yield ctx
            ctx.close()
    finally:
        shutil.rmtree(profile, ignore_errors=True)
