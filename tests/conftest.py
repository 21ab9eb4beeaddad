"""Suite-wide hooks: the summary says loudly when the browser tests could not run.

A browser test without Chromium (or Playwright) is skipped with a reason starting with
`browser_testlib.NO_BROWSER`; one "s" among hundreds of dots is easy to miss, so the summary names them and
says how to install the browser (`make chromium`, which `make setup` and `make test` run before pytest).
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).parent))  # browser_testlib, beside this file
from browser_testlib import NO_BROWSER  # noqa: E402


def browser_skips(terminalreporter) -> list[tuple[str, str]]:
    """Returns (test id, reason) of each test skipped because it could not drive a browser."""
    found = []
    for report in terminalreporter.stats.get("skipped", []):
        longrepr = report.longrepr
        reason = longrepr[2] if isinstance(longrepr, tuple) and len(longrepr) == 3 else str(longrepr)
        reason = reason.removeprefix("Skipped: ")
        if reason.startswith(NO_BROWSER):
            found.append((report.nodeid, reason))
    return found


def pytest_terminal_summary(terminalreporter, exitstatus, config) -> None:
    skipped = browser_skips(terminalreporter)
    if not skipped:
        return
    terminalreporter.section("browser tests NOT run", sep="!", red=True, bold=True)
    reasons = sorted({reason.removeprefix(NO_BROWSER).lstrip(": ") for _, reason in skipped})
    tests = f"{len(skipped)} browser test{'s' if len(skipped) > 1 else ''}"
    terminalreporter.write_line(f"{tests} skipped: {'; '.join(reasons)}", red=True, bold=True)
    for nodeid, _ in skipped:
        terminalreporter.write_line(f"  {nodeid}")
