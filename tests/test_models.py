"""URDF and MJCF export, checked against Pinocchio, MuJoCo, yourdfpy and check_urdf.

The references are the ``reference`` extra (``pip install '.[reference]'``) and
Debian's ``liburdfdom-tools`` (``check_urdf``). Without one, its tests skip
with the reason; under CI (``CI=true``) they fail instead, so that CI never
passes without running them.
"""

import importlib
import json
import logging
import math
import os
import re
import shutil
import subprocess
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from hypothesis.extra import numpy as hnp

import pentapod_kin as pk
from pentapod_kin import models
from pentapod_kin.servo import get_servo

from .strategies import random_angles

IN_CI = os.environ.get("CI") == "true"

#: Poses per robot in the agreement tests, and the agreement asked, metres.
N_POSES = 10_000
POSITION_TOLERANCE = 1e-12

#: Round trips of the joint map, radians.
ROUND_TRIP_TOLERANCE = 1e-15

DOCS = Path(__file__).resolve().parent.parent / "docs" / "models.md"


def _require(module):
    """Import a reference package, or skip (fail under CI) naming what is missing."""
    try:
        return importlib.import_module(module)
    except ImportError:
        reason = f"{module} is not installed (pip install '.[reference]')"
    if IN_CI:
        pytest.fail(f"CI=true, so the model reference tests must run, but {reason}")
    pytest.skip(reason)


def _hexapod():
    """A rectangular hexapod: corner hips on a 200 x 120 mm rectangle, corner legs at 45 deg."""
    hips = [[0.1, 0.06, 0], [0, 0.08, 0], [-0.1, 0.06, 0], [-0.1, -0.06, 0], [0, -0.08, 0],
            [0.1, -0.06, 0]]
    return pk.Robot(n_legs=6, hip_positions=hips, mount_angles=np.radians([45, 90, 135, 225,
                                                                             270, 315]))


def _octopod():
    """Eight legs, hips 5 mm above and below the hip plane, mounts turned 0.1 rad off radial."""
    g = np.arange(8) * np.pi / 4
    hips = np.c_[0.12 * np.cos(g), 0.12 * np.sin(g), 0.005 * (-1.0) ** np.arange(8)]
    return pk.Robot(n_legs=8, hip_positions=hips, mount_angles=g + 0.1)


ROBOTS = {"default": pk.Robot(), "hexapod": _hexapod(), "octopod": _octopod()}


@pytest.fixture(scope="module", params=list(ROBOTS))
def robot_case(request):
    robot = ROBOTS[request.param]
    return request.param, robot, random_angles(robot, np.random.default_rng(14), N_POSES)


def _pinocchio_model(robot, **kwargs):
    pin = _require("pinocchio")
    return pin, pin.buildModelFromXML(models.to_urdf(robot, **kwargs))


def _q_index(model, robot):
    """Where each exported joint's position sits in Pinocchio's q, by name."""
    return np.array([model.idx_qs[model.getJointId(n)] for n in models.joint_names(robot)])


# --- Pinocchio --------------------------------------------------------------------------------


def test_pinocchio_feet_equal_forward(robot_case):
    name, robot, angles = robot_case
    pin, model = _pinocchio_model(robot)
    data = model.createData()
    q = models.to_joint_positions(robot, angles)
    assert model.nq == 3 * robot.n_legs
    assert np.array_equal(_q_index(model, robot), np.arange(model.nq))  # leg-major
    feet = pk.forward(robot, angles)
    frames = [model.getFrameId(f"leg{i}_foot") for i in range(robot.n_legs)]
    worst = 0.0
    for k in range(N_POSES):
        pin.forwardKinematics(model, data, q[k])
        pin.updateFramePlacements(model, data)
        at = np.array([data.oMf[f].translation for f in frames])
        worst = max(worst, float(np.abs(at - feet[k]).max()))
    print(f"\nPinocchio foot frames vs pk.forward, {name} ({robot.n_legs} legs), "
          f"{N_POSES} poses: max error {worst:.2e} m")
    assert worst <= POSITION_TOLERANCE


def test_pinocchio_order_by_name_for_many_legs():
    """URDF readers may sort joints by name (leg10 before leg2): map q by name there."""
    pin, robot = _require("pinocchio"), pk.Robot(n_legs=12)
    model = pin.buildModelFromXML(models.to_urdf(robot))
    data = model.createData()
    angles = random_angles(robot, np.random.default_rng(3), 50)
    index = _q_index(model, robot)
    q = np.empty(model.nq)
    frames = [model.getFrameId(f"leg{i}_foot") for i in range(robot.n_legs)]
    for a, foot in zip(angles, pk.forward(robot, angles), strict=True):
        q[index] = models.to_joint_positions(robot, a)
        pin.framesForwardKinematics(model, data, q)
        at = np.array([data.oMf[f].translation for f in frames])
        assert np.abs(at - foot).max() <= POSITION_TOLERANCE


