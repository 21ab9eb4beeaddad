"""Real-browser tests: Debian's chromium driven by Playwright.

`chromium_path()` finds the browser; without one (or without Playwright) the calling test is skipped with a
reason starting with `NO_BROWSER`, which pytest's summary repeats (tests/conftest.py). Nothing is installed
mid-test: `make chromium` (run by `make setup` and `make test` before pytest) installs Debian's package.
Playwright's own browser download is never used (it fails without internet): we launch the system binary
with `executable_path`.
"""

from __future__ import annotations

import os
from collections.abc import Iterator
from contextlib import contextmanager

import pytest

CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome")
NO_BROWSER = "browser test not run"
"""How a browser test's skip reason starts when it cannot drive a browser (tests/conftest.py counts them)."""


def _installed() -> str | None:
    """Returns $PLAYROOM_CHROMIUM when set (None if it is no file: a test's way to see the suite without a
    browser), else the first of `CANDIDATES` that exists."""
    env = os.environ.get("PLAYROOM_CHROMIUM")
    if env:
        return env if os.path.exists(env) else None
    return next((path for path in CANDIDATES if os.path.exists(path)), None)


def chromium_path() -> str:
    """Returns the chromium executable; skips the calling test, saying how to install it, if there is none."""
    path = _installed()
    if path is None:
        looked = os.environ.get("PLAYROOM_CHROMIUM") or ", ".join(CANDIDATES)
        pytest.skip(
            f"{NO_BROWSER}: no Chromium at {looked}; run `make chromium` as root (apt-get install chromium)"
        )
    return path


@contextmanager
def headless_page(width: int = 1280, height: int = 800) -> Iterator[object]:
    """A Playwright page in headless chromium (software rendering, WebGL through SwiftShader)."""
    sync_api = pytest.importorskip(
        "playwright.sync_api", reason=f"{NO_BROWSER}: playwright is not installed (pip install -e '.[dev]')"
    )
    executable = chromium_path()
    with sync_api.sync_playwright() as pw:
        browser = pw.chromium.launch(
            executable_path=executable,
            headless=True,
            args=[
                "--no-sandbox",
                "--use-angle=swiftshader",
                "--enable-unsafe-swiftshader",
                "--ignore-gpu-blocklist",
            ],
        )
        try:
            page = browser.new_page(viewport={"width": width, "height": height})
            yield page
        finally:
            browser.close()
