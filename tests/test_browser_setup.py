"""The browser tests' setup: `make setup` and `make test` ensure Debian's Chromium before pytest starts
(never mid-test), and where there is none pytest's summary says which browser tests did not run and how to
install it. No test here installs anything: apt-get is always pointed at a path that does not exist."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

TESTS = Path(__file__).resolve().parent
ROOT = TESTS.parent
NO_APT = ("CHROMIUM=/nonexistent/chromium", "APT_GET=/nonexistent/apt-get")


def _make(*args: str) -> subprocess.CompletedProcess:
    if shutil.which("make") is None:
        pytest.skip("make is not installed")
    return subprocess.run(["make", *args], cwd=ROOT, capture_output=True, text=True, timeout=120)


def test_make_test_and_setup_ensure_chromium_before_pytest():
    plan = _make("-n", "test", *NO_APT).stdout
    assert "/nonexistent/apt-get install" in plan and "-m pytest" in plan
    assert plan.index("/nonexistent/apt-get install") < plan.index("-m pytest")
    assert "/nonexistent/apt-get install" in _make("-n", "setup", *NO_APT).stdout


def test_make_chromium_says_why_when_it_cannot_install_and_goes_on():
    done = _make("-s", "chromium", *NO_APT)
    assert done.returncode == 0, done.stderr
    # As root the missing apt-get is named; otherwise (without password-less sudo) the missing root.
    assert "the browser tests will be skipped" in done.stdout
    present = _make("-s", "chromium", f"CHROMIUM={sys.executable}", "APT_GET=/nonexistent/apt-get")
    assert present.returncode == 0 and present.stdout == ""  # a browser is there: nothing to do


def test_the_summary_names_the_browser_tests_that_did_not_run(tmp_path):
    for helper in ("conftest.py", "browser_testlib.py"):
        shutil.copy(TESTS / helper, tmp_path / helper)
    (tmp_path / "test_page.py").write_text(
        "from browser_testlib import headless_page\n\n\n"
        "def test_opens_a_page():\n"
        "    with headless_page() as page:\n"
        "        page.goto('about:blank')\n\n\n"
        "def test_without_a_browser():\n"
        "    assert True\n"
    )
    env = {**os.environ, "PLAYROOM_CHROMIUM": str(tmp_path / "no-chromium")}
    done = subprocess.run(
        [sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", str(tmp_path)],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert done.returncode == 0, done.stdout + done.stderr
    summary = done.stdout
    assert "browser tests NOT run" in summary
    assert (
        f"1 browser test skipped: no Chromium at {tmp_path / 'no-chromium'}; run `make chromium`" in summary
    )
    assert "test_page.py::test_opens_a_page" in summary and "test_without_a_browser" not in summary