@pytest.mark.parametrize("servo", [None, "MG996R"])
def test_pinocchio_limits_equal_the_robots(robot_case, servo):
    _, robot, _ = robot_case
    _, model = _pinocchio_model(robot, servo=servo)
    index = _q_index(model, robot)
    limits = models.joint_limits(robot)
    assert np.array_equal(model.lowerPositionLimit[index], limits[:, 0])
    assert np.array_equal(model.upperPositionLimit[index], limits[:, 1])
    np.testing.assert_allclose(models.joint_limits(robot).reshape(robot.n_legs, 3, 2)
                               + np.array(models.REFERENCE_ANGLES)[:, None],
                               robot.joint_limits, rtol=0, atol=1e-15)
    assert np.all(model.velocityLimit == robot.servo_speed)
    effort = 0.0 if servo is None else get_servo(servo).stall_torque
    assert np.all(model.effortLimit == effort)


@pytest.mark.parametrize("servo", [None, "SG90", "MG996R", "DS3218"])
def test_pinocchio_total_mass_and_inertias(robot_case, servo):
    _, robot, _ = robot_case
    pin = _require("pinocchio")
    model = pin.buildModelFromXML(models.to_urdf(robot, servo=servo), pin.JointModelFreeFlyer())
    assert pin.computeTotalMass(model) == pytest.approx(robot.mass, rel=1e-14)
    for inertia in model.inertias[1:]:  # every body: the free flyer's and each leg link's
        assert inertia.mass > 0 and np.linalg.eigvalsh(inertia.inertia).min() > 0


def test_mass_model_puts_servos_at_the_joints_they_drive():
    robot, servo = pk.Robot(), get_servo("MG996R")
    bare, loaded = models.mass_model(robot), models.mass_model(robot, servo)
    assert list(loaded) == ["base_link"] + [f"leg{i}_{link}" for i in range(5)
                                            for link in ("coxa", "femur", "tibia")]
    for model in (bare, loaded):
        assert sum(b.mass for b in model.values()) == pytest.approx(robot.mass, rel=1e-14)
    structure = robot.mass - 15 * servo.mass
    assert loaded["leg0_tibia"].mass == pytest.approx(
        models.mass.LEG_MASS_FRACTION * structure / 5 * robot.tibia
        / (robot.coxa + robot.femur + robot.tibia), rel=1e-14)
    # the knee servo's mass pulls the femur's centre of mass towards the knee
    assert loaded["leg0_femur"].com[0] > bare["leg0_femur"].com[0] == robot.femur / 2
    for block in loaded.values():
        assert np.array_equal(block.inertia, block.inertia.T)
        assert np.linalg.eigvalsh(block.inertia).min() > 0


# --- MuJoCo -----------------------------------------------------------------------------------


def test_mujoco_sites_equal_leg_points(robot_case):
    name, robot, angles = robot_case
    mujoco = _require("mujoco")
    model = mujoco.MjModel.from_xml_string(models.to_mjcf(robot))
    data = mujoco.MjData(model)
    sites = np.array([[model.site(f"leg{i}_{s}").id for s in ("hip", "femur", "knee", "foot")]
                      for i in range(robot.n_legs)])
    hinges = [model.joint(n).qposadr[0] for n in models.joint_names(robot)]
    assert hinges == list(range(7, 7 + 3 * robot.n_legs))  # after the free joint, leg-major
    points = pk.leg_points(robot, angles)
    q = models.to_joint_positions(robot, angles)
    worst = 0.0
    for k in range(N_POSES):
        data.qpos[:7] = (0, 0, 0, 1, 0, 0, 0)  # the body fixed at the world origin
        data.qpos[7:] = q[k]
        mujoco.mj_kinematics(model, data)
        worst = max(worst, float(np.abs(data.site_xpos[sites] - points[k]).max()))
    print(f"\nMuJoCo sites vs pk.leg_points, {name} ({robot.n_legs} legs), {N_POSES} poses: "
          f"max error {worst:.2e} m")
    assert worst <= POSITION_TOLERANCE


