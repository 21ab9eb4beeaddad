"""The `playroom` command: subcommands are listed and the simulator's commands run."""

from __future__ import annotations

import json

import cv2

from playroom_cli.main import build_parser, main


def test_help_lists_the_subcommands(capsys):
    assert main([]) == 0
    out = capsys.readouterr().out
    for command in ("sim", "bench"):
        assert command in out


def test_bench_lists_sim():
    parser = build_parser()
    args = parser.parse_args(["bench", "sim", "--quick", "--json"])
    assert args.quick and args.json


def test_sim_catalogue_writes_a_contact_sheet(tmp_path, capsys):
    out = tmp_path / "sheet.png"
    assert main(["sim", "catalogue", "--out", str(out), "--scale", "1"]) == 0
    image = cv2.imread(str(out))
    assert image is not None and image.shape[1] >= 96 * 5


def test_sim_room_writes_views_and_prints_the_spec(tmp_path, capsys):
    assert main(["sim", "room", "--seed", "2", "--out", str(tmp_path), "--json"]) == 0
    spec = json.loads(capsys.readouterr().out.splitlines()[0])
    assert spec["seed"] == 2
    for name in ("solver_96x72.png", "setter.png", "overhead.png"):
        assert cv2.imread(str(tmp_path / name)) is not None


def test_bench_sim_reports_every_number(monkeypatch):
    from sim import bench

    result = bench.run(quick=True, seeds=range(2))
    for key in (
        "steps_per_s_both_views",
        "steps_per_s_one_view",
        "physics_steps_per_s",
        "new_room_ms",
        "bare_mujoco_ratio",
    ):
        assert result[key] > 0, key
    json.dumps(result)


def test_building_the_parser_imports_no_heavy_library():
    import subprocess
    import sys

    code = (
        "import sys, playroom_cli.main as m; m.build_parser(); "
        "print(' '.join(k for k in ('mujoco', 'torch', 'numpy', 'pyarrow', 'gymnasium') if k in sys.modules))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == ""  # `playroom play` must start fast and light


def test_a_command_with_subcommands_alone_prints_its_subcommands(capsys):
    assert main(["rate"]) == 2
    out = capsys.readouterr().out
    assert out.startswith("usage: playroom rate") and "serve" in out and "agreement" in out


def test_a_cli_mistake_ends_with_one_line_not_a_traceback(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    monkeypatch.delenv("PLAYROOM_TRACEBACK", raising=False)
    assert main(["train", "missing.yaml"]) == 2
    err = capsys.readouterr().err
    assert err == "playroom train: missing.yaml: no such config file\n", err
