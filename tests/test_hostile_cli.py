"""Hostile values on the command line, in robot files and at the library's entry points.

Every numeric flag of every subcommand gets NaN, infinities, zero, negative,
huge and non-numbers (``--flag value`` and ``--flag=value``); robot files get
deep nesting, other encodings, huge integers, wrong types and huge sizes. Each
must end in exit status 2 with one line on stderr naming the problem, quickly:
no traceback, no hang, no NaN result. A few child processes measure the peak
memory of the size cases.
"""

import math
import os
import subprocess
import sys

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin import limits
from pentapod_kin.cli import main
from pentapod_kin.gait import Planner, simulate
from pentapod_kin.gait.simulate import max_ticks

#: Most Python calls an in-process refusal may make: it happens before any work
#: (parsing and checks, and at most the first import of a subcommand's optional
#: extra: aiohttp's, about 65,000 calls); a 10 s walk makes about 110,000 and
#: the refused sizes (a 600 s walk, say) millions. A count of calls, not a
#: time: it is the same on every machine.
REFUSAL_CALLS = 200_000
#: Peak memory a refused size case may reach in a child process, bytes: the
#: interpreter with NumPy, numba and the package is about 180 MB.
PEAK_RSS = 400 * 2**20
TWO_PI = 2 * math.pi
CPUS = os.cpu_count() or 1

#: (argv before the flag, flag, accepted low, accepted high, integer?)
FLAGS = [
    (["simulate"], "--vx", -2.0, 2.0, False),
    (["simulate"], "--vy", -2.0, 2.0, False),
    (["simulate"], "--wz", -TWO_PI, TWO_PI, False),
    (["simulate"], "--seconds", 0.0, limits.MAX_TICKS * 0.01 + 0.01, False),
    (["simulate"], "--dt", limits.MIN_SIM_DT, limits.MAX_SIM_DT, False),
    (["simulate", "--out", "x.gif"], "--fps", limits.MIN_FPS, limits.MAX_FPS, False),
    (["simulate"], "--disabled-legs", 0, 4, True),
    (["workspace"], "--resolution", 0.0011, math.inf, False),
    (["design"], "--steps", 1, 100, True),
    (["design"], "--workers", 0, CPUS, True),
    (["design"], "--seconds", limits.MIN_DESIGN_DURATION, limits.MAX_DESIGN_DURATION, False),
    (["teleop"], "--dt", limits.MIN_TELEOP_DT, limits.MAX_TELEOP_DT, False),
    (["teleop"], "--max-speed", 0.0, 2.0, False),
    (["teleop"], "--max-turn-rate", 0.0, TWO_PI, False),
    (["teleop"], "--port", 0, 65535, True),
    (["teleop"], "--max-watchers", 0, 1000, True),
    (["teleop"], "--baud", 1, 100_000_000, True),
    (["teleop"], "--disabled-legs", 0, 4, True),
    (["schedule", "--pose", "neutral"], "--tick-us", 0.0, math.inf, False),
    (["schedule", "--pose", "neutral"], "--min-gap-us", 0.0, math.inf, False),
]

#: Texts that are never a number of any flag.
NOT_NUMBERS = ["nan", "-nan", "NaN", "inf", "-inf", "Infinity", "-Infinity", "1e400", "-1e400",
               "", " ", "abc", "1e", "0x10", "é", "1,5", "--", "9" * 5000, "-" + "9" * 5000,
               "1" + "0" * 400 + ".5"]


def _outside(low, high, integral):
    """Numbers outside ``[low, high]``, as text."""
    below = st.floats(max_value=low, exclude_max=True, allow_nan=False, allow_infinity=False)
    above = st.floats(min_value=high, exclude_min=True, allow_nan=False, allow_infinity=False)
    if integral:
        parts = [st.integers(max_value=int(low) - 1)]
        if math.isfinite(high):
            parts.append(st.integers(min_value=int(high) + 1))
        return st.one_of(*parts).map(str)
    parts = [below] + ([above] if math.isfinite(high) else [])
    return st.one_of(*parts).map(repr)


@st.composite
def hostile_argv(draw):
    before, flag, low, high, integral = draw(st.sampled_from(FLAGS))
    value = draw(st.one_of(st.sampled_from(NOT_NUMBERS), _outside(low, high, integral)))
    joined = draw(st.booleans())
    return [*before, f"{flag}={value}"] if joined else [*before, flag, value]


def counting_calls(call):
    """Return ``call()``'s result and how many Python functions it called."""
    calls = 0

    def count(frame, event, arg):
        nonlocal calls
        calls += event == "call"

    sys.setprofile(count)
    try:
        result = call()
    finally:
        sys.setprofile(None)
    return result, calls


