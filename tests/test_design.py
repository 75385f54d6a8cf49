import io
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import pentapod_kin as pk
from pentapod_kin import design

from .strategies import random_angles

#: Central-difference step of the finite-difference Jacobian, radians, and the
#: agreement expected (truncation ~ h**2 * 0.25 m, rounding ~ 1e-16 * 0.25 m / h).
FD_STEP = 1e-6
JACOBIAN_TOLERANCE = 1e-8

#: Relative agreement of torque power with foot-force power over a small motion.
VIRTUAL_WORK_TOLERANCE = 1e-7

#: Force and moment balance, newtons and newton-metres.
STATICS_TOLERANCE = 1e-9

#: Workspace area against a dense 2-D grid count, relative.
AREA_TOLERANCE = 0.01

#: The design metrics' speed against an independent measurement, relative.
SPEED_TOLERANCE = 0.10

ROBOT = pk.Robot()
WEIGHT = ROBOT.mass * design.GRAVITY

#: A short sweep: two designs per axis, one heading, one second of walking.
QUICK = {"headings": [0.0], "duration": 1.0}


def finite_difference_jacobian(robot, angles):
    jac = np.empty((*angles.shape, 3))
    for joint in range(3):
        step = np.zeros(3)
        step[joint] = FD_STEP
        jac[..., joint] = (pk.forward(robot, angles + step)
                           - pk.forward(robot, angles - step)) / (2 * FD_STEP)
    return jac


def test_jacobian_matches_finite_differences():
    rng = np.random.default_rng(10)
    angles = random_angles(ROBOT, rng, 500)
    np.testing.assert_allclose(design.leg_jacobian(ROBOT, angles),
                               finite_difference_jacobian(ROBOT, angles),
                               rtol=0, atol=JACOBIAN_TOLERANCE)


def test_jacobian_matches_finite_differences_for_any_layout():
    rng = np.random.default_rng(11)
    hexapod = pk.Robot(n_legs=6, hip_positions=rng.uniform(-0.1, 0.1, (6, 3)),
                       mount_angles=rng.uniform(-math.pi, math.pi, 6), stand_height=0.1)
    angles = random_angles(hexapod, rng, 200)
    np.testing.assert_allclose(design.leg_jacobian(hexapod, angles),
                               finite_difference_jacobian(hexapod, angles),
                               rtol=0, atol=JACOBIAN_TOLERANCE)


@settings(max_examples=20, deadline=None)
@given(st.integers(0, 2**32 - 1), st.integers(1, 3), st.integers(1, 3))
def test_jacobian_batch_equals_single(seed, m, k):
    rng = np.random.default_rng(seed)
    angles = random_angles(ROBOT, rng, m * k).reshape(m, k, ROBOT.n_legs, 3)
    batch = design.leg_jacobian(ROBOT, angles)
    assert batch.shape == (m, k, ROBOT.n_legs, 3, 3)
    for i in range(m):
        for j in range(k):
            np.testing.assert_array_equal(batch[i, j], design.leg_jacobian(ROBOT, angles[i, j]))


def test_jacobian_float32_out_and_strided_input():
    rng = np.random.default_rng(12)
    angles = random_angles(ROBOT, rng, 8)
    expected = design.leg_jacobian(ROBOT, angles)
    single = design.leg_jacobian(ROBOT, angles.astype(np.float32))
    assert single.dtype == np.float32
    np.testing.assert_allclose(single, expected, atol=1e-5)
    out = np.empty_like(expected)
    assert design.leg_jacobian(ROBOT, angles, out=out) is out
    np.testing.assert_array_equal(out, expected)
    wide = np.repeat(angles, 2, axis=0)[::2]
    np.testing.assert_array_equal(design.leg_jacobian(ROBOT, wide), expected)


