"""The gait in MuJoCo (``pentapod_kin.physics``): servo model, scene, loops, qualification.

Needs the ``physics`` extra (``pip install '.[physics]'``). Without MuJoCo
these tests skip with the reason; under CI (``CI=true``) they fail instead.
Short maneuvers keep the module to about a minute; ``bench/qualify_physics.py``
runs every case at full length.
"""

import importlib
import json
import math
import os
import re

import numpy as np
import pytest

import pentapod_kin as pk
from pentapod_kin import terrain
from pentapod_kin.gait import Planner, simulate
from pentapod_kin.physics import rated_step_time, servo_model

IN_CI = os.environ.get("CI") == "true"

#: Seconds of each short qualification maneuver.
SHORT = 3.0


@pytest.fixture(scope="module")
def mujoco():
    try:
        return importlib.import_module("mujoco")
    except ImportError:
        reason = "mujoco is not installed (pip install '.[physics]')"
    if IN_CI:
        pytest.fail(f"CI=true, so the physics tests must run, but {reason}")
    pytest.skip(reason)


@pytest.fixture(scope="module")
def physics(mujoco):
    return importlib.import_module("pentapod_kin.physics")


def _step(mujoco, model, step, seconds=0.3, load=0.0):
    """One hinge driven by the servo model from 0 to ``step``: times and angles."""
    i = load + 1e-9
    xml = f"""<mujoco><option timestep="0.0005" gravity="0 0 0"/><worldbody><body>
      <joint name="j" type="hinge" axis="0 0 1" damping="{model.damping!r}"
             armature="{model.armature!r}"/>
      <inertial pos="0 0 0" mass="0.01" diaginertia="{i!r} {i!r} {i!r}"/>
      </body></worldbody><actuator><position joint="j" kp="{model.kp!r}" kv="{model.kv!r}"
      forcerange="{-model.stall!r} {model.stall!r}"/></actuator></mujoco>"""
    m = mujoco.MjModel.from_xml_string(xml)
    d = mujoco.MjData(m)
    d.ctrl[0] = step
    q = np.empty(round(seconds / m.opt.timestep))
    for i in range(q.size):
        mujoco.mj_step(m, d)
        q[i] = d.qpos[0]
    return (np.arange(q.size) + 1) * m.opt.timestep, q


def _settling_time(t, q, step, band=0.02):
    outside = np.flatnonzero(np.abs(q - step) > band * step)
    return t[outside[-1] + 1]


@pytest.mark.parametrize("name", ["DS3218", "MG996R", "SG90"])
def test_a_20_degree_step_settles_within_1_3_rated_times_without_overshoot(mujoco, name):
    model = servo_model(name)
    step = math.radians(20.0)
    t, q = _step(mujoco, model, step)
    ratio = _settling_time(t, q, step) / rated_step_time(model, step)
    print(f"{name}: settles in {ratio:.2f} rated times, overshoot {(q.max() / step - 1):.2%}")
    assert ratio <= 1.3
    assert q.max() <= step * 1.01


def test_the_servo_model_never_beats_its_rated_speed(mujoco):
    model = servo_model("DS3218")
    t, q = _step(mujoco, model, math.radians(90.0))
    assert np.diff(q).max() / (t[1] - t[0]) <= model.speed * (1 + 1e-6)
    # flat out at rated speed the model gives no torque; stalled it gives the stall torque
    assert model.torque(10.0, 0.0, model.speed) == pytest.approx(0.0, abs=1e-12)
    assert model.torque(10.0, 0.0, 0.0) == pytest.approx(model.stall)


def test_armature_slows_a_loaded_step_a_little(mujoco):
    """Sensitivity to the reflected rotor inertia (docs/physics.md): doubling it costs ~10%."""
    step, load = math.radians(20.0), 0.002
    times = [_settling_time(*_step(mujoco, servo_model("DS3218", motor_time=tm), step, load=load),
                            step) for tm in (0.002, 0.004, 0.008)]
    print("settling with motor time 2, 4, 8 ms:", [f"{x * 1e3:.0f} ms" for x in times])
    assert times[0] < times[1] < times[2] < 1.5 * times[0]


def test_bad_servo_options_raise():
    with pytest.raises(ValueError, match="band"):
        servo_model("DS3218", band=0.0)
    with pytest.raises(ValueError, match="unknown servo"):
        servo_model("XYZ")


