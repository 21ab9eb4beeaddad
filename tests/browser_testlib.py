"""Real-browser tests: Debian's chromium driven by Playwright.

`chromium_path()` finds the browser and, when it is missing and we run as root with apt-get, installs the
Debian package (`apt-get install chromium`); otherwise the calling test is skipped with the reason.
Playwright's own browser download is never used (it fails without internet): we launch the system binary
with `executable_path`.
"""

from __future__ import annotations

import os
import shutil
import subprocess
from collections.abc import Iterator
from contextlib import contextmanager

import pytest

CANDIDATES = ("/usr/bin/chromium", "/usr/bin/chromium-browser", "/usr/bin/google-chrome")


def _installed() -> str | None:
    env = os.environ.get("PLAYROOM_CHROMIUM")
    if env and os.path.exists(env):
        return env
    for path in CANDIDATES:
        if os.path.exists(path):
            return path
    return None


def chromium_path() -> str:
    """The chromium executable, installing Debian's package if we can; skips the test if we cannot."""
    path = _installed()
    if path:
        return path
    if os.geteuid() != 0 or shutil.which("apt-get") is None:
        pytest.skip(
            "no chromium at /usr/bin/chromium and cannot install it (needs root and apt-get): "
            "run `apt-get install chromium`"
        )
    env = {**os.environ, "DEBIAN_FRONTEND": "noninteractive"}
    try:
        subprocess.run(["apt-get", "update"], check=True, capture_output=True, timeout=300, env=env)
        subprocess.run(
            ["apt-get", "install", "-y", "--no-install-recommends", "chromium"],
            check=True,
            capture_output=True,
            timeout=600,
            env=env,
        )
    except (subprocess.SubprocessError, OSError) as exc:
        pytest.skip(f"installing Debian's chromium failed: {exc}")
    path = _installed()
    if path is None:
        pytest.skip("apt-get install chromium did not provide /usr/bin/chromium")
    return path


@contextmanager
def headless_page(width: int = 1280, height: int = 800) -> Iterator[object]:
    """A Playwright page in headless chromium (software rendering, WebGL through SwiftShader)."""
    sync_api = pytest.importorskip(
        "playwright.sync_api", reason="playwright is not installed (pip install playwright)"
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