def assert_refused(argv, capsys, match=None):
    status, calls = counting_calls(lambda: main(argv))
    out, err = capsys.readouterr()
    assert status == 2, (argv, out, err)
    assert err.count("\n") == 1 and err.startswith("pentapod-kin: error: "), err
    assert "Traceback" not in err and "nan m/s" not in out
    assert calls < REFUSAL_CALLS, (argv, calls)
    if match is not None:
        assert match in err, err
    return err


@settings(max_examples=150, deadline=None,  # capsys is read (and so reset) in every example
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(argv=hostile_argv())
def test_every_numeric_flag_refuses_hostile_values(argv, capsys):
    err = assert_refused(argv, capsys)
    flag = argv[-1].split("=")[0] if "=" in argv[-1] else argv[-2]
    assert flag in err or flag.lstrip("-").replace("-", "_") in err, err  # the flag or option


@pytest.mark.parametrize(("argv", "match"), [
    (["simulate", "--vx", "-inf"], "argument --vx: must be a finite number in [-2, 2], got -inf"),
    (["simulate", "--vx=-inf"], "argument --vx: must be a finite number in [-2, 2], got -inf"),
    (["simulate", "--vx", "1e4"], "must be a finite number in [-2, 2], got 10000.0"),
    (["simulate", "--seconds", "1e9"], "accepted: 1 to 1000000 ticks"),
    (["simulate", "--seconds", "1e-9"], "is 1e-07 ticks; accepted: 1 to"),
    (["simulate", "--dt", "1e-9"], "--dt: must be a finite number in [0.0001, 0.1]"),
    (["simulate", "--dt", "10"], "--dt: must be a finite number in [0.0001, 0.1]"),
    (["simulate", "--seconds", "600", "--out", "a.gif"], "at most 3000 are written"),
    (["simulate", "--terrain", "rough:inf"], "bad terrain 'rough:inf'"),
    (["simulate", "--terrain", "rough:-1"], "max_height must be a non-negative"),
    (["simulate", "--terrain", "incline:nan"], "bad terrain"),
    (["workspace", "--resolution", "1e-4"], "resolution must be at least 0.00112 m"),
    (["workspace", "--resolution", "0"], "--resolution: must be a positive finite number"),
    (["design", "--steps", "100000"], "--steps: must be an integer in [1, 100]"),
    (["design", "--seconds", "0"], "--seconds: must be a finite number in [1, 600]"),
    (["design", "--workers", str(CPUS + 1)], f"must be an integer in [0, {CPUS}]"),
    (["design", "--femur", "-inf", "0.1"], "--femur: must be a positive finite number"),
    (["teleop", "--dt", "1e-9"], "--dt: must be a finite number in [0.002, 0.1]"),
    (["teleop", "--dt", "1e9"], "--dt: must be a finite number in [0.002, 0.1]"),
    (["teleop", "--max-speed", "3"], "--max-speed: must be a finite number in (0, 2]"),
    (["teleop", "--allowed-host", "evil:80"], "allowed host must be a host name"),
    (["schedule", "1", "nan", *["1"] * 13], "must be a finite number, got nan"),
])
def test_hostile_values_are_refused_with_their_range(argv, match, capsys):
    assert_refused(argv, capsys, match)


def test_a_command_beyond_the_robot_walks_as_fast_as_it_can_and_says_so(capsys):
    assert main(["simulate", "--vx", "2", "--seconds", "3"]) == 0
    out = capsys.readouterr().out
    distance = float(out.split()[1])
    assert distance > 0.3 and "walked as fast as it can" in out  # never a silent 0 m walk


def test_a_long_walk_says_so_and_shows_progress(capsys):
    from pentapod_kin.cli.simulate import _progress

    assert _progress(limits.LONG_RUN_TICKS - 1, 299.99) is None
    progress = _progress(limits.LONG_RUN_TICKS, 300.0)
    assert "this takes a while" in capsys.readouterr().out
    progress(1000, limits.LONG_RUN_TICKS)
    progress(limits.LONG_RUN_TICKS, limits.LONG_RUN_TICKS)
    err = capsys.readouterr().err
    assert "simulating: 100%|#" in err and f"{limits.LONG_RUN_TICKS}/{limits.LONG_RUN_TICKS}" in err


def test_out_without_extension_says_what_it_wrote(tmp_path, capsys):
    target = tmp_path / "noext"
    assert main(["simulate", "--seconds", "0.2", "--out", str(target)]) == 0
    assert f"wrote {target}.png" in capsys.readouterr().out and (tmp_path / "noext.png").exists()


# ---------------------------------------------------------------- robot files and from_dict

def _write(tmp_path, content):
    path = tmp_path / "robot.json"
    (path.write_bytes if isinstance(content, bytes) else path.write_text)(content)
    return str(path)


@pytest.mark.parametrize(("content", "match"), [
    ("[" * 10_000 + "]" * 10_000, "nested 10000 deep"),
    ('{"mount_angles": ' + "[" * 100 + "]" * 100 + "}", "nested 101 deep"),
    (b"\xff\xfe{\x00}\x00", "not UTF-8"),
    (b'{"n_legs": 5, "name": "caf\xe9"}', "not UTF-8"),
    ('{"n_legs": ' + "9" * 400 + "}", "an integer of 400 digits"),
    ('{"n_legs": 100000}', "n_legs must be an integer in [3, 64], got 100000"),
    ('{"n_legs": 1e9}', "n_legs must be an integer, got 1000000000.0"),
    ('{"n_legs": 1e999}', "n_legs must be an integer, got inf"),
    ('{"coxa": NaN}', "coxa must be a finite number in [0.001, 1], got nan"),
    ('{"coxa": "0.05"}', "coxa must be a real number, got '0.05'"),
    ('{"mount_angles": [1, 2, "x", 4, 5]}', "mount_angles must be a real array"),
    ('{"mount_angles": [1e400, 0, 0, 0, 0]}', "mount_angles must be finite"),
    ('{"mount_angles": [' + "9" * 30 + ", 0, 0, 0, 0]}", "an integer of 30 digits"),
    ('{"joint_limits": {"a": 1}}', "joint_limits must"),
    ("[1, 2, 3]", "Robot.from_dict needs a mapping, got list"),
    ('{"legs": 5}', "unknown Robot field(s) ['legs']"),
    ("", "not valid JSON"),
    (" " * (limits.MAX_JSON_BYTES + 1), "larger than 1048576 bytes"),
])
def test_hostile_robot_files_are_refused(tmp_path, capsys, content, match):
    assert_refused(["robot", "--robot", _write(tmp_path, content)], capsys, match)


def test_a_robot_file_that_is_no_file_never_blocks(tmp_path, capsys):
    fifo = tmp_path / "fifo"
    os.mkfifo(fifo)  # reading it would wait for a writer forever
    assert_refused(["robot", "--robot", str(fifo)], capsys, "not a regular file")
    assert_refused(["robot", "--robot", "/dev/zero"], capsys, "not a regular file")
    assert_refused(["robot", "--robot", str(tmp_path)], capsys, "cannot read robot file")


@pytest.mark.parametrize(("content", "match"), [
    ("[" * 5000, "nested 5000 deep"),
    (b"\xff\xfe", "not UTF-8"),
    ('{"robot": {"n_legs": ' + "9" * 500 + "}}", "an integer of 500 digits"),
    ('{"robot": {"coxa": 1e300}}', "coxa must be a finite number in [0.001, 1]"),
    ('{"offsets": NaN}', None),
    ("[]", None),
])
def test_hostile_servo_map_files_are_refused(tmp_path, capsys, content, match):
    argv = ["firmware", "--out", str(tmp_path / "fw"), "--servo-map", _write(tmp_path, content)]
    assert_refused(argv, capsys, match)
    assert not (tmp_path / "fw").exists()


_HOSTILE_VALUES = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 0, 0.0, -1, -1e-300, 1e300, 10**400,
                     -(10**400), True, None, "", "5", b"5", [], {}, [[[]]], 1j]),
    st.integers(), st.floats(), st.text(max_size=5),
    st.lists(st.floats(), max_size=6), st.lists(st.lists(st.integers(), max_size=4), max_size=6),
    st.lists(st.lists(st.lists(st.floats(), max_size=3), max_size=3), max_size=3),
)
_FIELDS = ["n_legs", "body_radius", "coxa", "femur", "tibia", "mount_angles", "hip_positions",
           "joint_limits", "servo_speed", "mass", "stand_height", "neutral_feet"]