def test_the_scene_is_the_export_plus_servos_and_pinned_contacts(physics, mujoco):
    robot = pk.Robot()
    scene = physics.build_scene(robot, "DS3218", friction=0.5)
    m, model = scene.model, servo_model("DS3218")
    export = mujoco.MjModel.from_xml_string(pk.models.to_mjcf(robot, servo="DS3218"))
    np.testing.assert_array_equal(m.body_mass, export.body_mass)
    np.testing.assert_array_equal(m.body_inertia, export.body_inertia)
    assert m.opt.cone == mujoco.mjtCone.mjCONE_ELLIPTIC and m.opt.impratio == 10
    assert m.nu == 3 * robot.n_legs
    np.testing.assert_allclose(m.actuator_gainprm[:, 0], model.kp)
    np.testing.assert_allclose(m.actuator_forcerange, [[-model.stall, model.stall]] * m.nu)
    np.testing.assert_allclose(m.dof_damping[6:], model.damping)
    np.testing.assert_allclose(m.dof_armature[6:], model.armature)
    np.testing.assert_allclose(m.geom_friction[:, 0], 0.5)


def test_terrain_becomes_planes_and_boxes(physics, mujoco):
    robot = pk.Robot()
    blocks = terrain.random_blocks(max_height=0.02, extent=0.5, seed=3)
    scene = physics.build_scene(robot, terrain=blocks)
    raised = int((blocks.heights > blocks.heights.min() + 1e-4).sum())
    assert len(scene.ground_geoms) == raised + 1
    slope = physics.build_scene(robot, terrain=terrain.incline(0.1, math.pi / 2))
    floor = mujoco.mj_name2id(slope.model, mujoco.mjtObj.mjOBJ_GEOM, "floor")
    mujoco.mj_forward(slope.model, slope.data)
    normal = slope.data.geom_xmat[floor].reshape(3, 3)[:, 2]
    np.testing.assert_allclose(normal, np.array([0.0, -0.1, 1.0]) / math.hypot(0.1, 1.0),
                               atol=1e-12)
    with pytest.raises(ValueError, match="terrain"):
        physics.build_scene(robot, terrain=lambda x, y: x * 0)
    with pytest.raises(ValueError, match="friction"):
        physics.build_scene(robot, friction=0.0)


def test_open_loop_replays_the_plan_within_the_servos_rated_speed(physics):
    """The default robot plans at 90% of its DS3218's rated speed: no tick asks for more."""
    robot = pk.Robot()
    traj = simulate(robot, np.tile([0.1, 0.0, 0.0], (200, 1)))
    run = physics.open_loop(robot, traj)
    s = run.summary()
    assert run.body.shape == traj.body.shape and run.commanded.shape == traj.angles.shape
    assert abs(s["achieved_distance_m"] / s["planned_distance_m"] - 1) < 0.1
    assert s["max_roll_pitch_deg"] < 5
    assert s["overspeed_tick_share"] == 0.0
    # the former default, 0.15 s per 60 deg, is faster than the DS3218's rated 0.16 s
    fast = robot.replace(servo_speed=math.pi / 3 / 0.15)
    run = physics.open_loop(fast, simulate(fast, np.tile([0.1, 0.0, 0.0], (200, 1))))
    assert run.summary()["overspeed_tick_share"] > 0.3


def test_reanchor_moves_the_plan_rigidly_and_keeps_the_walk():
    a, b = Planner(pk.Robot(), 0.01), Planner(pk.Robot(), 0.01)
    for _ in range(30):
        a.step((0.1, 0.0, 0.0))
        b.step((0.1, 0.0, 0.0))
    b.reanchor(1.0, 2.0, 0.5)
    for _ in range(30):
        sa, sb = a.step((0.1, 0.0, 0.0)), b.step((0.1, 0.0, 0.0))
    np.testing.assert_allclose(sb.angles, sa.angles, atol=1e-9)
    assert sb.body[5] == pytest.approx(sa.body[5] + 0.5)
    with pytest.raises(ValueError, match="yaw"):
        b.reanchor(0.0, 0.0, math.nan)


def _check(run, name):
    s = run.summary()
    print(f"{name}: " + json.dumps({k: (round(v, 4) if isinstance(v, float) else v)
                                    for k, v in s.items()}))
    return s, run.failures()


@pytest.mark.parametrize("name", ["heading-000", "heading-090", "heading-210", "turn-left-90",
                                  "turn-right-90", "incline-10pct", "watchdog-stop"])