def test_mujoco_model_limits_mass_and_stand_key(robot_case):
    _, robot, _ = robot_case
    mujoco = _require("mujoco")
    servo = get_servo("MG90S")
    model = mujoco.MjModel.from_xml_string(models.to_mjcf(robot, servo=servo))
    names = models.joint_names(robot)
    assert model.njnt == 1 + len(names) and model.jnt_type[0] == mujoco.mjtJoint.mjJNT_FREE
    np.testing.assert_array_equal(np.array([model.joint(n).range for n in names]),
                                  models.joint_limits(robot))
    assert np.all(model.jnt_actfrcrange[1:] == [-servo.stall_torque, servo.stall_torque])
    assert model.body_mass.sum() == pytest.approx(robot.mass, rel=1e-14)
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, model.key("stand").id)
    mujoco.mj_kinematics(model, data)
    feet = data.site_xpos[[model.site(f"leg{i}_foot").id for i in range(robot.n_legs)]]
    # feet at the neutral stance, each sphere resting on the floor
    np.testing.assert_allclose(feet[:, :2], robot.neutral_feet[:, :2], atol=1e-12)
    np.testing.assert_allclose(feet[:, 2], models.geometry(robot).foot_radius, atol=1e-12)
    mujoco.mj_forward(model, data)
    touching = {model.geom(g).name for c in data.contact[:data.ncon] for g in (c.geom1, c.geom2)}
    assert touching <= {"floor"} | {f"leg{i}_foot" for i in range(robot.n_legs)}  # feet only


# --- URDF readers -----------------------------------------------------------------------------


def test_yourdfpy_reads_the_urdf_without_warnings(tmp_path, caplog, robot_case):
    _, robot, angles = robot_case
    yourdfpy = _require("yourdfpy")
    path = tmp_path / "robot.urdf"
    path.write_text(models.to_urdf(robot, servo="DS3218"), encoding="utf-8")
    with caplog.at_level(logging.WARNING):
        urdf = yourdfpy.URDF.load(str(path))
        assert urdf.validate()
    assert not [r for r in caplog.records if r.levelno >= logging.WARNING], caplog.text
    assert urdf.actuated_joint_names == models.joint_names(robot)
    q = models.to_joint_positions(robot, angles[0])
    urdf.update_cfg(q)
    feet = [urdf.get_transform(f"leg{i}_foot", "base_link")[:3, 3] for i in range(robot.n_legs)]
    np.testing.assert_allclose(feet, pk.forward(robot, angles[0]), rtol=0, atol=1e-12)


def test_check_urdf_passes(tmp_path, robot_case):
    _, robot, _ = robot_case
    tool = shutil.which("check_urdf")
    if tool is None:
        reason = "check_urdf is not installed (apt-get install liburdfdom-tools)"
        if IN_CI:
            pytest.fail(f"CI=true, so check_urdf must run, but {reason}")
        pytest.skip(reason)
    path = tmp_path / "robot.urdf"
    path.write_text(models.to_urdf(robot, servo="SG90"), encoding="utf-8")
    done = subprocess.run([tool, str(path)], capture_output=True, text=True, timeout=60)
    assert done.returncode == 0, done.stdout + done.stderr
    assert "Successfully Parsed XML" in done.stdout
    assert f"root Link: base_link has {robot.n_legs} child(ren)" in done.stdout


# --- the joint map ----------------------------------------------------------------------------

_ANGLES = hnp.arrays(np.float64, st.tuples(st.integers(0, 3), st.just(5), st.just(3)),
                     elements=st.floats(-2 * math.pi, 2 * math.pi))


@given(_ANGLES)
def test_joint_map_round_trips(angles):
    robot = ROBOTS["default"]
    q = models.to_joint_positions(robot, angles)
    assert q.shape == (*angles.shape[:-2], 15) and q.dtype == np.float64
    back = models.from_joint_positions(robot, q)
    assert back.shape == angles.shape
    assert np.abs(back - angles).max(initial=0.0) <= ROUND_TRIP_TOLERANCE
    again = models.to_joint_positions(robot, back)
    assert np.abs(again - q).max(initial=0.0) <= ROUND_TRIP_TOLERANCE


def test_joint_map_is_leg_major_with_zero_straight_out():
    robot = ROBOTS["hexapod"]
    straight = np.tile(models.REFERENCE_ANGLES, (6, 1))
    assert np.array_equal(models.to_joint_positions(robot, straight), np.zeros(18))
    angles = straight.copy()
    angles[2, 1] += 0.25  # leg 2's femur
    q = models.to_joint_positions(robot, angles)
    assert np.flatnonzero(q).tolist() == [2 * 3 + 1] and q[7] == 0.25
    assert models.to_joint_positions(robot, angles.astype(np.float32)).dtype == np.float32