@settings(max_examples=150, deadline=None)
@given(data=st.dictionaries(st.one_of(st.sampled_from(_FIELDS), st.text(max_size=3)),
                            _HOSTILE_VALUES, max_size=3))
def test_robot_from_dict_only_works_or_raises_value_error(data):
    def build():
        try:
            return pk.Robot.from_dict(data)
        except ValueError as exc:
            return exc

    robot, calls = counting_calls(build)
    if isinstance(robot, ValueError):
        assert "\n" not in str(robot) and len(str(robot)) < 400
    else:
        assert 3 <= robot.n_legs <= limits.MAX_LEGS and np.isfinite(robot.neutral_feet).all()
    assert calls < REFUSAL_CALLS, calls


def test_from_dict_with_deep_or_odd_keys():
    deep = []
    for _ in range(5000):
        deep = [deep]
    for data in [{"mount_angles": deep}, {1: 2}, {(1, 2): 3, "coxa": 1}, {None: 1}]:
        with pytest.raises(ValueError):
            pk.Robot.from_dict(data)


# ---------------------------------------------------------------- library entry points

def test_simulate_refuses_too_many_ticks_before_allocating():
    huge = np.broadcast_to(np.zeros(3), (10**9, 3))  # no memory behind it
    with pytest.raises(ValueError, match=r"at most 1000000 ticks .* got 1000000000"):
        simulate(pk.Robot(), huge)
    many_legs = pk.Robot(n_legs=64, body_radius=0.6)
    assert max_ticks(64) < limits.MAX_TICKS and max_ticks(5) == limits.MAX_TICKS
    with pytest.raises(ValueError, match="at most"):
        simulate(many_legs, np.broadcast_to(np.zeros(3), (max_ticks(64) + 1, 3)))