def test_the_default_robot_qualifies_in_physics(physics, name):
    from pentapod_kin.physics.qualification import CASES, run_case

    case = CASES[name]
    run = run_case(case, seconds=None if name.startswith("turn") else SHORT)
    s, failures = _check(run, name)
    assert failures == []
    assert s["overspeed_tick_share"] == 0.0
    if name.startswith("heading"):
        assert abs(s["achieved_distance_m"] / s["planned_distance_m"] - 1) <= 0.1
        assert abs(s["heading_error_deg"]) <= 5
        # 100 mm/s less the start-up (about a second at half speed: the first steps with
        # joints at 90% of a DS3218's rated speed and the body's acceleration limited);
        # bench/qualify_physics.py walks 10 s: 0.862-0.996 m planned, 0.854-0.994 m achieved
        assert s["planned_distance_m"] / SHORT >= 0.07
    if name.startswith("turn"):
        assert abs(s["achieved_turn_deg"] - s["planned_turn_deg"]) <= 5
        assert abs(s["achieved_turn_deg"]) >= 90
        assert s["achieved_distance_m"] < 0.05 * 2 * robot_radius()
    if name == "watchdog-stop":
        tail = run.body[-50:, :2]
        assert np.hypot(*(tail[-1] - tail[0])) < 1e-3  # stopped, standing


def test_the_full_incline_maneuver_qualifies(physics):
    """Up, across and down the 10% slope and turning, 10 s: the body's acceleration limited."""
    from pentapod_kin.physics.qualification import run_case

    _, failures = _check(run_case("incline-10pct"), "incline-10pct, 10 s")
    assert failures == []


def test_the_qualification_limits_the_bodys_acceleration(physics):
    """The body speeds up at most at the limit, and the incline qualifies at three frictions.

    Without the limit the incline's largest stance slip went over 10 mm
    (a start in one tick) until swings came down fast to the touchdown
    height; now the limit narrows the spread (docs/physics.md).
    """
    from pentapod_kin.physics.qualification import CASES, MAX_ACCELERATION, run_case

    case = CASES["incline-10pct"]
    run = run_case(case)
    speed = np.hypot(*np.diff(run.planned_body[:, :2], axis=0).T) / run.dt
    assert np.diff(speed).max() <= MAX_ACCELERATION * run.dt + 1e-9
    # one run's largest slip moves by a millimetre or two with the friction, so three
    # (bench/physics_spread.py runs more)
    for friction in (0.88, 0.9, 0.92):
        assert run_case(case, friction=friction).failures() == []


def robot_radius():
    return pk.Robot().body_radius


def test_blocks_up_to_20mm_qualify_for_the_first_seconds(physics):
    """The maneuver squeezed into 2.8-3.2 s at friction 0.88-0.92: 15 runs.

    One run's largest slip moves by a few millimetres with any such change
    (bench/physics_spread.py), so the test asks the spread: 13 of the 15 pass
    every check here, and 12 must (as many as before the ball feet's
    footholds: a run on the limit may go either way on another machine), none
    falls.
    """
    from pentapod_kin.physics.qualification import run_case

    runs = [run_case("blocks-20mm", seconds=seconds, friction=friction)
            for seconds in (2.8, 2.9, 3.0, 3.1, 3.2) for friction in (0.88, 0.9, 0.92)]
    failures = [run.failures() for run in runs]
    print("blocks-20mm, 3 s:", failures)
    assert sum(f == [] for f in failures) >= 12
    assert not any(run.fell.any() for run in runs)


@pytest.fixture(scope="module")
def blocks_and_flat(physics):
    """The full 22 s blocks maneuver, on the blocks and on flat ground."""
    import dataclasses

    from pentapod_kin.physics.qualification import CASES, run_case

    case = CASES["blocks-20mm"]
    return run_case(case), run_case(dataclasses.replace(case, terrain=None))


def test_the_full_blocks_maneuver_qualifies(blocks_and_flat):
    """Ball-foot footholds, mended touchdowns, the IMU's tilt and the touchdown height."""
    _, failures = _check(blocks_and_flat[0], "blocks-20mm")
    assert failures == []


def test_the_blocks_maneuver_keeps_the_time_rule(blocks_and_flat):
    """Within 25% of the flat ground's time: the body's path and turn in the same 22 s."""
    blocks, flat = (run.progress(robot_radius()) for run in blocks_and_flat)
    print(f"blocks time against flat ground: {flat / blocks:.2f}")
    assert flat <= 1.25 * blocks


def test_the_blocks_maneuver_qualifies_on_flat_ground(blocks_and_flat):
    """The 22 s maneuver at 0.15 m/s and 0.6 rad/s without the blocks."""
    _, failures = _check(blocks_and_flat[1], "blocks-20mm maneuver, flat ground")
    assert failures == []


