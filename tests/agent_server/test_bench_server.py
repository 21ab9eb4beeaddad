"""`playroom bench server --quick` runs end to end and reports every number the issue asks for."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
KEYS = {
    "loop_hz_mean",
    "loop_hz_p01",
    "frame_latency_ms_p50",
    "frame_latency_ms_p99",
    "instruction_to_obs_steps",
    "dropped_frame_ratio",
    "client_cpu_percent",
    "max_sessions_at_30hz",
}


@pytest.mark.slow
def test_quick_bench_reports_every_number():
    command = [
        sys.executable,
        "-m",
        "playroom_cli.main",
        "bench",
        "server",
        "--quick",
        "--json",
        "--seconds",
        "5",
    ]
    result = subprocess.run(command, cwd=ROOT, capture_output=True, text=True, timeout=180)
    assert result.returncode == 0, result.stderr
    numbers = json.loads(result.stdout.strip().splitlines()[-1])
    assert KEYS <= set(numbers)
    assert numbers["instruction_to_obs_steps"] == 1 and numbers["max_sessions_at_30hz"] >= 1
