"""The command line: each subcommand, and bad input ending cleanly with status 2."""

import json
import subprocess
import sys

import numpy as np
import pytest

import pentapod_kin as pk
from pentapod_kin.cli import main


def test_robot_table_and_json(capsys):
    assert main(["robot"]) == 0
    out = capsys.readouterr().out
    assert "legs            5" in out and "stand height    100.0 mm" in out
    assert "theta 1320.0..1680.0 us" in out  # the servo model: limits as pulses
    assert "servo           DS3218 (1.86 N m stall, rated 0.16 s per 60 deg" in out
    assert "servo speed     5.890 rad/s (0.178 s per 60 deg)" in out
    assert main(["robot", "--json"]) == 0
    assert pk.Robot.from_dict(json.loads(capsys.readouterr().out)) == pk.Robot()


def test_custom_robot_file(tmp_path, capsys):
    path = tmp_path / "hexapod.json"
    path.write_text(json.dumps(pk.Robot(n_legs=6).to_dict()))
    assert main(["robot", "--robot", str(path)]) == 0
    assert "legs            6" in capsys.readouterr().out


def test_workspace_writes_png(tmp_path, capsys):
    out = tmp_path / "ws.png"
    assert main(["workspace", "--out", str(out), "--resolution", "0.01"]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_schedule_of_the_neutral_pose_and_of_typed_angles(capsys):
    assert main(["schedule", "--pose", "neutral"]) == 0
    neutral = capsys.readouterr().out
    assert "2, 5, 8, 11, 14" in neutral and "idle to frame end" in neutral
    q = np.degrees(pk.inverse(pk.Robot(), pk.Robot().neutral_feet)[0]).ravel()
    assert main(["schedule", *map(str, q)]) == 0
    assert capsys.readouterr().out == neutral


@pytest.mark.parametrize("terrain", ["flat", "incline:0.1:90", "rough:0.015"])
def test_simulate_prints_figures_and_writes_a_summary(tmp_path, capsys, terrain):
    out = tmp_path / "walk.png"
    argv = ["simulate", "--vx", "0.1", "--wz", "0.2", "--seconds", "1.5", "--terrain", terrain,
            "--out", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    assert "distance" in printed and "mean speed" in printed and "minimum margin" in printed
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_simulate_crawls_on_the_legs_left(tmp_path, capsys):
    out = tmp_path / "crawl.png"
    argv = ["simulate", "--vx", "0.1", "--seconds", "8", "--disabled-legs", "2", "--out", str(out)]
    assert main(argv) == 0
    printed = capsys.readouterr().out
    distance = float(printed.split()[1])
    assert distance >= 0.4 and "minimum margin 5.0 mm" in printed
    assert out.read_bytes()[:4] == b"\x89PNG"


def test_simulate_animation_has_a_progress_bar(tmp_path, capsys):
    out = tmp_path / "walk.gif"
    assert main(["simulate", "--seconds", "0.6", "--fps", "5", "--out", str(out)]) == 0
    assert "rendering: 100%|#" in capsys.readouterr().err
    assert out.read_bytes()[:4] == b"GIF8"


def test_design_writes_plot_and_csv(tmp_path, capsys):
    out, csv = tmp_path / "trade.png", tmp_path / "sweep.csv"
    argv = ["design", "--steps", "2", "--headings", "0", "--seconds", "4",
            "--out", str(out), "--csv", str(csv)]
    assert main(argv) == 0
    assert "4 designs" in capsys.readouterr().out
    assert out.read_bytes()[:4] == b"\x89PNG" and csv.read_text().startswith("coxa,")


def _bad_json(tmp_path):
    path = tmp_path / "bad.json"
    path.write_text("{not json")
    return str(path)


def _bad_robot(tmp_path):
    path = tmp_path / "robot.json"
    path.write_text(json.dumps({"coxa": -1}))
    return str(path)


@pytest.mark.parametrize(
    ("argv", "match"),
    [
        (lambda tmp: ["robot", "--robot", str(tmp / "missing.json")], "cannot read robot file"),
        (lambda tmp: ["robot", "--robot", _bad_json(tmp)], "is refused: not valid JSON"),
        (lambda tmp: ["robot", "--robot", _bad_robot(tmp)],
         "coxa must be a finite number in [0.001, 1], got -1"),
        (lambda tmp: ["workspace", "--resolution", "nan"],
         "must be a positive finite number, got nan"),
        (lambda tmp: ["workspace", "--out", str(tmp / "no" / "dir.png")], "cannot write"),
        (lambda tmp: ["fly"], "invalid choice: 'fly'"),
        (lambda tmp: ["design", "--steps", "0"], "--steps: must be an integer in [1, 100], got 0"),
        (lambda tmp: ["simulate", "--vx", "nan"],
         "argument --vx: must be a finite number in [-2, 2], got nan"),
        (lambda tmp: ["simulate", "--terrain", "moon"], "unknown terrain 'moon'"),
        (lambda tmp: ["simulate", "--disabled-legs", "9"], "disabled_legs must be distinct"),
        (lambda tmp: ["simulate", "--disabled-legs", "0", "1"], "leave no statically stable"),
        (lambda tmp: ["simulate", "--terrain", "incline:steep"], "bad terrain"),
        (lambda tmp: ["simulate", "--seconds", "-1"],
         "--seconds: must be a positive finite number, got -1.0"),
        (lambda tmp: ["design", "--femur", "0.1"], "expected 2 arguments"),
        (lambda tmp: ["schedule", "1", "2"], "expected 15 joint angles"),
        (lambda tmp: ["schedule"], "give either the joint angles"),
        (lambda tmp: ["schedule", *["10"] * 15], "leg 0 joint theta"),
        (lambda tmp: ["schedule", "--pose", "sitting"], "invalid choice: 'sitting'"),
        (lambda tmp: [], "required: command"),
    ],
)
def test_bad_input_is_one_line_and_status_2(tmp_path, capsys, argv, match):
    assert main(argv(tmp_path)) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err and "Traceback" not in err


def test_module_entry_point():
    run = subprocess.run([sys.executable, "-m", "pentapod_kin", "robot", "--json"],
                         capture_output=True, text=True, check=False)
    assert run.returncode == 0, run.stderr
    assert json.loads(run.stdout)["n_legs"] == 5