def test_jacobian_rejects_bad_input():
    with pytest.raises(ValueError, match=r"shape \(\.\.\., 5, 3\).*got shape \(4, 3\)"):
        design.leg_jacobian(ROBOT, np.zeros((4, 3)))
    with pytest.raises(ValueError, match=r"out must have shape \(5, 3, 3\)"):
        design.leg_jacobian(ROBOT, np.zeros((5, 3)), out=np.empty((5, 3)))
    with pytest.raises(TypeError, match="robot must be a pentapod_kin.Robot"):
        design.leg_jacobian(None, np.zeros((5, 3)))


def test_torques_do_the_virtual_work_of_the_forces():
    rng = np.random.default_rng(20)
    angles = random_angles(ROBOT, rng, 300)
    forces = rng.normal(scale=5.0, size=angles.shape)
    torques = design.joint_torques(ROBOT, angles, forces)
    dq = rng.normal(scale=FD_STEP, size=angles.shape)
    dfoot = (pk.forward(ROBOT, angles + dq) - pk.forward(ROBOT, angles - dq)) / 2
    torque_work = np.sum(torques * dq, axis=-1)
    force_work = np.sum(forces * dfoot, axis=-1)
    scale = np.linalg.norm(forces, axis=-1) * np.linalg.norm(dfoot, axis=-1)
    assert np.all(np.abs(torque_work - force_work) <= VIRTUAL_WORK_TOLERANCE * scale)


def test_femur_torque_is_weight_times_lever_arm():
    # standing on all feet: each carries W/5 and the femur servo holds it at the
    # horizontal distance from the femur joint to the foot
    angles, ok = pk.inverse(ROBOT, ROBOT.neutral_feet)
    assert ok.all()
    torques = design.stance_torques(ROBOT, angles, np.ones(5, bool))
    lever = np.hypot(*(ROBOT.neutral_feet - ROBOT.hip_positions)[:, :2].T) - ROBOT.coxa
    np.testing.assert_allclose(torques[:, 1], WEIGHT / 5 * lever, rtol=1e-12)
    np.testing.assert_allclose(torques[:, 0], 0.0, atol=1e-12)


def random_stance(rng, m, min_feet=3):
    feet = np.repeat(ROBOT.neutral_feet[None], m, axis=0)
    feet[..., :2] += rng.uniform(-0.05, 0.05, size=(m, ROBOT.n_legs, 2))
    contact = rng.uniform(size=(m, ROBOT.n_legs)) < 0.7
    few = contact.sum(axis=1) < min_feet
    contact[few] = True
    return feet, contact


def test_forces_sum_to_the_weight_with_no_moment():
    rng = np.random.default_rng(30)
    feet, contact = random_stance(rng, 400)
    forces = design.support_forces(ROBOT, feet, contact)
    assert np.all(forces[~contact] == 0.0)
    np.testing.assert_allclose(forces.sum(axis=-1), WEIGHT, rtol=0, atol=STATICS_TOLERANCE)
    for axis in (0, 1):
        moment = np.sum(forces * feet[..., axis], axis=-1)
        np.testing.assert_allclose(moment, 0.0, atol=STATICS_TOLERANCE)


def test_forces_are_the_minimum_norm_solution():
    rng = np.random.default_rng(31)
    feet, contact = random_stance(rng, 50)
    forces = design.support_forces(ROBOT, feet, contact)
    for k in range(50):
        stance = np.flatnonzero(contact[k])
        a = np.vstack([np.ones(stance.size), feet[k, stance, 0], feet[k, stance, 1]])
        expected = np.linalg.lstsq(a, [WEIGHT, 0.0, 0.0], rcond=None)[0]
        np.testing.assert_allclose(forces[k, stance], expected, atol=STATICS_TOLERANCE)


def test_forces_on_symmetric_feet_are_equal_shares():
    forces = design.support_forces(ROBOT, ROBOT.neutral_feet, np.ones(5, bool))
    np.testing.assert_allclose(forces, WEIGHT / 5, rtol=1e-12)