def test_ball_feet_that_roll_slip_less(physics):
    """The simulated 13.5 mm feet: rolled with their shanks, against held still (point feet)."""
    from pentapod_kin.physics.qualification import CASES, physical_params

    commands = CASES["heading-000"].commands(SHORT)
    runs = {radius: physics.closed_loop(pk.Robot(), commands,
                                        params=physical_params().replace(foot_radius=radius))
            for radius in (None, 0.0)}
    rolled, held = (runs[r].summary() for r in (None, 0.0))
    print(f"slip max / median: rolled {rolled['slip_max_mm']:.1f} / {rolled['slip_median_mm']:.2f}"
          f" mm, held {held['slip_max_mm']:.1f} / {held['slip_median_mm']:.2f} mm")
    assert rolled["slip_median_mm"] < 0.7 * held["slip_median_mm"]
    assert rolled["slip_max_mm"] < held["slip_max_mm"]


@pytest.mark.parametrize("leg", range(5))
def test_the_crawl_qualifies(physics, leg):
    """Each single disabled leg crawls 8 s and turns 4 s (full length: about 2 s each)."""
    from pentapod_kin.physics.qualification import run_case

    s, failures = _check(run_case(f"crawl-leg{leg}"), f"crawl-leg{leg}")
    assert failures == []
    assert s["overspeed_tick_share"] == 0.0
    # bench/qualify_physics.py: 0.33-0.50 m planned in the 8 s (the walk's 1 m/s^2 and
    # the planner's sway would cover more, and slip over the 3 mm median)
    assert s["planned_distance_m"] >= 0.2


def test_the_crawls_centre_of_mass_is_mujocos(physics, mujoco):
    """The planner's crawl takes its margin about the mass model's centre of mass."""
    from pentapod_kin.gait import crawl_robot
    from pentapod_kin.gait.centre_of_mass import MassPoints

    robot = crawl_robot(pk.Robot(), (0,))
    angles = Planner(robot, 0.01, disabled_legs=(0,)).state.angles
    scene = physics.build_scene(robot, "DS3218")
    scene.data.qpos[scene.joint_qpos] = pk.models.to_joint_positions(robot, angles)
    scene.data.qpos[:7] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    mujoco.mj_forward(scene.model, scene.data)
    com = MassPoints(robot).com_body(angles)
    np.testing.assert_allclose(com, scene.data.subtree_com[1], atol=1e-12)
    assert np.hypot(*com[:2]) == pytest.approx(0.011, abs=5e-4)  # towards the tucked leg
    for bad, message in ((angles[:4], r"5 x 3 finite joint angles, got shape \(4, 3\)"),
                         (np.full((5, 3), np.nan), "5 x 3 finite"), ("ab", "real numbers")):
        with pytest.raises(ValueError, match=message):
            MassPoints(robot).com_body(bad)


def test_closed_loop_gives_the_tilt_to_crawls_only(physics):
    from pentapod_kin.gait import crawl_robot
    from pentapod_kin.physics.qualification import physical_params

    commands = np.tile([0.1, 0.0, 0.0], (100, 1))
    for legs, robot in (((), pk.Robot()), ((0,), crawl_robot(pk.Robot(), (0,)))):
        runs = [physics.closed_loop(robot, commands, tilt=tilt, disabled_legs=legs,
                                    params=physical_params(legs)).commanded
                for tilt in (None, bool(legs), not legs)]
        assert (runs[0] == runs[1]).all() and not (runs[0] == runs[2]).all()
    with pytest.raises(TypeError, match="tilt must be a bool or None, got 'yes'"):
        physics.closed_loop(pk.Robot(), commands, tilt="yes")


def test_compliance_holds_the_planned_angles_under_load(physics):
    """Standing, the loaded servos sit short of their targets unless it is fed forward."""
    standing = Planner(pk.Robot(), 0.01).state.angles
    sag = physics.Compliance(pk.Robot(), servo_model("DS3218"))
    three = np.array([True, True, False, True, False])
    offsets = sag.offsets(standing, three)
    assert (offsets[~three] == 0.0).all() and (offsets[three, 1] > 0.0).all()
    assert (sag.offsets(standing, np.eye(5, dtype=bool)[0]) == 0.0).all()  # no static share
    # at a joint limit the offset stops there
    at_limit = standing.copy()
    at_limit[:, 1] = pk.Robot().joint_limits[:, 1, 1]
    assert (at_limit + sag.offsets(at_limit, three) <= pk.Robot().joint_limits[..., 1]).all()
    commands = np.zeros((50, 3))
    errors = [np.abs(physics.closed_loop(pk.Robot(), commands, compliance=on).angles[-1]
                     - standing).max() for on in (False, True)]
    assert errors[1] < 0.3 * errors[0]
    with pytest.raises(TypeError, match="compliance must be a bool, got 1"):
        physics.closed_loop(pk.Robot(), commands, compliance=1)


