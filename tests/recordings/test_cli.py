"""The recordings subcommands, run through the `playroom` entry point."""

import json

from playroom_cli.main import main
from recordings.codec import CodecConfig
from recordings.synthetic import synthetic_episode
from recordings.writer import SessionWriter, WriterConfig


def _session(root, n_episodes=2, finish_last=True):
    writer = SessionWriter(root, "s0", WriterConfig(chunk_steps=4, codec=CodecConfig("png")))
    for e in range(n_episodes):
        start, steps, end = synthetic_episode("s0", e, 10, seed=e, nq=3, nv=3)
        episode = writer.start_episode(start)
        for step in steps:
            episode.add_step(step)
        if finish_last or e < n_episodes - 1:
            episode.end(end)
    writer.close()


def test_check_passes_a_clean_session(tmp_path, capsys):
    _session(tmp_path)
    assert main(["recordings", "check", str(tmp_path)]) == 0
    assert "2 episodes, 0 problems" in capsys.readouterr().out


def test_check_fails_and_names_the_file_then_repair_fixes_it(tmp_path, capsys):
    _session(tmp_path, finish_last=False)
    assert main(["recordings", "check", str(tmp_path)]) == 1
    assert "episode-000001.partial" in capsys.readouterr().err
    assert main(["recordings", "repair", str(tmp_path)]) == 0
    assert "episode 1 recovered, 8 steps" in capsys.readouterr().out
    assert main(["recordings", "check", str(tmp_path), "--decode-frames"]) == 0


def test_check_of_an_empty_directory_says_so(tmp_path, capsys):
    assert main(["recordings", "check", str(tmp_path)]) == 2
    assert "no session found" in capsys.readouterr().err


def test_export_rrd_writes_the_file(tmp_path):
    _session(tmp_path / "s")
    out = tmp_path / "e.rrd"
    assert main(["export", "rrd", str(tmp_path / "s"), "--episode", "1", "--out", str(out)]) == 0
    assert out.stat().st_size > 0


def test_bench_quick_prints_one_json_object(tmp_path, capsys, monkeypatch):
    import recordings.bench as bench

    monkeypatch.setattr(bench, "QUICK", bench.BenchConfig(episodes=1, steps=31))
    assert main(["bench", "recordings", "--json", "--quick"]) == 0
    result = json.loads(capsys.readouterr().out)
    for key in (
        "bytes_per_frame",
        "psnr_db",
        "write_us_per_step",
        "write_overhead_vs_sim_step",
        "read_frames_per_s",
        "unroll_frames_per_s",
        "sim_step_ms_assumed",
    ):
        assert key in result, key
    # The default codec (PNG) is lossless; H.264 is checked for >= 40 dB in test_writer_reader.
    assert result["lossless"] is True and result["codec"] == "png" and result["frames"] == "rendered"


def test_export_lerobot_writes_a_v3_dataset(tmp_path, capsys):
    _session(tmp_path / "s")
    out = tmp_path / "lerobot"
    assert main(["export", "lerobot", str(tmp_path / "s"), "--out", str(out), "--role", "setter"]) == 0
    assert "wrote 2 episodes" in capsys.readouterr().out
    assert json.loads((out / "meta" / "info.json").read_text())["codebase_version"] == "v3.0"


def test_missing_directory_and_episode_get_clear_errors(tmp_path, capsys):
    assert main(["recordings", "check", str(tmp_path / "nope")]) == 2
    assert "not a directory" in capsys.readouterr().err
    _session(tmp_path / "s")
    assert (
        main(["export", "rrd", str(tmp_path / "s"), "--episode", "7", "--out", str(tmp_path / "x.rrd")]) == 1
    )
    assert "episode_id: 7" in capsys.readouterr().err