def test_forces_need_three_feet_not_in_line():
    contact = np.array([[True, True, False, False, False], [True] * 5])
    feet = np.repeat(ROBOT.neutral_feet[None], 2, axis=0)
    feet[1, :, 1] = 0.0  # all five on the x axis
    forces = design.support_forces(ROBOT, feet, contact)
    assert np.isnan(forces).all()


def test_forces_reject_bad_contact():
    with pytest.raises(TypeError, match="contact must be a bool array, got dtype int"):
        design.support_forces(ROBOT, ROBOT.neutral_feet, np.ones(5, dtype=int))
    with pytest.raises(ValueError, match=r"broadcast to shape \(5,\), got shape \(4,\)"):
        design.support_forces(ROBOT, ROBOT.neutral_feet, np.ones(4, bool))


def test_swing_legs_carry_no_torque():
    rng = np.random.default_rng(32)
    feet, contact = random_stance(rng, 100)
    angles, ok = pk.inverse(ROBOT, feet)
    torques = design.stance_torques(ROBOT, angles, contact)
    assert np.all(torques[~contact & ok] == 0.0)


def test_workspace_area_matches_a_grid_count():
    step = 1e-3
    axis = np.arange(-0.4, 0.4, step) + step / 2  # every hip + reach
    x, y = np.meshgrid(axis, axis, indexing="ij")
    feet = np.empty((*x.shape, ROBOT.n_legs, 3))
    feet[..., 0] = x[..., None]
    feet[..., 1] = y[..., None]
    feet[..., 2] = -ROBOT.stand_height
    counted = pk.in_workspace(ROBOT, feet).sum(axis=(0, 1)) * step**2
    np.testing.assert_allclose(design.workspace_area(ROBOT), counted, rtol=AREA_TOLERANCE)


def test_stride_has_the_layouts_symmetry():
    headings = np.radians(np.arange(0.0, 72.0, 6.0))
    stride = design.stride_per_heading(ROBOT, headings)
    np.testing.assert_allclose(design.stride_per_heading(ROBOT, headings + 2 * math.pi / 5),
                               stride, atol=1e-6)
    np.testing.assert_allclose(design.stride_per_heading(ROBOT, headings + math.pi),
                               stride, atol=1e-6)
    np.testing.assert_allclose(design.stride_per_heading(ROBOT, -headings), stride, atol=1e-6)
    assert np.all(stride > 0)


#: The default robot's sustained speed per heading (degrees: m/s), as printed by
#: examples/speed_table.py (the speed table of docs/guide.md), swings vertical while low.
SPEED_TABLE = {0: 0.170, 30: 0.166, 60: 0.165, 90: 0.179, 120: 0.169, 150: 0.182, 180: 0.164,
               210: 0.167, 240: 0.167, 270: 0.162, 300: 0.188, 330: 0.161}


def equivalent_heading(degrees):
    """The heading in [0, 36] the five-fold layout (72-degree turns, mirror in leg 0) maps to."""
    r = degrees % 72
    return 72 - r if r > 36 else r


@pytest.fixture(scope="module")
def default_metrics():
    return design.design_metrics(ROBOT)


def test_default_speed_agrees_with_the_speed_table(default_metrics):
    slowest = min(SPEED_TABLE.values())
    assert abs(default_metrics["max_speed"] - slowest) <= SPEED_TOLERANCE * slowest


@pytest.mark.parametrize("heading", [0, 18, 36])
def test_speed_per_heading_agrees_with_the_speed_table(heading):
    # the table's headings the layout makes equivalent to this one, averaged:
    # the planner's reading scatters between them by up to ~10%
    table = np.mean([v for h, v in SPEED_TABLE.items() if equivalent_heading(h) == heading])
    speed, walks = design.max_sustained_speed(ROBOT, math.radians(heading))
    assert abs(speed - table) <= SPEED_TOLERANCE * table
    assert len(walks) >= 2