# --- errors -----------------------------------------------------------------------------------


@pytest.mark.parametrize("write", [models.to_urdf, models.to_mjcf])
def test_export_errors_name_what_was_received(write):
    with pytest.raises(TypeError, match="robot must be a pentapod_kin.Robot, got dict"):
        write({"n_legs": 5})
    with pytest.raises(ValueError, match="unknown servo 'MG995'; known: SG90, MG90S"):
        write(pk.Robot(), servo="MG995")
    with pytest.raises(TypeError, match="servo must be a Servo or the name of one, got float"):
        write(pk.Robot(), servo=0.055)
    with pytest.raises(ValueError, match=r"servo: 15 DS3218 servos weigh 0\.9 kg, not less "
                                         r"than robot\.mass 0\.8 kg"):
        write(pk.Robot(mass=0.8), servo="DS3218")


def test_joint_map_errors_name_what_was_received():
    robot = pk.Robot()
    with pytest.raises(ValueError, match=re.escape("q must have shape (..., 15) for a robot "
                                                   "with 5 legs, got shape (12,)")):
        models.from_joint_positions(robot, np.zeros(12))
    with pytest.raises(ValueError, match=re.escape("got shape ()")):
        models.from_joint_positions(robot, 0.5)
    with pytest.raises(TypeError, match="q must be a real array of shape"):
        models.from_joint_positions(robot, "0 0 0")
    with pytest.raises(TypeError, match="q must be real numbers"):
        models.from_joint_positions(robot, np.zeros(15, complex))
    with pytest.raises(ValueError, match="angles must have shape"):
        models.to_joint_positions(robot, np.zeros((6, 3)))
    with pytest.raises(TypeError, match="robot must be a pentapod_kin.Robot, got str"):
        models.joint_names("robot")


# --- pentapod-kin export ----------------------------------------------------------------------


@pytest.mark.parametrize("fmt", ["urdf", "mjcf"])
def test_cli_export_writes_the_model(tmp_path, capsys, fmt):
    from pentapod_kin.cli import main

    robot_file = tmp_path / "hexapod.json"
    robot_file.write_text(json.dumps(ROBOTS["hexapod"].to_dict()), encoding="utf-8")
    out = tmp_path / f"robot.{fmt}"
    assert main(["export", "--format", fmt, "--out", str(out), "--robot", str(robot_file),
                 "--servo", "MG996R"]) == 0
    write = models.to_urdf if fmt == "urdf" else models.to_mjcf
    assert out.read_text(encoding="utf-8") == write(ROBOTS["hexapod"], servo="MG996R")
    assert f"wrote {out} ({fmt.upper()}, 6 legs, 18 joints)" in capsys.readouterr().out


@pytest.mark.parametrize(("argv", "match"), [
    (["export", "--out", "x.urdf"], "the following arguments are required: --format"),
    (["export", "--format", "sdf", "--out", "x"], "invalid choice: 'sdf'"),
    (["export", "--format", "urdf"], "the following arguments are required: --out"),
    (["export", "--format", "urdf", "--out", "x", "--servo", "MG995"],
     "unknown servo 'MG995'; known: SG90, MG90S, MG996R, DS3218"),
    (["export", "--format", "mjcf", "--out", "{tmp}/no/such/dir/x.xml"], "cannot write"),
    (["export", "--format", "urdf", "--out", "x", "--robot", "{tmp}/none.json"],
     "cannot read robot file"),
])
def test_cli_export_bad_input_is_one_line_and_status_2(tmp_path, capsys, argv, match):
    from pentapod_kin.cli import main

    assert main([a.format(tmp=tmp_path) for a in argv]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("pentapod-kin: error: ") and match in err


# --- docs/models.md ---------------------------------------------------------------------------


def test_docs_snippets_run():
    """The Pinocchio and MuJoCo snippets (```python blocks; the ROS 2 one is ```py, not run)."""
    _require("pinocchio")
    _require("mujoco")
    blocks = re.findall(r"^```python\n(.*?)^```", DOCS.read_text(encoding="utf-8"), re.M | re.S)
    assert len(blocks) == 2
    namespace = {}
    for block in blocks:
        exec(compile(block, str(DOCS), "exec"), namespace)
    assert namespace["knee"].shape == (3,)
    shown = re.findall(r"^```py\n(.*?)^```", DOCS.read_text(encoding="utf-8"), re.M | re.S)
    assert len(shown) == 1 and "to_joint_positions" in shown[0]
    compile(shown[0], str(DOCS), "exec")  # the ROS 2 node: valid Python, not run
