"""The command line's posing: simulate --pose=DZ,ROLL,PITCH and workspace --pose-envelope."""

import pytest

from pentapod_kin.cli import main


def test_simulate_walks_lowered_and_pitched(capsys):
    assert main(["simulate", "--vx", "0.1", "--seconds", "5", "--pose=-0.03,0,10"]) == 0
    printed = capsys.readouterr().out
    assert float(printed.split()[1]) >= 0.3
    assert "pose reached: dz -30.0 mm, roll 0.0 deg, pitch 10.0 deg" in printed


def test_workspace_draws_the_pose_envelope(tmp_path, capsys):
    out = tmp_path / "envelope.png"
    assert main(["workspace", "--pose-envelope", "--out", str(out)]) == 0
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert f"wrote {out}" in capsys.readouterr().out


@pytest.mark.parametrize(("argv", "match"), [
    (["simulate", "--pose=-0.03,0"], "give DZ,ROLL,PITCH"),
    (["simulate", "--pose=0,nan,0"], "finite"),
    (["simulate", "--pose=0,100,0"], "pi/2"),
    (["simulate", "--pose=0,0,5", "--disabled-legs", "2"], "disabled"),
])
def test_bad_poses_are_one_line_and_status_2(capsys, argv, match):
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and match in err and "Traceback" not in err