def test_speed_is_read_from_the_body_motion():
    walk = design.walk(ROBOT, 0.0, 0.1)
    half = walk.t.size // 2
    # the planner's achieved velocity, averaged tick by tick, against the
    # displacement reading (one body frame = world frame while walking straight)
    reported = walk.velocity[half + 1:, 0].mean()
    assert design.sustained_speed(walk, 0.0) == pytest.approx(reported, rel=1e-9)
    assert reported == pytest.approx(0.1, rel=SPEED_TOLERANCE)


def test_default_metrics(default_metrics):
    m = default_metrics
    assert m["feasible"]
    assert m["workspace_area"] == pytest.approx(design.workspace_area(ROBOT).min())
    assert m["stride"] == design.stride_per_heading(ROBOT, design.DEFAULT_HEADINGS).min()
    assert m["margin"] >= 0.01 - 1e-9  # the planner's default min_margin
    # vertical forces have no moment about the coxa's vertical axis
    assert m["torque_theta"] == 0.0
    standing = design.stance_torques(ROBOT, pk.inverse(ROBOT, ROBOT.neutral_feet)[0],
                                     np.ones(5, bool))
    assert m["torque_phi"] > np.abs(standing[:, 1]).max()
    assert m["peak_torque"] == max(m["torque_phi"], m["torque_alpha"])


def test_sweep_grid_order_and_infeasible_designs():
    results = design.sweep(axes={"femur": [0.075, 0.08], "stand_height": [0.1, 0.5]}, **QUICK)
    np.testing.assert_array_equal(results["femur"], [0.075, 0.075, 0.08, 0.08])
    np.testing.assert_array_equal(results["stand_height"], [0.1, 0.5, 0.1, 0.5])
    np.testing.assert_array_equal(results["feasible"], [True, False, True, False])
    assert np.isnan(results["max_speed"][~results["feasible"]]).all()
    assert np.isfinite(results["max_speed"][results["feasible"]]).all()
    assert set(design.METRIC_FIELDS) <= set(results.dtype.names)


def test_sweep_rejects_bad_axes():
    with pytest.raises(ValueError, match=r"cannot sweep \['n_legs'\]"):
        design.sweep(axes={"n_legs": [5]})
    with pytest.raises(ValueError, match="femur must be a non-empty 1-D array of positive"):
        design.sweep(axes={"femur": [0.07, -0.01]})
    with pytest.raises(ValueError, match=r"chunk_size must be an integer in \[1, inf\], got 0"):
        design.sweep(axes={"femur": [0.07]}, chunk_size=0)


@pytest.mark.parametrize(("call", "message"), [
    (lambda: design.sweep(axes={"femur": [0.07]}, chunk_size=True),
     "chunk_size must be an integer, got True"),
    (lambda: design.design_metrics(ROBOT, duration=0),
     r"duration must be a finite number in \[1, 600\], got 0"),
    (lambda: design.sweep(axes={"femur": [0.07]}, dt=np.nan),
     r"dt must be a finite number in \[0.0001, 0.1\], got nan"),
    (lambda: design.walk(ROBOT, 0.0, 0.1, dt=True),
     "dt must be a real number, not a bool, got True"),
    (lambda: design.walk(ROBOT, np.inf, 0.1), "heading must be a finite number, got inf"),
    (lambda: design.workspace_area(ROBOT, step=-1e-3),
     r"step must be a positive finite number, got -0.001"),
    (lambda: design.max_sustained_speed(ROBOT, 0.0, speeds=[0.2, 0.1]),
     r"speeds must be a non-empty 1-D ascending array of positive finite m/s, got \[0.2, 0.1\]"),
    (lambda: design.stride_per_heading(ROBOT, []),
     r"headings must be a non-empty 1-D array of finite radians, got \[\]"),
])
def test_options_are_checked_before_any_walk(call, message):
    # a zero duration used to walk two ticks and report a speed; a bool is never a number
    with pytest.raises(ValueError, match=message):
        call()