def test_a_too_weak_servo_fails_the_checks(physics):
    from pentapod_kin.physics.qualification import run_case

    run = run_case("heading-000", "SG90", seconds=SHORT)
    s, failures = _check(run, "SG90 heading-000")
    assert failures, "an SG90-class servo must not qualify"
    assert any(f.startswith(("fell", "stall", "stance_tracking", "max_roll")) for f in failures)


JSON_KEYS = {"planned_distance_m", "achieved_distance_m", "planned_turn_deg", "achieved_turn_deg",
             "heading_error_deg", "lateral_drift_m", "max_roll_pitch_deg", "fell", "slip_max_mm",
             "slip_median_mm", "stance_tracking_error_deg", "stall_time_stance_s",
             "overspeed_tick_share"}


def test_cli_json_prints_one_object_with_the_keys(physics, capsys):
    from pentapod_kin.cli import main

    assert main(["physics", "--vx", "0.1", "--seconds", "1", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert JSON_KEYS <= set(out)
    assert out["fell"] is False and 0 <= out["overspeed_tick_share"] <= 1
    assert 0.05 < out["planned_distance_m"] < 0.11


@pytest.mark.parametrize("argv", [["--servo", "XYZ"], ["--seconds", "-1"], ["--friction", "0"],
                                  ["--out", "run.png"], ["--out", "run.webm"],
                                  ["--disabled-legs", "9"]])
def test_cli_bad_input_is_one_line_and_status_2(physics, capsys, argv):
    from pentapod_kin.cli import main

    assert main(["physics", "--seconds", "0.2", *argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pentapod-kin: error:")


@pytest.mark.parametrize(("name", "magic"), [("run.gif", (0, b"GIF8")), ("run.mp4", (4, b"ftyp"))])
def test_cli_renders_an_animation_by_its_suffix(physics, tmp_path, name, magic):
    import subprocess
    import sys

    # this checkout's package, whatever is installed
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = {**os.environ, "MUJOCO_GL": "osmesa",
           "PYTHONPATH": os.pathsep.join([root, os.environ.get("PYTHONPATH", "")])}
    run = subprocess.run([sys.executable, "-m", "pentapod_kin", "physics", "--seconds", "0.5",
                          "--out", name], cwd=tmp_path, env=env, capture_output=True,
                         text=True, timeout=120, check=False)
    assert run.returncode == 0, run.stderr[-2000:]
    out = tmp_path / name
    at, head = magic
    assert out.read_bytes()[at:at + 4] == head and out.stat().st_size > 10_000
    assert "rendering: 100%|#" in run.stderr
    frames = int(re.search(rf"wrote {name} \((\d+) frames", run.stdout).group(1))
    assert frames == 8  # 0.5 s at 15 frames a second, the start included
    if name.endswith(".mp4"):
        # read back by ffmpeg: every frame, at the renderer's 480 x 360, 15 fps
        import imageio_ffmpeg

        assert imageio_ffmpeg.count_frames_and_secs(str(out))[0] == frames
        reader = imageio_ffmpeg.read_frames(str(out))
        meta, first = next(reader), next(reader)
        reader.close()
        assert tuple(meta["size"]) == (480, 360) and meta["fps"] == pytest.approx(15)
        assert len(first) == 480 * 360 * 3



def test_render_animation_checks_suffix_and_size_before_rendering(physics, tmp_path):
    robot = pk.Robot()
    run = physics.closed_loop(robot, np.tile([0.1, 0.0, 0.0], (5, 1)))
    with pytest.raises(ValueError, match=r"even, got 161 x 120"):
        physics.render_animation(run, robot, str(tmp_path / "run.mp4"), width=161, height=120)
    with pytest.raises(ValueError, match=r"\.gif or \.mp4, got '.*run\.avi'"):
        physics.render_animation(run, robot, str(tmp_path / "run.avi"))
    with pytest.raises(ValueError, match="fps"):
        physics.render_animation(run, robot, str(tmp_path / "run.MP4"), fps=0.0)
    assert not list(tmp_path.iterdir())