def test_simulate_reports_progress():
    calls = []
    simulate(pk.Robot(), np.zeros((2500, 3)), progress=lambda done, total: calls.append(done))
    assert calls == [1000, 2000, 2500]


@pytest.mark.parametrize("dt", [0.0, -1.0, math.nan, math.inf, True, "0.01", None])
def test_planner_refuses_a_bad_dt(dt):
    with pytest.raises(ValueError, match="dt must be"):
        Planner(pk.Robot(), dt)


def test_design_refuses_huge_sweeps_and_bogus_durations():
    from pentapod_kin import design

    with pytest.raises(ValueError, match=r"at most 10000 designs, got 1000 x 1000 = 1000000"):
        design.sweep(axes={"femur": np.linspace(0.05, 0.1, 1000),
                           "tibia": np.linspace(0.1, 0.2, 1000)})
    for duration in (0.0, 0.1, 1e9, math.nan):
        with pytest.raises(ValueError, match="duration must be"):
            design.design_metrics(pk.Robot(), duration=duration)
    with pytest.raises(ValueError, match="ticks"):
        design.walk(pk.Robot(), 0.0, 0.1, duration=1e9)


def test_terrain_and_animation_limits():
    from pentapod_kin import terrain

    for options in ({"max_height": math.inf}, {"max_height": -0.01}, {"cell": 0.0},
                    {"extent": 1e6}, {"fill": 2.0}, {"seed": -1}):
        with pytest.raises(ValueError):
            terrain.random_blocks(**options)


# ---------------------------------------------------------------- peak memory of the size cases

SIZE_CASES = [
    ["workspace", "--resolution", "1e-4"],
    ["design", "--steps", "100000"],
    ["simulate", "--seconds", "1e5", "--dt", "1e-4"],
    ["robot", "--robot", "{huge}"],
]


#: The child runs the CLI and prints its peak memory, VmHWM: of its own address
#: space only (a forked child's ru_maxrss counts the parent it was forked from).
_CHILD = """
import sys
from pentapod_kin.cli import main
status = main(sys.argv[1:])
peak = [line for line in open("/proc/self/status") if line.startswith("VmHWM:")]
print(int(peak[0].split()[1]) * 1024)
sys.exit(status)
"""


def _peak_rss(argvs):
    """Run the CLI in one child per argv, side by side; (status, stderr, peak RSS bytes) each."""
    children = [subprocess.Popen([sys.executable, "-c", _CHILD, *argv], stdout=subprocess.PIPE,
                                 stderr=subprocess.PIPE, text=True) for argv in argvs]
    results = []
    try:
        for child in children:
            out, err = child.communicate(timeout=60)  # a hang fails
            results.append((child.returncode, err, int(out)))
    finally:
        for child in children:
            child.kill()
    return results


def test_size_cases_stay_small_in_a_child_process(tmp_path):
    huge = tmp_path / "huge.json"
    huge.write_text('{"coxa": 0.05, "pad": "' + "x" * (8 * 2**20) + '"}')
    argvs = [[a.format(huge=huge) for a in argv] for argv in SIZE_CASES]
    results = _peak_rss(argvs)
    for argv, (status, err, _) in zip(argvs, results, strict=True):
        assert status == 2 and err.count("\n") == 1 and "Traceback" not in err, (argv, err)
    assert max(peak for _, _, peak in results) < PEAK_RSS, results