def test_sweep_draws_a_progress_bar(capsys):
    design.sweep(axes={"tibia": [0.12, 0.13]}, progress=True, chunk_size=1, **QUICK)
    err = capsys.readouterr().err
    assert "1/2" in err and "2/2" in err and "design/s" in err
    assert err.endswith("\n")  # the finished bar ends its line


def test_csv_round_trip(tmp_path):
    results = design.sweep(axes={"coxa": [0.04, 0.045], "stand_height": [0.1, 0.5]}, **QUICK)
    path = tmp_path / "sweep.csv"
    design.save_csv(results, str(path))
    assert path.read_text().splitlines()[0].startswith("coxa,femur,tibia,")
    loaded = design.load_csv(str(path))
    for name in results.dtype.names:
        np.testing.assert_array_equal(loaded[name], results[name])
    with pytest.raises(ValueError, match="not a design sweep CSV"):
        (tmp_path / "other.csv").write_text("a,b\n1,2\n")
        design.load_csv(str(tmp_path / "other.csv"))


def test_pareto_front():
    speed = [0.1, 0.2, 0.2, 0.15, np.nan, 0.3]
    torque = [0.3, 0.4, 0.5, 0.3, 0.1, 0.9]
    np.testing.assert_array_equal(design.pareto_front(speed, torque),
                                  [False, True, False, True, False, True])


def test_dask_sweep_equals_in_process():
    distributed = pytest.importorskip("distributed")
    axes = {"femur": [0.07, 0.08], "tibia": [0.12, 0.14]}
    here = design.sweep(axes=axes, **QUICK)
    # processes=True sends the robot and the results through pickle, as a real
    # cluster does; ":0" lets the OS pick free ports so parallel CI jobs never clash
    with (distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                   dashboard_address=":0") as cluster,
          distributed.Client(cluster) as client):
        bar = io.StringIO()
        there = design.sweep(axes=axes, client=client, chunk_size=1, progress=bar, **QUICK)
    assert "4/4" in bar.getvalue()
    assert there.dtype == here.dtype
    for name in here.dtype.names:
        np.testing.assert_array_equal(there[name], here[name])


# --- the servo catalogue ----------------------------------------------------------------------


def test_design_servos_are_the_catalogue():
    from pentapod_kin import servo

    assert design.SERVOS is servo.SERVOS and design.Servo is servo.Servo
    assert design.KGF_CM == servo.catalogue.KGF_CM
    assert {"SG90", "MG90S", "MG996R", "DS3218"} <= set(servo.SERVOS)


@pytest.mark.parametrize(
    ("name", "kgf_cm", "s_per_60deg", "volts", "grams"),
    [("SG90", 1.8, 0.10, 4.8, 9.0), ("MG90S", 1.8, 0.10, 4.8, 13.4),
     ("MG996R", 9.4, 0.17, 4.8, 55.0), ("DS3218", 19.0, 0.16, 5.0, 60.0)],
)
def test_catalogue_entries_in_si(name, kgf_cm, s_per_60deg, volts, grams):
    from pentapod_kin.servo import get_servo

    s = get_servo(name)
    assert s.name == name and s.voltage == volts
    assert s.stall_torque == pytest.approx(kgf_cm * 9.80665 / 100, rel=1e-15)
    assert s.speed == pytest.approx(np.radians(60) / s_per_60deg, rel=1e-15)
    assert s.s_per_60deg == s_per_60deg
    assert s.mass == pytest.approx(grams / 1000, rel=1e-15)
    assert s.source.split()[0] in ("TowerPro", "DSSERVO") and name in s.source
    assert get_servo(s) is s


def test_catalogue_refuses_unknown_names_listing_the_known():
    from pentapod_kin.servo import get_servo

    with pytest.raises(ValueError, match=r"^unknown servo 'mg996r'; known: SG90, MG90S, "
                                         r"MG996R, DS3218$"):
        get_servo("mg996r")
    with pytest.raises(TypeError, match="servo must be a Servo or the name of one, got int 3"):
        get_servo(3)
